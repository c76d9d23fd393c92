"""Print the markdown table of docs/strategies.md from one or more batch folders' results.csv.

    mrexplore batch --out runs/baselines --worlds all --starts near,far \
        --strategies greedy,burgard,minpos,hungarian,mmpf --runs 1 --workers 1
    python benchmarks/baselines_table.py runs/baselines

Later folders override earlier ones for the same (world, start, strategy).
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

STRATEGIES = ["greedy", "burgard", "minpos", "hungarian", "mmpf", "fplus"]


def main(folders: list[str]) -> None:
    rows: dict[tuple[str, str, str], dict] = {}
    for folder in folders:
        with open(Path(folder) / "results.csv", newline="") as f:
            for row in csv.DictReader(f):
                rows[(row["world"], row["start"], row["strategy"])] = row
    pairs = sorted({(w, s) for w, s, _ in rows}, key=lambda p: (p[0], p[1] != "near"))
    names = [s for s in STRATEGIES if any(k[2] == s for k in rows)]
    print("| world | start | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    for world, start in pairs:
        cells = []
        for name in names:
            row = rows.get((world, start, name))
            if row is None:
                cells.append("-")
            elif row["stop_reason"] == "explored":
                cells.append(f"{float(row['exploration_time_s']):.0f} s")
            else:
                cells.append(f"{row['stop_reason']} ({float(row['completeness']):.2f})")
        print(f"| {world} | {start} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
