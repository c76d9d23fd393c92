"""A PettingZoo ``ParallelEnv`` over the simulation: one agent per robot, each action a goal.

An environment step runs the :class:`~mrexplore.sim.loop.Simulation` from one *decision point*
to the next. A decision point is a step of the loop at which the strategy would decide (a
*decision tick*, every ``1 / decision_hz`` simulated seconds) and, with ``decide_on="idle"``, some
robot has no goal under way. The loop stops there between the two halves of that step
(:meth:`Simulation.begin_step` / :meth:`Simulation.end_step`); the agents' actions become the
goals of that very decision, sent through the loop's own decision phase by an internal strategy
(:class:`_Hand`), so they pass the same checks and navigation as any strategy's goals.

Reward of an agent for a step: ``area_weight`` x the explorable area [m^2] newly known (right) in
the merged map (or, with ``area_reward="own"``, in its own map) minus ``distance_weight`` x the
distance [m] its robot travelled. The episode *terminates* when the stop rule says ``explored``
and is *truncated* at ``sim.max_time`` or when the run stalls (``sim.stall_time``).

Seeding: ``reset(seed=s)`` runs the scenario with seed ``s``; ``reset()`` after that draws the
next scenario seed from a generator seeded with ``s``, so a sequence of episodes repeats too. The
very first ``reset()`` without a seed runs the scenario's own seed (mrexplore's rule: no run
depends on entropy).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from pettingzoo import ParallelEnv

from mrexplore.config import Scenario
from mrexplore.env.config import EnvConfig
from mrexplore.env.features import FrontierTargets, crop, frontier_targets, map_codes, nearest
from mrexplore.env.spaces import AgentSpaces
from mrexplore.grid import Point
from mrexplore.params import check_ranges, replace_checked
from mrexplore.robot.merge import paste
from mrexplore.sim.loop import Simulation
from mrexplore.sim.schedule import EPS
from mrexplore.sim.stop import UNDER_WAY
from mrexplore.strategies import Observation, TeamInfo
from mrexplore.world import World, load_world

TERMINAL = "explored"  # the one stop reason that ends an episode as terminated; others truncate


class _Hand:
    """The environment's hand in the loop: a strategy whose goals are the agents' last actions."""

    def __init__(self, rate_hz: float):
        self.rate_hz = rate_hz
        self.pending: dict[int, Point | None] = {}

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        self.pending = {}

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        goals, self.pending = self.pending, {}
        return goals


class ExplorationEnv(ParallelEnv):
    """Multi-robot exploration as a parallel multi-agent environment (agents ``robot_0`` ...).

    Args:
        scenario: the run of each episode (world, starts, team, every simulator parameter,
            ``sim.max_time``); its ``strategy`` is not used. Default: ``Scenario()``.
        config: the environment's parameters (:class:`EnvConfig`).
        world: the world, if not the scenario's (a generated map, say); loaded once.
        **settings: :class:`EnvConfig` fields to change (checked, with "did you mean").
    """

    metadata = {"name": "mrexplore_explore_v0", "render_modes": []}
    render_mode = None

    def __init__(self, scenario: Scenario | None = None, config: EnvConfig | None = None, *,
                 world: World | None = None, **settings: Any):
        self.scenario = (scenario if scenario is not None else Scenario()).check()
        self.config = replace_checked(config if config is not None else EnvConfig(), settings, "env")
        check_ranges(self.config, "env")
        self.world = world if world is not None else load_world(self.scenario.world)
        n = self.scenario.robots
        self.possible_agents = [f"robot_{i}" for i in range(n)]
        self.agents: list[str] = []
        self._spaces = {a: AgentSpaces(self.config, self.world.truth.spec, n) for a in self.possible_agents}
        self.np_random: np.random.Generator | None = None  # draws the seeds of unseeded resets
        self.sim: Simulation | None = None
        self.team: TeamInfo | None = None
        self.reason: str | None = None  # the stop reason once the run ended
        self._hand = _Hand(self.config.decision_hz)
        self._t = 0.0  # [s] time of the step the loop stands in
        self._step_index = 0  # the loop step it stands in
        self._known: list[int] = []  # per robot: explorable cells known right at the last step
        self._travelled: list[float] = []  # per robot: distance [m] at the last step
        self._targets: list[np.ndarray] = []  # per robot: offered goal points (k, 2) [m]

    # -- spaces ------------------------------------------------------------------------------
    def observation_space(self, agent: str):
        return self._spaces[agent].observation

    def action_space(self, agent: str):
        return self._spaces[agent].action

    # -- episodes ----------------------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict | None = None):
        """Start an episode; ``options`` is accepted (the API passes it) and not used.

        Returns:
            ``(observations, infos)`` of the first decision point (time 0).
        """
        episode_seed = self._episode_seed(seed)
        self._hand = _Hand(self.config.decision_hz)
        self.sim = Simulation(dataclasses.replace(self.scenario, seed=episode_seed), world=self.world,
                              strategy=self._hand)
        self.team = self.sim.team_info()
        self._hand.reset(self.team, self.sim.strategy_rng)
        self.agents = list(self.possible_agents)
        self.reason = None
        self._step_index = 0
        self._advance()
        self._known = self._known_cells()
        self._travelled = [r.distance for r in self.sim.robots]
        observations = self._observe()
        zero = [0.0] * len(self.possible_agents)
        return observations, self._infos(zero, zero)

    def _episode_seed(self, seed: int | None) -> int:
        if seed is not None:
            self.np_random = np.random.default_rng(seed)
            return int(seed)
        if self.np_random is None:
            self.np_random = np.random.default_rng(self.scenario.seed)
            return self.scenario.seed
        return int(self.np_random.integers(2**31))

    def step(self, actions: dict[str, Any]):
        """Apply the live agents' actions (an agent left out keeps its goal) and run the loop
        to the next decision point or to the end of the run.

        Returns:
            ``(observations, rewards, terminations, truncations, infos)`` of the live agents.
        """
        sim = self.sim
        if sim is None or not self.agents:
            raise RuntimeError("step() needs reset() first (the episode is over or not started)")
        goals: dict[int, Point | None] = {}
        invalid = [False] * len(self.possible_agents)
        for agent in self.agents:
            if agent in actions:
                i = self.possible_agents.index(agent)
                goal, invalid[i] = self._goal(i, actions[agent])
                if goal is not None:
                    goals[i] = goal
        self._hand.pending = goals
        sim._decide(self._t)  # the loop's own decision phase: its checks, its goal sending
        reason = sim.end_step(self._t)
        self._step_index += 1
        if reason is None:
            self._advance()
        else:
            self.reason = reason
        area, distance = self._progress()
        w = self.config
        rewards = {a: float(w.area_weight * area[i] - w.distance_weight * distance[i])
                   for i, a in enumerate(self.possible_agents) if a in self.agents}
        observations = self._observe()
        infos = self._infos(area, distance, invalid)
        done = self.reason is not None
        terminations = {a: done and self.reason == TERMINAL for a in self.agents}
        truncations = {a: done and self.reason != TERMINAL for a in self.agents}
        if done:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def close(self) -> None:
        self.sim = None

    # -- the loop between decision points ----------------------------------------------------
    def _advance(self) -> None:
        """Run loop steps until a decision point (stopped before its decision phase, at time
        ``self._t``) or a stop reason (``self.reason``)."""
        sim = self.sim
        assert sim is not None
        while True:
            t = sim.begin_step(self._step_index)
            self._t = t
            if sim.decide.due(t) and self._decision_point(t):
                return
            # a tick that is no decision point: the agents' goals stand (a strategy returning {})
            reason = sim.end_step(t)
            self._step_index += 1
            if reason is not None:
                self.reason = reason
                return

    def _decision_point(self, t: float) -> bool:
        """Whether the decision tick at ``t`` [s] is a decision point. None is at or after
        ``sim.max_time``: the run ends at that time's evaluation whatever the agents choose."""
        sim = self.sim
        assert sim is not None
        if t >= self.scenario.sim.max_time - EPS:
            return False
        if self.config.decide_on == "period":
            return True
        return any(r.nav.status not in UNDER_WAY for r in sim.robots if r.alive)

    def _goal(self, i: int, action: Any) -> tuple[Point | None, bool]:
        """The goal an action of robot ``i`` sends (None: keep the current one) and whether the
        action was invalid (a masked cluster: kept as "keep")."""
        sim = self.sim
        assert sim is not None
        space = self._spaces[self.possible_agents[i]].action
        if not space.contains(np.asarray(action, dtype=space.dtype)):
            raise ValueError(f"action {action!r} of robot_{i} is not in its action space {space}")
        if self.config.action == "frontier":
            k = int(action)
            if k == 0:
                return None, False
            if k > len(self._targets[i]):
                return None, True
            return Point(*map(float, self._targets[i][k - 1])), False
        pose = sim.robots[i].pose
        half = 0.5 * self.config.crop_cells * self.config.crop_downsample * sim.spec.resolution
        spec = sim.merged_spec
        x0, x1, y0, y1 = spec.bounds
        inset = 0.5 * spec.resolution  # a cell centre at most: always on the merged map
        a = np.asarray(action, dtype=float)
        x = float(np.clip(pose.x + a[0] * half, x0 + inset, x1 - inset))
        y = float(np.clip(pose.y + a[1] * half, y0 + inset, y1 - inset))
        current = sim.robots[i].nav.goal
        if current is not None and spec.cell_of(x, y) == spec.cell_of(current.x, current.y):
            return None, False  # the cell of the current goal: keep it rather than re-send it
        return Point(x, y), False

    # -- reward ------------------------------------------------------------------------------
    def _known_cells(self) -> list[int]:
        """Per robot: explorable cells known right, in the map its area reward counts."""
        sim = self.sim
        assert sim is not None
        if self.config.area_reward == "team":
            merged = paste(sim.merged, sim.merged_spec, sim.spec)
            return [sim.explorable.correct(merged)] * len(sim.robots)
        return [sim.explorable.correct(paste(r.belief.published, r.belief.published_spec, sim.spec))
                for r in sim.robots]

    def _progress(self) -> tuple[list[float], list[float]]:
        """Per robot: newly known explorable area [m^2] and distance travelled [m] since the
        last call."""
        sim = self.sim
        assert sim is not None
        known = self._known_cells()
        travelled = [r.distance for r in sim.robots]
        cell = sim.spec.resolution ** 2
        area = [(now - before) * cell for now, before in zip(known, self._known, strict=True)]
        distance = [now - before for now, before in zip(travelled, self._travelled, strict=True)]
        self._known, self._travelled = known, travelled
        return area, distance

    # -- observations ------------------------------------------------------------------------
    def _observe(self) -> dict[str, dict[str, np.ndarray]]:
        """Each live agent's observation (new arrays); remembers the goal points it offers."""
        sim = self.sim
        assert sim is not None
        c = self.config
        assert self.team is not None
        merged = sim.merged, sim.merged_spec
        shared = (map_codes(merged[0]), frontier_targets(*merged, c.min_cluster)) \
            if c.map_source == "merged" else None
        self._targets = []
        out = {}
        for i, robot in enumerate(sim.robots):
            grid, spec = merged if shared else (robot.belief.published, robot.belief.published_spec)
            codes, targets = shared or (map_codes(grid), frontier_targets(grid, spec, c.min_cluster))
            chosen = nearest(targets, robot.pose.x, robot.pose.y, c.n_frontiers, self.team.goal_tolerance)
            self._targets.append(targets.points[chosen])
            agent = self.possible_agents[i]
            if agent in self.agents:
                out[agent] = self._agent_observation(i, codes, spec, targets, chosen)
        return out

    def _agent_observation(self, i: int, codes: np.ndarray, spec, targets: FrontierTargets,
                           chosen: np.ndarray) -> dict[str, np.ndarray]:
        sim = self.sim
        assert sim is not None
        s = self._spaces[self.possible_agents[i]]
        c = self.config
        pose = sim.robots[i].pose
        obs = {"map": crop(codes, spec, pose.x, pose.y, c.crop_cells, c.crop_downsample),
               "pose": s.clip([pose.x, pose.y, math.remainder(pose.yaw, math.tau)], s.pose_low, s.pose_high)}
        if len(sim.robots) > 1:
            mates = [(r.pose.x - pose.x, r.pose.y - pose.y, math.remainder(r.pose.yaw - pose.yaw, math.tau))
                     for j, r in enumerate(sim.robots) if j != i]
            obs["teammates"] = s.clip(mates, s.mate_low, s.mate_high)
        nav = sim.robots[i].nav
        goal = [0.0, 0.0, 0.0]
        if nav.goal is not None:
            goal = [nav.goal.x - pose.x, nav.goal.y - pose.y, float(nav.status in UNDER_WAY)]
        obs["goal"] = s.clip(goal, s.goal_low, s.goal_high)
        fronts = np.zeros((c.n_frontiers, 3))
        fronts[:chosen.size, 0] = targets.points[chosen, 0] - pose.x
        fronts[:chosen.size, 1] = targets.points[chosen, 1] - pose.y
        fronts[:chosen.size, 2] = targets.sizes[chosen]
        obs["frontiers"] = s.clip(fronts, s.front_low, s.front_high)
        if c.action == "frontier":
            obs["action_mask"] = self._mask(i)
        return obs

    def _mask(self, i: int) -> np.ndarray:
        mask = np.zeros(self.config.n_frontiers + 1, dtype=np.int8)
        mask[0] = 1  # keeping the goal (or having none) is always allowed
        mask[1:1 + len(self._targets[i])] = 1
        return mask

    def _infos(self, area: list[float], distance: list[float],
               invalid: list[bool] | None = None) -> dict[str, dict[str, Any]]:
        sim = self.sim
        assert sim is not None
        trace = sim.trace
        completeness = trace.completeness[-1] if trace.completeness else 0.0
        infos = {}
        for i, agent in enumerate(self.possible_agents):
            if agent not in self.agents:
                continue
            info: dict[str, Any] = {"time": self._t, "stop_reason": self.reason,
                                    "completeness": float(completeness), "area_m2": float(area[i]),
                                    "distance_m": float(distance[i]),
                                    "invalid_action": bool(invalid[i]) if invalid else False}
            if self.config.action == "frontier":
                info["action_mask"] = self._mask(i)
            infos[agent] = info
        return infos
