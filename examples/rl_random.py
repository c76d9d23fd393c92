"""A random policy in the multi-agent exploration environment (needs ``pip install mrexplore[rl]``).

Each robot picks, at each decision point, one of the actions its mask allows (keep the goal, or
one of the offered frontier clusters) at random; the episode runs to its end and the script
prints one line per episode: steps, simulated time, the team's return, completeness and why it
ended. Run: ``python examples/rl_random.py --world warehouse --max-time 60 --episodes 2``.
"""

from __future__ import annotations

import argparse

import numpy as np

from mrexplore.config import Scenario, SimConfig
from mrexplore.env import ExplorationEnv


def rollout(env: ExplorationEnv, seed: int | None, rng: np.random.Generator) -> dict:
    """One episode of uniformly random valid actions; its totals."""
    observations, infos = env.reset(seed=seed)
    steps, team_return = 0, 0.0
    while env.agents:
        actions = {agent: int(rng.choice(np.flatnonzero(observations[agent]["action_mask"])))
                   for agent in env.agents}
        observations, rewards, terminations, truncations, infos = env.step(actions)
        steps += 1
        team_return += sum(rewards.values())
    last = next(iter(infos.values()))
    return {"steps": steps, "time_s": last["time"], "return": team_return,
            "completeness": last["completeness"], "stop_reason": last["stop_reason"]}


def main(argv: list[str] | None = None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="warehouse")
    parser.add_argument("--robots", type=int, default=3)
    parser.add_argument("--max-time", type=float, default=60.0, help="episode length [s] (simulated)")
    parser.add_argument("--episodes", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode and of the policy")
    args = parser.parse_args(argv)
    scenario = Scenario(world=args.world, robots=args.robots, sim=SimConfig(max_time=args.max_time))
    env = ExplorationEnv(scenario)
    policy_rng = np.random.default_rng(args.seed)
    results = []
    for episode in range(args.episodes):
        # the first reset is seeded; the next ones draw their seeds from it (Gymnasium's habit)
        result = rollout(env, args.seed if episode == 0 else None, policy_rng)
        results.append(result)
        print(f"episode {episode}: {result['steps']} steps, {result['time_s']:.1f} s simulated, "
              f"return {result['return']:.2f}, completeness {result['completeness']:.3f}, "
              f"{result['stop_reason']}")
    env.close()
    return results


if __name__ == "__main__":
    main()
