"""The timing facts of the thesis-era Gazebo logs that the variation model (``timing.*``) is fitted to.

Run: ``python benchmarks/timing_from_logs.py [--logs DIR]``

Per strategy (cfe, rrt), over every logged run (``*_run*.txt`` and ``*_rrt_*.txt``; the
``MERGE`` files are merge-node logs of the same runs and are left out):

* the evaluator's sample intervals between rows (0.3-3 s: longer gaps are the logs' sampling
  gaps), their median and robust standard deviation (1.4826 x MAD);
* the lag-1 autocorrelation of the intervals: -0.5 for a node that keeps a fixed schedule and
  wakes up with independent noise (``ros::Rate``), 0 for intervals that jitter independently;
* the wake-up noise itself: the standard deviation of the row times around the straight line fitted
  to them (row index against time), per run; its median is ``timing.wake_sd``;
* the settling of spawned robots: each robot's first non-zero cumulative distance below 0.01 m
  (before its first move; larger first values are moves); for a 2D Gaussian displacement its
  mean is ``sigma * sqrt(pi / 2)``, giving ``timing.settle_xy``;
* the earliest first move per run (first row where a robot's distance passed 0.05 m): the start-up
  that ``cfe.startup_delay`` and ``rrt.clicked_point_delay`` are fitted to.

``DIR`` defaults to the project's shared reference folder beside the checkout.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

DEFAULT_LOGS = Path(__file__).resolve().parents[2] / "shared" / "reference" / "seed_runs"


def read_log(path: Path) -> np.ndarray:
    """Rows of (time [s], r1, r2, r3 distance [m]); rows that do not parse are skipped."""
    rows = []
    for line in path.read_text().strip().splitlines()[1:]:
        parts = line.split("\t")
        try:
            rows.append([float(parts[0])] + [float(x) for x in parts[5:8]])
        except (ValueError, IndexError):
            continue
    return np.array(rows)


def facts(files: list[Path]) -> dict[str, float]:
    intervals, lag1, residual, settle, first = [], [], [], [], []
    for path in files:
        log = read_log(path)
        t = log[:, 0]
        gaps = np.diff(t)
        gaps = gaps[(gaps > 0.3) & (gaps < 3.0)]
        intervals.extend(gaps)
        x = gaps - gaps.mean()
        lag1.append(float((x[1:] * x[:-1]).mean() / x.var()))
        k = np.arange(len(t))
        residual.append(float((t - np.polyval(np.polyfit(k, t, 1), k)).std()))
        moves = []
        for r in range(1, log.shape[1]):
            d = log[:, r]
            nonzero = d[d > 0]
            if len(nonzero) and nonzero[0] < 0.01:
                settle.append(float(nonzero[0]))
            if np.any(d > 0.05):
                moves.append(float(t[np.argmax(d > 0.05)]))
        if moves:
            first.append(min(moves))
    a = np.array(intervals)
    med = float(np.median(a))
    return {
        "runs": len(files), "interval_median_s": med,
        "interval_robust_sd_s": float(1.4826 * np.median(np.abs(a - med))),
        "interval_lag1": float(np.mean(lag1)), "wake_sd_s": float(np.median(residual)),
        "settle_mean_m": float(np.mean(settle)), "settle_n": len(settle),
        "settle_xy_sd_m": float(np.mean(settle) / math.sqrt(math.pi / 2)),
        "first_move_mean_s": float(np.mean(first)), "first_move_sd_s": float(np.std(first, ddof=1)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--logs", type=Path, default=DEFAULT_LOGS)
    args = parser.parse_args()
    if not args.logs.is_dir():
        sys.exit(f"error: no logs at {args.logs} (the thesis-era Gazebo logs, --logs DIR)")
    print(f"logs: {args.logs}")
    for strategy in ("cfe", "rrt"):
        files = sorted(p for p in (args.logs / strategy).glob("*.txt") if "MERGE" not in p.name)
        if not files:
            continue
        f = facts(files)
        print(f"{strategy}: {f['runs']} runs; sample interval median {f['interval_median_s']:.3f} s, "
              f"robust sd {f['interval_robust_sd_s']:.3f} s, lag-1 autocorrelation "
              f"{f['interval_lag1']:.2f}; wake-up noise (row times around their fitted schedule, "
              f"median over runs) {f['wake_sd_s']:.3f} s; settling: mean first distance "
              f"{1000 * f['settle_mean_m']:.2f} mm over {f['settle_n']} robots -> "
              f"{1000 * f['settle_xy_sd_m']:.2f} mm per axis; earliest first move "
              f"{f['first_move_mean_s']:.2f} s (sd {f['first_move_sd_s']:.2f})")


if __name__ == "__main__":
    main()
