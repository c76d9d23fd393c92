"""How a batch's robots move as a team: zig-zag, bunching and divergence, per strategy.

Run: ``python benchmarks/behaviour.py BATCH_DIR [--starts near]``

From each run's ``trace.csv`` (robot poses at the evaluator's samples, about 2 Hz), up to the
run's exploration time (its stop time if it did not complete):

* **sharp turns per 10 m**: each robot's path resampled every 0.5 m of arc length; a sharp turn is
  a change of direction above 120 deg between two consecutive 0.5 m segments (a reversal or a
  zig-zag, not a corner taken); counted per 10 m travelled, over the team;
* **bunched**: the share of samples, after the first robot moved, with the closest pair of robots
  less than 1 m apart (centre to centre);
* **spread at 30 s**: the mean distance between the robots 30 s after the first move [m]
  (the thesis, sections 5.1 and 6.1: CFE's robots diverge from the start, RRT's stay together
  at first).

Prints one row per world, start and strategy: the mean over its runs (n runs).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
from collections import defaultdict
from pathlib import Path

import numpy as np

from mrexplore.io.records import read_trace

STEP_M = 0.5  # [m] arc-length resampling of a path
SHARP_RAD = math.radians(120.0)
CLOSE_M = 1.0
SPREAD_AT_S = 30.0


def sharp_turns(x: np.ndarray, y: np.ndarray) -> tuple[int, float]:
    """(sharp turns, path length [m]) of one robot's sampled path."""
    seg = np.hypot(np.diff(x), np.diff(y))
    length = float(seg.sum())
    if length < 2 * STEP_M:
        return 0, length
    s = np.concatenate([[0.0], np.cumsum(seg)])
    keep = np.concatenate([[True], seg > 1e-9])  # drop repeated samples (standing still)
    at = np.arange(0.0, length, STEP_M)
    px, py = np.interp(at, s[keep], x[keep]), np.interp(at, s[keep], y[keep])
    heading = np.arctan2(np.diff(py), np.diff(px))
    turn = np.abs(np.angle(np.exp(1j * np.diff(heading))))
    return int(np.count_nonzero(turn > SHARP_RAD)), length


def run_behaviour(trace: dict[str, np.ndarray], robots: int, end: float) -> dict[str, float]:
    t = trace["time_s"]
    upto = t <= end + 1e-9
    xs = np.stack([trace[f"r{k}_x"][upto] for k in range(1, robots + 1)])
    ys = np.stack([trace[f"r{k}_y"][upto] for k in range(1, robots + 1)])
    dist = np.stack([trace[f"r{k}_dist_m"][upto] for k in range(1, robots + 1)])
    t = t[upto]
    turns, length = 0, 0.0
    for k in range(robots):
        n, m = sharp_turns(xs[k], ys[k])
        turns, length = turns + n, length + m
    moved = np.flatnonzero(dist.max(axis=0) > 0.05)
    first = int(moved[0]) if len(moved) else len(t)
    pairs = list(itertools.combinations(range(robots), 2))
    if not pairs or first >= len(t):
        return {"turns_per_10m": 10 * turns / length if length else math.nan,
                "bunched": math.nan, "spread_30s": math.nan}
    gaps = np.stack([np.hypot(xs[a] - xs[b], ys[a] - ys[b]) for a, b in pairs])
    closest = gaps.min(axis=0)[first:]
    at = np.searchsorted(t, t[first] + SPREAD_AT_S)
    spread = float(gaps[:, min(at, len(t) - 1)].mean())
    return {"turns_per_10m": 10 * turns / length if length else math.nan,
            "bunched": float(np.mean(closest < CLOSE_M)), "spread_30s": spread}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("batch", type=Path)
    parser.add_argument("--starts", default="near,far")
    args = parser.parse_args()
    starts = set(args.starts.split(","))
    cells: dict[tuple[str, str, str], list[dict[str, float]]] = defaultdict(list)
    for metrics_path in sorted(args.batch.glob("runs/**/metrics.json")):
        m = json.loads(metrics_path.read_text())
        if m.get("start") not in starts:
            continue
        trace = read_trace(metrics_path.parent)
        if trace is None:
            continue
        end = m["exploration_time_s"] if m.get("exploration_time_s") is not None else m["sim_time_s"]
        cells[(m["world"], m["start"], m["strategy"])].append(run_behaviour(trace, m["robots"], end))
    print(f"{'world':10} {'start':5} {'strategy':8} {'n':>3} {'sharp turns/10 m':>16} "
          f"{'bunched <1 m':>12} {'spread at 30 s [m]':>18}")
    for (world, start, strategy), rows in sorted(cells.items()):
        mean = {k: float(np.nanmean([r[k] for r in rows])) for k in rows[0]}
        print(f"{world:10} {start:5} {strategy:8} {len(rows):3d} {mean['turns_per_10m']:16.2f} "
              f"{100 * mean['bunched']:11.1f}% {mean['spread_30s']:18.2f}")


if __name__ == "__main__":
    main()
