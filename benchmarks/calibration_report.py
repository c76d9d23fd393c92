"""Calibration report: our runs against the thesis-era Gazebo logs, curve by curve.

Run: ``python benchmarks/calibration_report.py [--logs DIR] [--seeds 1-5] [--workers 2]
[--figures docs/figures]``

For each world (near starts) and strategy with logs (cfe, rrt), over our seeds and the logged runs:

* the known-area-over-time curve (free + occupied m², the logs' columns; our trace's explored
  area), median and range, drawn into ``FIGURES/calibration_<world>.png``;
* the like-for-like end point: the logs stop when the thesis' explored ratio reaches its per-world
  threshold, ours at completeness 0.95, so both are compared at the time the known area first
  reaches 95 % of the run's own final known area (``t95``), and the team distance then;
* the ratio of our median ``t95`` and team distance to the logs', the target being 0.67-1.5;
* the coefficient of variation (std / mean) of ``t95`` across runs, ours against the logs'.

The speed profile is ``benchmarks/speed_profile.py``. ``DIR`` defaults to the project's shared
reference folder beside the checkout.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import numpy as np
from machine_info import machine
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from mrexplore.experiments import ExperimentPlan, run_batch
from mrexplore.io.records import read_trace

WORLDS = ("blocks", "maze", "office", "warehouse")
STRATEGIES = ("cfe", "rrt")
DEFAULT_LOGS = Path(__file__).resolve().parents[2] / "shared" / "reference" / "seed_runs"
SHARE = 0.95  # the like-for-like end point: this share of the run's own final known area


class Curve:
    """Known area [m²] and team distance [m] over simulated time [s] since the run's start.

    The logs' ``Time`` is the simulation's clock (their first rows come 1.5-6 s in, the robots'
    first moves 2.5-7.4 s in), ours starts at 0 with the robots' nodes: both are kept as they are,
    since the start-ups (CFE's ``startup_delay``, RRT's clicks) are fitted on that clock."""

    def __init__(self, t: np.ndarray, area: np.ndarray, distance: np.ndarray):
        self.t, self.area, self.distance = t, area, distance

    def t_share(self, share: float = SHARE) -> float:
        return float(self.t[np.argmax(self.area >= share * self.area[-1])])

    def distance_at(self, t: float) -> float:
        return float(np.interp(t, self.t, self.distance))


def log_curves(folder: Path, world: str) -> list[Curve]:
    curves = []
    for path in sorted(p for p in folder.glob(f"{world}_near_*.txt") if "MERGE" not in p.name):
        rows = np.array([[float(c) for c in line.split()[:8]]
                         for line in path.read_text().splitlines()[1:] if len(line.split()) >= 8])
        curves.append(Curve(rows[:, 0], rows[:, 1] + rows[:, 2], rows[:, 5:8].sum(axis=1)))
    return curves


def our_curves(batch: Path, plan: ExperimentPlan, world: str, strategy: str) -> list[Curve]:
    curves = []
    for spec in plan.expand():
        if (spec.point.world, spec.point.strategy) != (world, strategy):
            continue
        trace = read_trace(batch / spec.folder)
        if trace is not None and len(trace["time_s"]) > 2:
            distance = sum(trace[f"r{k}_dist_m"] for k in range(1, spec.point.robots + 1))
            curves.append(Curve(trace["time_s"], trace["explored_area_m2"], distance))
    return curves


def cv(values: list[float]) -> float:
    return statistics.pstdev(values) / statistics.mean(values) if len(values) > 1 else float("nan")


def band(curves: list[Curve], grid: np.ndarray) -> np.ndarray:
    """(3, len(grid)): min, median, max of the curves (each held at its last value)."""
    values = np.array([np.interp(grid, c.t, c.area) for c in curves])
    return np.stack([values.min(axis=0), np.median(values, axis=0), values.max(axis=0)])


def draw(world: str, sides: dict[str, list[Curve]], out: Path) -> None:
    figure = Figure(figsize=(6.4, 3.6))
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    end = max(c.t[-1] for curves in sides.values() for c in curves)
    grid = np.linspace(0.0, end, 300)
    for (name, curves), colour in zip(sides.items(), ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd"),
                                      strict=False):
        if not curves:
            continue
        low, mid, high = band(curves, grid)
        axes.fill_between(grid, low, high, color=colour, alpha=0.2, linewidth=0)
        axes.plot(grid, mid, color=colour, label=f"{name} (n {len(curves)})")
    axes.set_xlabel("time [s]")
    axes.set_ylabel("known area [m²]")
    axes.set_title(f"{world}, near: median and range")
    axes.legend(loc="lower right", fontsize=8)
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--logs", type=Path, default=DEFAULT_LOGS)
    parser.add_argument("--seeds", default="1-5", help="first-last [1-5]")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--figures", type=Path, default=None, help="folder for the figures")
    parser.add_argument("--batch", type=Path, default=None,
                        help="read the runs of this batch folder (e.g. of examples/thesis.yaml, "
                             "made with the same seeds) instead of running them")
    args = parser.parse_args()
    first, last = (int(v) for v in args.seeds.split("-"))
    plan = ExperimentPlan(worlds=WORLDS, starts=("near",), strategies=STRATEGIES, robots=(3,),
                          runs=last - first + 1, seed=first)
    print(machine())
    print(f"{'world':10} {'strategy':8} {'t95 ours':>9} {'t95 logs':>9} {'ratio':>6} "
          f"{'dist ours':>9} {'dist logs':>9} {'ratio':>6} {'CV ours':>8} {'CV logs':>8}")
    with tempfile.TemporaryDirectory() as tmp:
        batch = args.batch
        if batch is None:
            batch = Path(tmp) / "b"
            run_batch(plan, batch, workers=args.workers)
        for world in WORLDS:
            sides: dict[str, list[Curve]] = {}
            for strategy in STRATEGIES:
                ours = our_curves(batch, plan, world, strategy)
                logs = log_curves(args.logs / strategy, world)
                sides[f"{strategy} ours"], sides[f"{strategy} logs"] = ours, logs
                if not ours or not logs:
                    continue
                t_ours = [c.t_share() for c in ours]
                t_logs = [c.t_share() for c in logs]
                d_ours = [c.distance_at(c.t_share()) for c in ours]
                d_logs = [c.distance_at(c.t_share()) for c in logs]
                mt, ml = statistics.median(t_ours), statistics.median(t_logs)
                dt, dl = statistics.median(d_ours), statistics.median(d_logs)
                print(f"{world:10} {strategy:8} {mt:9.1f} {ml:9.1f} {mt / ml:6.2f} {dt:9.1f} "
                      f"{dl:9.1f} {dt / dl:6.2f} {cv(t_ours):8.3f} {cv(t_logs):8.3f}")
            if args.figures is not None:
                draw(world, sides, args.figures / f"calibration_{world}.png")


if __name__ == "__main__":
    main()
