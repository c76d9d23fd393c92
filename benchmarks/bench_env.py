"""Environment steps per second of the RL environments (``mrexplore.env``), random valid actions.

Run: ``python benchmarks/bench_env.py [--repeat N] [--max-time S]``. Prints the machine, then for
each case one line: environment steps per wall second, simulated seconds per step, the real-time
factor (simulated / wall seconds) and the share of the wall time that the environment's own work
takes (observations, masks, rewards; the rest is the simulation loop); steps per CPU second
(this process's CPU time) says the same on a machine shared with other work. Each case is whole
episodes from ``reset(seed=1)`` to their end (``sim.max_time``); the policy draws uniformly
among each agent's valid actions from a generator seeded 0, so a run repeats exactly. The
median of ``--repeat`` episodes is printed.

Not collected by pytest (it lives outside ``tests/``). A speed claim in the docs quotes this output.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np
from machine_info import machine

CASES = [  # (label, scenario settings, environment settings)
    ("warehouse, 3 robots, frontier, every 1 s", {}, {}),
    ("warehouse, 3 robots, frontier, idle robots only", {}, {"decide_on": "idle"}),
    ("warehouse, 3 robots, point, every 1 s", {}, {"action": "point"}),
    ("warehouse, 1 robot, frontier, every 1 s", {"robots": 1}, {}),
    ("office, 3 robots, frontier, every 1 s", {"world": "office"}, {}),
    ("office, 3 robots, frontier, own maps, every 1 s", {"world": "office"},
     {"map_source": "own", "area_reward": "own"}),
]


def episode(env, policy: np.random.Generator) -> tuple[int, float, float, float, float]:
    """One episode: (env steps, simulated s, wall s, wall s in the environment's own work, CPU s
    of this process)."""
    own = 0.0
    observe, progress = env._observe, env._progress  # timed wrappers around the env's own work

    def timed(fn):
        def call(*args):
            nonlocal own
            t0 = time.perf_counter()
            out = fn(*args)
            own += time.perf_counter() - t0
            return out
        return call

    env._observe, env._progress = timed(observe), timed(progress)
    t0, cpu0 = time.perf_counter(), time.process_time()
    observations, _ = env.reset(seed=1)
    steps = 0
    while env.agents:
        actions = {}
        for agent in env.agents:
            obs = observations[agent]
            if "action_mask" in obs:
                actions[agent] = int(policy.choice(np.flatnonzero(obs["action_mask"])))
            else:
                actions[agent] = policy.uniform(-1.0, 1.0, 2).astype(np.float32)
        observations, *_ = env.step(actions)
        steps += 1
    wall, cpu = time.perf_counter() - t0, time.process_time() - cpu0
    env._observe, env._progress = observe, progress
    return steps, env.sim.trace.time[-1], wall, own, cpu


def main() -> None:
    from mrexplore.config import Scenario, SimConfig
    from mrexplore.env import ExplorationEnv

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--max-time", type=float, default=120.0, help="episode length [s] (simulated)")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print(f"episodes of {args.max_time:g} s simulated, median of {args.repeat}")
    print(f"load average (1, 5, 15 min): {', '.join(f'{v:.1f}' for v in os.getloadavg())}")
    print(f"{'case':50} {'steps':>6} {'steps/s':>8} {'per CPU s':>9} {'sim s/step':>10} {'RTF':>7} "
          f"{'env share':>9}  end")
    for label, scenario_settings, env_settings in CASES:
        settings = {"world": "warehouse", **scenario_settings}
        scenario = Scenario(**settings, sim=SimConfig(max_time=args.max_time))
        env = ExplorationEnv(scenario, **env_settings)
        runs = [episode(env, np.random.default_rng(0)) for _ in range(args.repeat)]
        steps, sim_s = runs[0][:2]
        wall = statistics.median(r[2] for r in runs)
        cpu = statistics.median(r[4] for r in runs)
        own = statistics.median(r[3] / r[2] for r in runs)
        print(f"{label:50} {steps:6d} {steps / wall:8.1f} {steps / cpu:9.1f} {sim_s / steps:10.2f} "
              f"{sim_s / wall:6.1f}x {own:8.1%}  {env.reason}")


if __name__ == "__main__":
    main()
