"""Print the all-strategies table of docs/strategies.md from a batch folder.

    mrexplore batch --config examples/baselines.yaml --out runs/baselines
    mrexplore report runs/baselines --baseline cfe --bound     # writes report/bound.csv
    python benchmarks/strategies_table.py runs/baselines

Per world, start and strategy: runs, mean ± sd exploration time of the runs that reached the stop
threshold, mean team distance, mean merged-map overlap, runs that did not reach it, and the mean
time as a multiple of the lower bound (report/bound.csv; '-' when the bound is 0 or missing).
"""

from __future__ import annotations

import csv
import statistics
import sys
from collections import defaultdict
from pathlib import Path

ORDER = ["cfe", "rrt", "nearest", "greedy", "burgard", "minpos", "hungarian", "mmpf", "fplus"]


def _bounds(folder: Path) -> dict[tuple[str, str], float]:
    path = folder / "report" / "bound.csv"
    if not path.is_file():
        return {}
    with open(path, newline="") as f:
        return {(r["world"], r["start"]): float(r["lower_bound_s"] or "nan") for r in csv.DictReader(f)}


def main(folder_name: str) -> None:
    folder = Path(folder_name)
    with open(folder / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    bounds = _bounds(folder)
    groups: dict[tuple[str, str, str], list[dict]] = defaultdict(list)
    for row in rows:
        groups[(row["world"], row["start"], row["strategy"])].append(row)
    names = sorted({k[2] for k in groups}, key=lambda s: (ORDER.index(s) if s in ORDER else 99, s))
    pairs = sorted({k[:2] for k in groups}, key=lambda p: (p[0], p[1] != "near"))
    print("| world | start | strategy | runs | time [s] | team distance [m] | overlap | incomplete "
          "| x bound |")
    print("|---|---|---|---|---|---|---|---|---|")
    for world, start in pairs:
        for name in names:
            runs = groups.get((world, start, name))
            if not runs:
                continue
            times = [float(r["exploration_time_s"]) for r in runs if r["stop_reason"] == "explored"]
            mean = statistics.mean(times) if times else None
            time = (f"{mean:.1f} ± {statistics.stdev(times):.1f}" if len(times) > 1
                    else f"{mean:.1f}" if mean is not None else "-")
            bound = bounds.get((world, start), 0.0)
            multiple = f"{mean / bound:.1f}" if mean is not None and bound > 0 else "-"
            distance = statistics.mean(float(r["total_distance_m"]) for r in runs)
            overlap = statistics.mean(float(r["map_overlap_merged"]) for r in runs)
            incomplete = len(runs) - len(times)
            print(f"| {world} | {start} | {name} | {len(runs)} | {time} | {distance:.1f} | "
                  f"{overlap:.2f} | {incomplete} | {multiple} |")


if __name__ == "__main__":
    main(sys.argv[1])
