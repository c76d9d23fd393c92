"""The exploration bound of the 8 world/start pairs (3 robots), its compute time, the tour
heuristic's gap to the optimum on small cases, and the ratio of real runs to the bound.

    python benchmarks/bench_bound.py [--cache DIR] [--batch BATCH_DIR]

``--batch`` names a batch folder of the 8 pairs (e.g. ``mrexplore batch --worlds all --starts
near,far --strategies cfe,rrt,nearest --runs 1 --seed 1``) whose exploration times are divided by
the bound. Bounds come from (or go to) the cache folder, so the compute time printed is the one
recorded when the bound was first computed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from machine_info import machine  # noqa: E402

from mrexplore.analysis.records import load_batch  # noqa: E402
from mrexplore.config import Scenario  # noqa: E402
from mrexplore.experiments.bound import default_cache_dir, scenario_bound  # noqa: E402
from mrexplore.io.records import as_number  # noqa: E402
from mrexplore.sim.tour import exact_minmax, heuristic_minmax  # noqa: E402

PAIRS = [(w, s) for w in ("blocks", "maze", "office", "warehouse") for s in ("near", "far")]


def tour_gaps(instances: int = 200) -> np.ndarray:
    """Heuristic / optimal - 1 on random Euclidean instances, 1-3 robots, 1-10 nodes."""
    rng = np.random.default_rng(0)
    gaps = []
    for _ in range(instances):
        m, k = int(rng.integers(1, 4)), int(rng.integers(1, 11))
        points, starts = rng.uniform(0, 10, (k, 2)), rng.uniform(0, 10, (m, 2))
        dist = np.linalg.norm(points[:, None] - points[None], axis=2)
        start_dist = np.linalg.norm(starts[:, None] - points[None], axis=2)
        best = exact_minmax(start_dist, dist).makespan
        gaps.append(heuristic_minmax(start_dist, dist).makespan / best - 1.0 if best else 0.0)
    return np.array(gaps)


def ratio(a: float, b: float) -> str:
    """``a / b``, or "inf" when the bound is 0 (the starts already see the fraction)."""
    return f"{a / b:.{2 if a < 10 * b else 1}f}" if b > 0 else "inf"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--cache", type=Path, default=default_cache_dir())
    parser.add_argument("--batch", type=Path)
    args = parser.parse_args()
    print(machine())
    gaps = tour_gaps()
    print(f"tour heuristic on 200 small instances: optimal in {np.mean(gaps < 1e-9):.1%}, "
          f"mean gap {gaps.mean():.3%}, worst gap {gaps.max():.2%}")
    times: dict[tuple[str, str, str], float] = {}
    if args.batch:
        for r in load_batch(args.batch).records:
            t = as_number(r.get("exploration_time_s"))
            if t is not None and str(r.get("robots")) == "3":
                times[(r["world"], r["start"], r["strategy"])] = t
    strategies = sorted({k[2] for k in times})
    print("| world | start | bound [s] | estimate [s] | estimate / bound | cover | routes [m] | "
          "tour | compute [s] |" + "".join(f" {s} [s] | {s} x bound |" for s in strategies))
    print("|" + "---|" * (9 + 2 * len(strategies)))
    for world, start in PAIRS:
        found, _ = scenario_bound(Scenario(world=world, start=start), cache_dir=args.cache)
        assert found is not None
        cells = [f"{world} | {start} | {found.lower_bound_s:.1f} | {found.estimate_s:.1f} | "
                 f"{ratio(found.estimate_s, found.lower_bound_s)} | {found.cover_size} | "
                 f"{', '.join(f'{x:.1f}' for x in found.route_lengths_m)} | "
                 f"{'exact' if found.tour_exact else 'heuristic'} | {found.compute_s:.0f}"]
        for s in strategies:
            t = times.get((world, start, s))
            cells.append("n/a | n/a" if t is None else f"{t:.1f} | {ratio(t, found.lower_bound_s)}")
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
