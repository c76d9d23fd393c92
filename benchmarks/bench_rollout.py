"""What the trajectory rollout costs per simulated second, timed inside a run.

Run: ``python benchmarks/bench_rollout.py [--world office --start near --strategy cfe
--seconds 60 --robots 3 --seed 1]``. Runs one simulation in this process with
``_rollout.create_trajectories`` (TrajectoryPlanner's createTrajectories: every sample rolled out
and scored) timed at each call, where the run leaves the costmap and distance grids in cache, and
prints the calls per simulated second, the time per call and their product, the rollout's cost per
simulated second for the whole team. The run is repeated ``--repeat`` times (same seed, so the
same calls) and each call's best time is kept, which takes out the other processes' noise. Then
it replays the first ``--replay`` calls through the fast path and the exact path
(``exact=True``: every sample integrated by ``generate`` and every outline walked) alternately
in the same process: their per-call times, the ratio, and the number of calls whose choice
differs (must be 0). Not collected by pytest (it lives outside ``tests/``).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from machine_info import machine

from mrexplore import _rollout
from mrexplore.config import Scenario, SimConfig
from mrexplore.sim.loop import Simulation


def run(args: argparse.Namespace) -> tuple[float, list[float], list[tuple]]:
    """One run: its simulated time, each rollout call's wall time [s], the first calls' inputs."""
    original = _rollout.create_trajectories
    spent: list[float] = []
    kept: list[tuple] = []

    def timed(*a, **k):
        t0 = time.perf_counter()
        out = original(*a, **k)
        spent.append(time.perf_counter() - t0)
        if len(kept) < args.replay:
            kept.append((tuple(x.copy() if isinstance(x, np.ndarray) else x for x in a), k, out))
        return out

    _rollout.create_trajectories = timed
    try:
        scenario = Scenario(world=args.world, start=args.start, strategy=args.strategy,
                            seed=args.seed, robots=args.robots,
                            sim=SimConfig(max_time=args.seconds))
        result = Simulation(scenario).run()
    finally:
        _rollout.create_trajectories = original
    return float(result.metrics["sim_time_s"]), spent, kept


def replay(kept: list[tuple], rounds: int) -> tuple[float, float, int]:
    """Fast and exact per-call times [s] (best round, calls alternating) and differing choices."""
    fast = exact = float("inf")
    # the planner passes every argument by position, ``exact`` last
    kept = [(a[:-1], k, out) for a, k, out in kept]
    differ = sum(_rollout.create_trajectories(*a, False, **k) != _rollout.create_trajectories(
        *a, True, **k) for a, k, _ in kept)
    differ += sum(_rollout.create_trajectories(*a, False, **k) != out for a, k, out in kept)
    for _ in range(rounds):
        t_fast = t_exact = 0.0
        for a, k, _ in kept:
            t0 = time.perf_counter()
            _rollout.create_trajectories(*a, False, **k)
            t1 = time.perf_counter()
            _rollout.create_trajectories(*a, True, **k)
            t_fast += t1 - t0
            t_exact += time.perf_counter() - t1
        fast, exact = min(fast, t_fast / len(kept)), min(exact, t_exact / len(kept))
    return fast, exact, differ


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="office")
    parser.add_argument("--start", default="near")
    parser.add_argument("--strategy", default="cfe")
    parser.add_argument("--robots", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated time limit [s]")
    parser.add_argument("--repeat", type=int, default=3, help="runs; each call's best time is kept")
    parser.add_argument("--replay", type=int, default=300, help="calls replayed fast vs exact")
    parser.add_argument("--rounds", type=int, default=5, help="replay rounds (the best is kept)")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    sim_time, spent, kept = run(args)
    for _ in range(args.repeat - 1):
        again = run(args)[1]
        if len(again) != len(spent):
            sys.exit("the repeated run made a different number of calls: not deterministic")
        spent = list(np.minimum(spent, again))
    per_call = float(np.mean(spent))
    rate = len(spent) / sim_time
    print(f"run: {args.world} {args.start} {args.strategy}, {args.robots} robots, seed {args.seed}, "
          f"{sim_time:.1f} simulated s, {len(spent)} rollout calls")
    print(f"in the run (best of {args.repeat}): {rate:.1f} calls per simulated s x "
          f"{per_call * 1e6:.1f} us per call (median {float(np.median(spent)) * 1e6:.1f} us) = "
          f"{rate * per_call * 1e3:.3f} ms of rollout per simulated s")
    fast, exact, differ = replay(kept, args.rounds)
    print(f"replayed {len(kept)} calls: fast {fast * 1e6:.1f} us/call, exact {exact * 1e6:.1f} us/call, "
          f"ratio {exact / fast:.1f}x, differing choices {differ}")
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
