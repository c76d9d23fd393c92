"""Coordinated multi-robot exploration: utility minus cost, with the utility of targets that an
assigned robot will likely see discounted (Burgard et al. 2005).

Source: W. Burgard, M. Moors, C. Stachniss, F. Schneider, "Coordinated multi-robot exploration",
IEEE Transactions on Robotics 21(3) (2005) 376-386, section IV, Table I ("Goal assignment for
coordinated multi-robot exploration"). No public code of the authors exists; this follows the
paper's algorithm:

1. Target points are the frontier cells (free cells next to unknown) of the merged map, in
   clusters of at least ``min_cluster`` cells.
2. ``V[i, t]``: the cost of the cheapest path of robot ``i`` to target ``t`` (the paper's
   deterministic value iteration; here Dijkstra through known free cells with ``clearance``),
   divided by the largest finite cost of the decision, so that cost and utility both lie in
   [0, 1] (the paper leaves the scale to ``beta``).
3. Every utility ``U[t]`` starts at 1. While a robot is left without a target: take the pair
   ``(i, t)`` of the largest ``U[t] - beta * V[i, t]``, assign it, and lower the utility of every
   target ``t'`` by ``P(|t - t'|)``, the probability that ``t'`` is seen from ``t``; the paper
   estimates ``P`` from range data, here it falls linearly from 1 at ``t`` to 0 at
   ``visibility_range`` [m] (0: the sensor range), as the issue and most re-implementations do.

As in the paper, the assignment is recomputed for the whole team whenever a robot has reached its
target (or has none, or its navigation aborted); between those events goals stand. A robot whose
new target lies within ``keep_radius`` [m] of its current goal keeps it (no re-send). Departures:
targets within the goal tolerance of their robot are left out (they would count as reached
before being seen), and an ABORTED goal is avoided by that robot for ``blacklist_time`` [s] (the
paper's robots never meet an unreachable target; ours do, and would pick it again).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from mrexplore.grid import Point
from mrexplore.params import param
from mrexplore.robot.frontiers import frontier_clusters
from mrexplore.strategies.base import GoalStatus, Observation, StrategySpec, TeamInfo
from mrexplore.strategies.baseline_common import (
    TimedBlacklist,
    drop_near,
    passable_cost,
    point_of_flat,
    robot_distances,
)


@dataclasses.dataclass(frozen=True)
class BurgardParams:
    rate_hz: float = param(1.0, "decisions per simulated second [Hz]", gt=0.0)
    beta: float = param(1.0, "Burgard et al.: weight of the (normalised) travel cost against the "
                        "utility", ge=0.0)
    visibility_range: float = param(0.0, "targets this close to an assigned one lose utility, "
                                    "linearly (0: the sensor range) [m]", ge=0.0)
    min_cluster: int = param(3, "smallest frontier cluster whose cells are targets [cells]", ge=1)
    keep_radius: float = param(0.3, "a new target this close to the current goal keeps it [m]",
                               ge=0.0)
    blacklist_time: float = param(60.0, "an aborted goal is avoided this long [s]", ge=0.0)
    blacklist_radius: float = param(0.5, "around an aborted goal [m]", ge=0.0)
    clearance: float = param(0.2, "path cells need this clearance to mapped walls [m]", ge=0.0)


def visibility(distance: np.ndarray, visibility_range: float) -> np.ndarray:
    """``P(d)``: 1 at d = 0, falling linearly to 0 at ``visibility_range`` [m].

    Examples:
        >>> visibility(np.array([0.0, 2.5, 5.0, 9.0]), 5.0)
        array([1. , 0.5, 0. , 0. ])
    """
    return np.clip(1.0 - np.asarray(distance, dtype=float) / visibility_range, 0.0, 1.0)


def assign(cost: np.ndarray, xy: np.ndarray, beta: float, visibility_range: float,
           robots: list[int]) -> dict[int, int]:
    """Burgard et al.'s Table I: robot -> target index, greedy in the order of best
    ``U - beta V``, with the utilities discounted after each assignment.

    Args:
        cost: float64 (robots, targets) normalised path costs (``inf``: unreachable).
        xy: float64 (targets, 2) target points [m].
        beta: weight of the cost.
        visibility_range: [m], see :func:`visibility`.
        robots: the robots to assign (the others are out).
    """
    utility = np.ones(cost.shape[1])
    out: dict[int, int] = {}
    left = [i for i in robots if np.isfinite(cost[i]).any()]
    while left:
        score = utility[None, :] - beta * cost[left]
        score[~np.isfinite(cost[left])] = -np.inf
        k = int(np.argmax(score))  # ties: the lowest robot, then the lowest target
        row, t = divmod(k, cost.shape[1])
        out[left.pop(row)] = t
        utility -= visibility(np.hypot(*(xy - xy[t]).T), visibility_range)
    return out


class Burgard:
    """Burgard et al. 2005 coordinated exploration on the merged map."""

    def __init__(self, params: BurgardParams):
        self.params = params
        self.rate_hz = params.rate_hz
        self.team: TeamInfo | None = None
        self.blacklist = TimedBlacklist(0, params.blacklist_time, params.blacklist_radius)

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        self.team = team
        self.blacklist = TimedBlacklist(team.n_robots, self.params.blacklist_time,
                                        self.params.blacklist_radius)

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        assert self.team is not None
        p = self.params
        self.blacklist.update(obs)
        alive = [i for i in range(self.team.n_robots) if obs.is_alive(i)]
        if not any(obs.statuses[i] not in (GoalStatus.ACTIVE, GoalStatus.PENDING) for i in alive):
            return {}  # every robot is on its way: the assignment stands
        labels, n = frontier_clusters(obs.merged, p.min_cluster)
        targets = np.flatnonzero(labels)
        if targets.size == 0:
            return {i: None for i in alive if obs.goals[i] is not None}
        spec = obs.spec
        grid_cost = passable_cost(obs.merged, spec.resolution, p.clearance)
        cost = np.full((self.team.n_robots, targets.size), np.inf)
        for i in alive:
            usable = drop_near(labels, spec, obs.poses[i], self.team.goal_tolerance)
            usable = self.blacklist.mask_out(i, spec, usable)
            dist = robot_distances(obs, i, grid_cost, self.team.robot_radius, p.clearance)
            row = dist.ravel()[targets]
            row[usable.ravel()[targets] == 0] = np.inf
            cost[i] = row
        finite = np.isfinite(cost)
        if finite.any():
            cost = cost / max(float(cost[finite].max()), 1e-9)
        xs, ys = spec.point_of(targets // spec.cols, targets % spec.cols)
        reach = p.visibility_range or self.team.sensor_range
        chosen = assign(cost, np.column_stack([xs, ys]), p.beta, reach, alive)
        goals: dict[int, Point | None] = {}
        for i in alive:
            if i not in chosen:
                if obs.goals[i] is not None:
                    goals[i] = None
                continue
            goal = point_of_flat(spec, int(targets[chosen[i]]))
            current = obs.goals[i]
            if (current is not None and obs.statuses[i] in (GoalStatus.ACTIVE, GoalStatus.PENDING)
                    and np.hypot(goal.x - current.x, goal.y - current.y) <= p.keep_radius):
                continue
            goals[i] = goal
        return {i: g for i, g in goals.items() if g != obs.goals[i]}


SPEC = StrategySpec(
    "burgard", "Burgard et al. 2005: greedy utility minus cost, utility near assigned targets "
    "discounted", BurgardParams, Burgard,
    source="Burgard, Moors, Stachniss, Schneider, Coordinated multi-robot exploration, IEEE T-RO "
    "21(3):376-386, 2005, Table I (no public code: the paper's algorithm)")
