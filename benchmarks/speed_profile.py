"""Speed profile of the robots: ours against the thesis-era Gazebo logs.

Run: ``python benchmarks/speed_profile.py [--logs DIR] [--seeds 1-3] [--workers 2]``

Both sides are reduced the same way, from each robot's cumulative distance over time (the logs'
``rK dist`` columns at ~1 Hz; our ``trace.csv`` ``rK_dist_m`` at 2 Hz): the series is sampled on
a 1 s grid (linear interpolation) and the speed is the distance gained over a centred 2 s window,
which also bridges the logs' sampling gaps (a zero increment followed by a double one). Per robot:

* first move: first time the distance passed 0.05 m;
* time to 0.25 m/s: from the first move to the first windowed speed >= 0.25 m/s;
* cruise: the 90th percentile of the windowed speed after the first move;
* stopped fraction: share of the time after the first move with windowed speed < 0.05 m/s;
* starts per robot-minute: stopped -> moving transitions per minute after the first move;
* mean speed: distance after the first move / time after the first move.

Figures are medians over the robots of each world (near starts) and strategy. ``DIR`` defaults to
the project's shared reference folder beside the checkout.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import numpy as np
from machine_info import machine

from mrexplore.experiments import ExperimentPlan, run_batch
from mrexplore.io.records import read_trace

WORLDS = ("blocks", "maze", "office", "warehouse")
DEFAULT_LOGS = Path(__file__).resolve().parents[2] / "shared" / "reference" / "seed_runs"
MOVING = 0.05  # [m/s] below this a robot counts as stopped
FIELDS = ("first_move_s", "to_025_s", "cruise", "stopped", "starts_per_min", "mean_speed")


def profile(t: np.ndarray, d: np.ndarray) -> dict[str, float] | None:
    """The speed profile of one robot from its cumulative distance ``d`` [m] at times ``t`` [s]."""
    if len(t) < 4 or d[-1] < 0.5:
        return None
    grid = np.arange(t[0], t[-1], 1.0)
    dist = np.interp(grid, t, d)
    speed = np.zeros_like(dist)
    speed[1:-1] = (dist[2:] - dist[:-2]) / 2.0
    moved = np.flatnonzero(dist > 0.05)
    if moved.size == 0:
        return None
    first = moved[0]
    after = speed[first:]
    fast = np.flatnonzero(after >= 0.25)
    moving = after >= MOVING
    minutes = max((grid[-1] - grid[first]) / 60.0, 1e-9)
    return {
        "first_move_s": float(grid[first]),  # on the simulation's clock, as the start-ups are fitted
        "to_025_s": float(fast[0]) if fast.size else float("nan"),
        "cruise": float(np.percentile(after, 90)),
        "stopped": float(np.mean(~moving)),
        "starts_per_min": float(np.count_nonzero(moving[1:] & ~moving[:-1]) / minutes),
        "mean_speed": float((dist[-1] - dist[first]) / max(grid[-1] - grid[first], 1e-9)),
    }


def log_profiles(folder: Path, world: str) -> list[dict[str, float]]:
    out = []
    for path in sorted(p for p in folder.glob(f"{world}_near_*.txt") if "MERGE" not in p.name):
        rows = [[float(c) for c in line.split()[:8]]
                for line in path.read_text().splitlines()[1:] if len(line.split()) >= 8]
        table = np.array(rows)
        for k in range(3):
            found = profile(table[:, 0], table[:, 5 + k])
            if found:
                out.append(found)
    return out


def our_profiles(batch: Path, plan: ExperimentPlan, world: str, strategy: str) -> list[dict]:
    out = []
    for spec in plan.expand():
        if spec.point.world != world or spec.point.strategy != strategy:
            continue
        trace = read_trace(batch / spec.folder)
        if trace is None:
            continue
        for k in range(1, spec.point.robots + 1):
            found = profile(trace["time_s"], trace[f"r{k}_dist_m"])
            if found:
                out.append(found)
    return out


def median(rows: list[dict], key: str) -> float:
    values = [r[key] for r in rows if np.isfinite(r[key])]
    return statistics.median(values) if values else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--logs", type=Path, default=DEFAULT_LOGS)
    parser.add_argument("--seeds", default="1-3", help="first-last [1-3]")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--strategies", default="cfe,rrt,nearest")
    parser.add_argument("--batch", type=Path, default=None,
                        help="read the runs of this batch folder (made with the same seeds and "
                             "strategies, e.g. of examples/thesis.yaml) instead of running them")
    args = parser.parse_args()
    first, last = (int(v) for v in args.seeds.split("-"))
    strategies = tuple(args.strategies.split(","))
    plan = ExperimentPlan(worlds=WORLDS, starts=("near",), strategies=strategies, robots=(3,),
                          runs=last - first + 1, seed=first)
    print(machine())
    with tempfile.TemporaryDirectory() as tmp:
        batch = args.batch
        if batch is None:
            batch = Path(tmp) / "b"
            run_batch(plan, batch, workers=args.workers)
        print(f"{'world':10} {'strategy':8} {'source':6} " + " ".join(f"{f:>14}" for f in FIELDS))
        for world in WORLDS:
            for strategy in strategies:
                sources = [("ours", our_profiles(batch, plan, world, strategy))]
                logs = args.logs / strategy
                if logs.is_dir():
                    sources.append(("logs", log_profiles(logs, world)))
                for name, rows in sources:
                    cells = " ".join(f"{median(rows, f):14.3f}" for f in FIELDS)
                    print(f"{world:10} {strategy:8} {name:6} {cells}  (n {len(rows)})")


if __name__ == "__main__":
    main()
