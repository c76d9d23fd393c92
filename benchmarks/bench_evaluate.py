"""The evaluation's count of correctly known explorable cells: the merged map compared where it
lies on the truth's grid (``Explorable.correct_part``, what the loop does) against the merged map
pasted onto the truth's grid and gathered at the explorable cells (``paste`` + ``correct``, what
it did before), timed in one process on the state a run leaves.

Run: ``python benchmarks/bench_evaluate.py [--side 200] [--seconds 30] [--repeat 30]``: a
generated building of ``--side`` metres (seed 1), 3 robots from the far starts with ``nearest``
for ``--seconds``, then each count ``--repeat`` times, twice in turn; best and median per call.
The two counts are checked equal first. Not collected by pytest.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine_info import machine


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--side", type=int, default=200, help="map side [m]")
    parser.add_argument("--seconds", type=float, default=30.0, help="simulated time before timing")
    parser.add_argument("--repeat", type=int, default=30)
    args = parser.parse_args()

    from mrexplore.config import Scenario
    from mrexplore.experiments.settings import apply_settings
    from mrexplore.robot.merge import overlap, paste
    from mrexplore.sim.loop import Simulation

    print(f"machine: {machine()}")
    with tempfile.TemporaryDirectory() as tmp:
        world = Path(tmp) / f"building{args.side}.yaml"
        subprocess.run([sys.executable, "-m", "mrexplore.cli", "generate", "building", "--size",
                        f"{args.side}x{args.side}", "--seed", "1", "--out", str(world)],
                       check=True, capture_output=True)
        scenario = apply_settings(Scenario(world=str(world), strategy="nearest", start="far",
                                           seed=1), {"robots": 3, "sim.max_time": args.seconds})
        sim = Simulation(scenario)
        sim.run()
    merged, merged_spec, spec, explorable = sim.merged, sim.merged_spec, sim.spec, sim.explorable

    def pasted() -> int:
        return explorable.correct(merged if merged_spec == spec else paste(merged, merged_spec, spec))

    def in_place() -> int:
        shared = overlap(merged_spec, spec)
        return 0 if shared is None else explorable.correct_part(merged[shared[1]], *shared[0])

    assert pasted() == in_place(), "the two counts differ"
    print(f"merged map {merged.shape}, truth {spec.shape}, {explorable.count} explorable cells, "
          f"{in_place()} correct after {args.seconds:g} simulated s")
    times: dict[str, list[float]] = {"pasted": [], "in_place": []}
    for _ in range(2):
        for name, count in (("pasted", pasted), ("in_place", in_place)):
            for _ in range(args.repeat):
                t = time.perf_counter()
                count()
                times[name].append(time.perf_counter() - t)
    for name, ts in times.items():
        print(f"{name:9s} best {min(ts) * 1e3:6.2f} ms  median {statistics.median(ts) * 1e3:6.2f} ms")
    print(f"ratio (pasted / in place): median "
          f"{statistics.median(times['pasted']) / statistics.median(times['in_place']):.1f}x, "
          f"best {min(times['pasted']) / min(times['in_place']):.1f}x")


if __name__ == "__main__":
    main()
