"""Benchmark: the thesis' whole evaluation (examples/thesis.yaml) on 2 local worker processes.

    python benchmarks/bench_batch.py [--workers 2] [--runs N] [--keep DIR]

Prints the machine (platform, CPU count, Python), the number of runs, the wall time, the
simulated time and the batch's real-time factor (simulated seconds per wall second, summed over
runs). ``--runs`` shortens the experiment for a quick look; the figure to quote is the full one.
Not collected by pytest (testpaths is tests/).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

from mrexplore.experiments import load_plan, run_batch
from mrexplore.io.records import read_results_csv

THESIS = Path(__file__).resolve().parents[1] / "examples" / "thesis.yaml"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--runs", type=int, default=None, help="runs per grid point")
    parser.add_argument("--keep", type=Path, default=None, help="batch folder to keep")
    args = parser.parse_args()

    plan = load_plan(THESIS)
    if args.runs is not None:
        plan = plan.replace(runs=args.runs)
    print(f"machine: {platform.platform()}; {platform.processor() or platform.machine()}; "
          f"{os.cpu_count()} CPUs; Python {sys.version.split()[0]}")
    print(f"experiment: {THESIS.name}, {len(plan.expand())} runs, {args.workers} workers")
    with tempfile.TemporaryDirectory(prefix="mrexplore-bench-") as temp:
        out = args.keep or Path(temp) / "batch"
        started = time.perf_counter()
        summary = run_batch(plan, out, workers=args.workers)
        wall = time.perf_counter() - started
        rows = read_results_csv(summary.results)
    simulated = sum(r.get("sim_time_s") or 0.0 for r in rows)
    print(f"runs: {summary.ran} run, {summary.skipped} skipped, {summary.failed} failed")
    print(f"wall time: {wall:.1f} s; simulated: {simulated:.0f} s; "
          f"real-time factor: {simulated / wall:.1f} (all workers)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
