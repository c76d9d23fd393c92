"""The RL environments: PettingZoo's and Gymnasium's own checkers, seeding, decision points, ends.

Episodes are short (the warehouse, 3 to 12 simulated seconds), so the file runs in seconds.
"""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
pytest.importorskip("gymnasium")

import gymnasium  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test  # noqa: E402

from mrexplore.config import Scenario, SimConfig, TimingConfig  # noqa: E402
from mrexplore.env import GYM_ID, EnvConfig, ExplorationEnv, register_envs  # noqa: E402
from mrexplore.env.features import frontier_targets, nearest  # noqa: E402
from mrexplore.grid import Point  # noqa: E402
from mrexplore.params import ParameterError  # noqa: E402
from mrexplore.robot.merge import paste  # noqa: E402
from mrexplore.sim.loop import Simulation  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def short(max_time: float = 8.0, **sim) -> Scenario:
    # exact timing: in 8 s every robot must have moved, which a late start-up phase can prevent
    return Scenario(world="warehouse", sim=SimConfig(max_time=max_time, **sim),
                    timing=TimingConfig(vary=False))


def first_valid(observations, k: int = 1) -> dict:
    """Each agent's ``k``-th offered cluster when there is one, else keep."""
    return {a: k if o["action_mask"][k] else 0 for a, o in observations.items()}


@pytest.mark.parametrize("settings", [
    {},
    {"action": "point"},
    {"map_source": "own", "area_reward": "own", "decide_on": "idle", "decision_hz": 2.0},
])
def test_pettingzoo_parallel_api(settings):
    parallel_api_test(ExplorationEnv(short(6.0), **settings), num_cycles=100)


@pytest.mark.parametrize(("robots", "action"), [(1, "frontier"), (1, "point"), (3, "frontier")])
def test_gymnasium_check_env(robots, action):
    register_envs()
    register_envs()  # a second call is a no-op
    scenario = dataclasses.replace(short(6.0), robots=robots)
    env = gymnasium.make(GYM_ID, scenario=scenario, action=action)
    check_env(env.unwrapped)  # with the spec: the seeding and determinism checks run too
    if robots > 1:
        assert env.action_space == gymnasium.spaces.MultiDiscrete([9, 9, 9])
        assert env.observation_space["map"].shape == (3, 64, 64)


def rollout(env: ExplorationEnv, seed: int | None, policy=first_valid):
    observations, _ = env.reset(seed=seed)
    steps = [observations]
    while env.agents:
        observations, rewards, terminations, truncations, infos = env.step(policy(observations))
        steps.append((observations, rewards, terminations, truncations, infos))
    return steps


def same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and np.array_equal(a, b)
    return a == b


def test_same_seed_same_episode_and_unseeded_resets_follow_the_seed():
    one, two = ExplorationEnv(short(5.0)), ExplorationEnv(short(5.0))
    assert same(rollout(one, 4), rollout(two, 4))
    assert one.sim.scenario.seed == 4
    rollout(one, None)
    rollout(two, None)
    assert one.sim.scenario.seed == two.sim.scenario.seed != 4  # drawn from the seed-4 generator
    fresh = ExplorationEnv(short())
    fresh.reset()
    assert fresh.sim.scenario.seed == short().seed  # no seed ever given: the scenario's own


def test_actions_take_effect_at_their_decision_like_a_strategy_goal():
    """Action 1 at time 0, then keep: the same run as a strategy sending those goals at 0."""

    class FirstOffered:
        rate_hz = 1.0

        def reset(self, team, rng):
            self.team, self.done = team, False

        def decide(self, obs):
            if self.done:
                return {}
            self.done = True
            targets = frontier_targets(obs.merged, obs.spec, EnvConfig().min_cluster)
            return {i: Point(*targets.points[nearest(targets, p.x, p.y, 8, self.team.goal_tolerance)[0]])
                    for i, p in enumerate(obs.poses)}

    scenario = short(12.0)
    run = Simulation(scenario, strategy=FirstOffered()).run()
    env = ExplorationEnv(scenario)
    observations, _ = env.reset(seed=scenario.seed)
    env.step({a: 1 for a in observations})
    while env.agents:
        env.step({a: 0 for a in env.agents})
    assert env.sim.trace.poses == run.trace.poses
    assert env.sim.trace.completeness == run.trace.completeness


def known_right(sim) -> int:
    """Explorable cells the merged map knows right (the evaluator's count)."""
    return sim.explorable.correct(paste(sim.merged, sim.merged_spec, sim.spec))


def test_rewards_pay_new_area_and_charge_distance():
    env = ExplorationEnv(short(), distance_weight=0.5)
    env.reset(seed=1)
    at_start = known_right(env.sim)
    area, travelled, returns = 0.0, np.zeros(3), np.zeros(3)
    while env.agents:
        _, rewards, _, _, infos = env.step({a: 1 for a in env.agents})
        area += infos["robot_0"]["area_m2"]
        travelled += [infos[a]["distance_m"] for a in env.possible_agents]
        returns += [rewards[a] for a in env.possible_agents]
    assert area == pytest.approx((known_right(env.sim) - at_start) * env.sim.spec.resolution ** 2)
    assert area > 10.0 and travelled.min() > 0.0
    assert travelled == pytest.approx([r.distance for r in env.sim.robots])
    assert returns == pytest.approx(area - 0.5 * travelled)


def test_explored_terminates_and_the_time_limit_truncates():
    env = ExplorationEnv(short(60.0, stop_at=0.2))
    *_, (observations, _, terminations, truncations, infos) = rollout(env, 1)
    assert all(terminations.values()) and not any(truncations.values())
    assert set(terminations) == set(env.possible_agents) == set(observations)
    assert infos["robot_0"]["stop_reason"] == "explored" and env.agents == []
    env = ExplorationEnv(short(3.0))
    steps = rollout(env, 1)
    assert all(steps[-1][3].values()) and not any(steps[-1][2].values())
    assert steps[-1][4]["robot_0"]["time"] == pytest.approx(3.0)
    assert len(steps) == 1 + 3  # decisions at 0, 1, 2 s; none at the limit itself
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


def test_idle_decisions_come_only_when_a_robot_needs_a_goal():
    env = ExplorationEnv(short(10.0), decide_on="idle")
    steps = rollout(env, 1)
    periodic = rollout(ExplorationEnv(short(10.0)), 1)
    assert len(steps) < len(periodic)
    for observations, *_ in steps[1:-1]:
        assert any(o["goal"][2] == 0.0 for o in observations.values())


def test_a_masked_action_keeps_the_goal_and_says_so():
    env = ExplorationEnv(short(), n_frontiers=60)
    observations, _ = env.reset(seed=1)
    mask = observations["robot_0"]["action_mask"]
    assert not mask.all()
    masked = int(np.flatnonzero(mask == 0)[0])
    _, _, _, _, infos = env.step({"robot_0": masked})
    assert infos["robot_0"]["invalid_action"] and env.sim.robots[0].nav.goal is None
    with pytest.raises(ValueError, match="not in its action space"):
        env.step({"robot_0": 61})


def test_point_actions_send_a_goal_in_the_crop():
    env = ExplorationEnv(short(), action="point")
    observations, _ = env.reset(seed=1)
    pose = env.sim.robots[0].pose
    env.step({"robot_0": np.array([0.5, 0.0], dtype=np.float32)})
    goal = env.sim.robots[0].nav.goal
    half = 0.5 * 64 * 4 * 0.1
    assert goal == pytest.approx((pose.x + 0.5 * half, pose.y))


def test_bad_settings_are_refused_with_the_key():
    with pytest.raises(ParameterError, match="did you mean 'n_frontiers'"):
        ExplorationEnv(short(), n_frontier=3)
    with pytest.raises(ParameterError, match="env.action"):
        ExplorationEnv(short(), action="teleport")


@pytest.mark.parametrize("index", range(2))
def test_the_examples_of_docs_rl_run(index):
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "rl.md").read_text(), flags=re.S)
    assert len(blocks) == 2
    exec(compile(blocks[index], f"rl.md[{index}]", "exec"), {})


def test_random_policy_example_runs():
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "rl_random.py"), "--max-time", "5",
                           "--episodes", "2"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 2 and all("time_limit" in line for line in lines)
