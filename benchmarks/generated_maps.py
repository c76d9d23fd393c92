"""Strategies on generated maps nobody tuned on: loops and corridors where robots must pass each
other, and office buildings.

Run: ``python benchmarks/generated_maps.py [--seeds 1-3] [--workers 2] [--strategies cfe,rrt,nearest]``

Maps (``mrexplore.world.generate``): a 25 m square loop with 2 m and 1.5 m corridors, a 20 m x 2 m
corridor with the team at one end, and 40 m x 30 m and 58 m x 53 m buildings (layout seeds 1, 2).
Each map is run with 3 robots from ``near`` starts (the seeded placement rule) for every strategy
and seed; the table gives each strategy's stop reasons and median exploration time per map.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from collections import Counter
from pathlib import Path

from mrexplore.experiments import ExperimentPlan, run_batch
from mrexplore.io.records import read_results_csv
from mrexplore.world import write_map
from mrexplore.world.generate import building, corridor, loop

MAPS = {
    "loop25_w2": lambda: loop(25.0, 2.0),
    "loop25_w1.5": lambda: loop(25.0, 1.5),
    "corridor20_w2": lambda: corridor(20.0, 2.0),
    "building40x30_s1": lambda: building(40.0, 30.0, 1),
    "building58x53_s2": lambda: building(58.0, 53.0, 2),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", default="1-3", help="first-last [1-3]")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--strategies", default="cfe,rrt,nearest")
    parser.add_argument("--max-time", type=float, default=1800.0)
    args = parser.parse_args()
    first, last = (int(v) for v in args.seeds.split("-"))
    with tempfile.TemporaryDirectory() as tmp:
        paths = {}
        for name, make in MAPS.items():
            _, paths[name] = write_map(Path(tmp) / name, make())
        plan = ExperimentPlan(worlds=tuple(str(p) for p in paths.values()), starts=("near",),
                              strategies=tuple(args.strategies.split(",")), robots=(3,),
                              runs=last - first + 1, seed=first,
                              settings={"sim.max_time": args.max_time})
        summary = run_batch(plan, Path(tmp) / "batch", workers=args.workers)
        rows = read_results_csv(summary.results)
    print(f"{'map':18} {'strategy':8} {'stop reasons':34} {'median time [s]':>15} "
          f"{'median completeness':>20}")
    for name, path in paths.items():
        for strategy in plan.strategies:
            mine = [r for r in rows if r["world"] == str(path) and r["strategy"] == strategy]
            reasons = ", ".join(f"{k} {v}" for k, v in sorted(Counter(
                r["stop_reason"] for r in mine).items()))
            times = [r["exploration_time_s"] for r in mine if r["exploration_time_s"] is not None]
            done = [r["completeness"] for r in mine if r["completeness"] is not None]
            time_text = f"{statistics.median(times):.0f}" if times else "-"
            done_text = f"{statistics.median(done):.3f}" if done else "-"
            print(f"{name:18} {strategy:8} {reasons:34} {time_text:>15} {done_text:>20}")


if __name__ == "__main__":
    main()
