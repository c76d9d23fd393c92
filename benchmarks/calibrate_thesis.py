"""Calibration against the thesis-era Gazebo logs: our runs beside the logged ones.

Run: ``python benchmarks/calibrate_thesis.py [--logs DIR] [--seeds 1-5] [--strategy cfe]``

``DIR`` is the folder of the thesis-era evaluator logs (``seed_runs`` with ``cfe/`` and ``rrt/``;
by default the project's shared reference folder beside the checkout). For each world with near
starts it prints the median exploration time (to completeness 0.95) and the median team distance
of our runs over the seeds, beside the medians of the logs (duration = last minus first logged
time; team distance = the sum of the robots' distances in the last row), and their ratio.
"""

from __future__ import annotations

import argparse
import statistics
from multiprocessing import get_context
from pathlib import Path

WORLDS = ("blocks", "maze", "office", "warehouse")
DEFAULT_LOGS = Path(__file__).resolve().parents[2] / "shared" / "reference" / "seed_runs"


def read_log(path: Path) -> tuple[float, float]:
    """(duration [s], team distance [m]) of one evaluator log."""
    rows = []
    for line in path.read_text().splitlines()[1:]:
        cells = line.split()
        if len(cells) >= 8:
            rows.append([float(c) for c in cells[:8]])
    duration = rows[-1][0] - rows[0][0]
    return duration, sum(rows[-1][5:8])


def log_medians(folder: Path, world: str) -> tuple[float, float, int]:
    logs = sorted(folder.glob(f"{world}_near_*.txt"))
    values = [read_log(p) for p in logs]
    return (statistics.median(v[0] for v in values), statistics.median(v[1] for v in values),
            len(values))


def one_run(args: tuple[str, str, int, float]) -> dict:
    """Metrics of one run, plus the time the thesis' explored ratio reached its threshold."""
    from mrexplore.config import Scenario
    from mrexplore.sim.loop import run

    world, strategy, seed, threshold = args
    result = run(Scenario(world=world, start="near", strategy=strategy, seed=seed))
    metrics = dict(result.metrics)
    trace = result.trace
    metrics["seed_threshold_time_s"] = next(
        (t for t, r in zip(trace.time, trace.thesis_ratio, strict=True) if r >= threshold), None)
    return metrics


def thresholds(logs: Path) -> dict[str, float]:
    """explore_threshold of each world from the seed's ``<world>_stats.yaml``."""
    import yaml

    folder = logs.parent / "seed_maps"
    return {w: float(yaml.safe_load((folder / f"{w}_stats.yaml").read_text())["explore_threshold"])
            for w in WORLDS}


def parse_seeds(text: str) -> list[int]:
    if "-" in text:
        lo, hi = text.split("-")
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--logs", type=Path, default=DEFAULT_LOGS)
    parser.add_argument("--seeds", default="1-5")
    parser.add_argument("--strategy", default="cfe")
    parser.add_argument("--log-set", default=None, help="cfe or rrt (default: the strategy)")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    log_dir = args.logs / (args.log_set or args.strategy.split("-")[0])
    if not log_dir.is_dir():
        raise SystemExit(f"no logs at {log_dir}: pass --logs DIR")
    seeds = parse_seeds(args.seeds)
    limits = thresholds(args.logs)
    jobs = [(w, args.strategy, s, limits[w]) for w in WORLDS for s in seeds]
    with get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(one_run, jobs)
    print(f"strategy {args.strategy}, near starts, seeds {args.seeds}; logs: {log_dir.name}/")
    print("| world | our median time to 0.95 [s] | logs' median duration [s] | ratio "
          "| our median time to the thesis' explore_threshold [s] | ratio "
          "| our median team distance [m] | logs' median [m] | ratio | our stop reasons | logs |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for world in WORLDS:
        ours = [m for m in results if m["world"] == world]
        times = [m["exploration_time_s"] for m in ours if m["exploration_time_s"] is not None]
        dist = statistics.median(m["total_distance_m"] for m in ours)
        t_med = statistics.median(times) if times else float("nan")
        log_t, log_d, n_logs = log_medians(log_dir, world)
        reasons = ", ".join(sorted({m["stop_reason"] for m in ours}))
        seed_times = [m["seed_threshold_time_s"] for m in ours
                      if m["seed_threshold_time_s"] is not None]
        ratio = statistics.median(m["thesis_explored_ratio"] for m in ours)
        reached = (f"{statistics.median(seed_times):.1f} (n={len(seed_times)})" if seed_times
                   else f"never (median final ratio {ratio:.3f} < {limits[world]:g})")
        s_ratio = (f"{statistics.median(seed_times) / log_t:.2f}" if seed_times else "-")
        print(f"| {world} | {t_med:.1f} (n={len(times)}) | {log_t:.1f} | {t_med / log_t:.2f} "
              f"| {reached} | {s_ratio} "
              f"| {dist:.1f} | {log_d:.1f} | {dist / log_d:.2f} | {reasons} | {n_logs} |")


if __name__ == "__main__":
    main()
