"""Cost per simulated second against map size and team size, on generated buildings.

Run: ``python benchmarks/scale_curves.py [--seconds 20] [--sizes 25,50,100,200]
[--teams 1,2,5,10,20,50] [--team 3] [--strategy nearest]``

Two curves, each point one in-process run (``start far``, seed 1) on ``mrexplore generate building``
maps (seed 1): map sides ``--sizes`` [m] with a fixed team of ``--team`` robots, and team sizes
``--teams`` on the 100 m map. Printed per point: the set-up time (world, start placement,
explorable cells) [s], the loop's wall time per simulated second [ms/s], and that per robot.
Costs that grow with the map's area show as ms/s growing with the side squared at a fixed team;
linear growth with the team shows as a flat ms/s per robot. Not collected by pytest.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine_info import machine


def one(world: Path, strategy: str, robots: int, seconds: float) -> tuple[float, float, float]:
    """(set-up [s], loop wall [s], simulated [s]) of one run."""
    from mrexplore.config import Scenario
    from mrexplore.experiments.settings import apply_settings
    from mrexplore.sim.loop import Simulation

    scenario = apply_settings(Scenario(world=str(world), strategy=strategy, start="far", seed=1),
                              {"robots": robots, "sim.max_time": seconds})
    t0 = time.perf_counter()
    sim = Simulation(scenario)
    t1 = time.perf_counter()
    result = sim.run()
    return t1 - t0, time.perf_counter() - t1, float(result.metrics["sim_time_s"])


def building(tmp: Path, side: int) -> Path:
    path = tmp / f"building{side}.yaml"
    subprocess.run([sys.executable, "-m", "mrexplore.cli", "generate", "building", "--size", f"{side}x{side}",
                    "--seed", "1", "--out", str(path)], check=True, capture_output=True)
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="simulated time per run [s]")
    parser.add_argument("--sizes", default="25,50,100,200")
    parser.add_argument("--teams", default="1,2,5,10,20,50")
    parser.add_argument("--team", type=int, default=3)
    parser.add_argument("--strategy", default="nearest")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"strategy {args.strategy}, far starts, {args.seconds:g} simulated s per run")
    with tempfile.TemporaryDirectory() as tmp:
        points = [(int(s), args.team) for s in args.sizes.split(",") if s]
        points += [(100, int(n)) for n in args.teams.split(",") if n]
        for side, robots in points:
            setup, wall, sim = one(building(Path(tmp), side), args.strategy, robots, args.seconds)
            per = wall / max(sim, 1e-9) * 1e3
            print(f"{side:4d} m map, {robots:3d} robots: set-up {setup:6.2f} s, loop {per:8.1f} ms per "
                  f"simulated s, {per / robots:7.2f} ms/s per robot ({sim:g} s simulated)", flush=True)


if __name__ == "__main__":
    main()
