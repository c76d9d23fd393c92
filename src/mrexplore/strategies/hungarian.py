"""Optimal one-to-one assignment of robots to frontier clusters by path cost (Hungarian method).

Source: H. W. Kuhn, "The Hungarian method for the assignment problem", Naval Research Logistics
Quarterly 2 (1955) 83-97, as the assignment baseline of multi-robot exploration (e.g. Stachniss,
"Robotic Mapping and Exploration", Springer 2009, ch. 6, which compares it with Burgard et al.'s
greedy coordination); the solver is ``scipy.optimize.linear_sum_assignment`` (a modified
Jonker-Volgenant algorithm, the same optimum). No public ROS node is the reference here: the
frontier clusters, path costs and goal cells are those of ``nearest``
(:mod:`mrexplore.strategies.nearest`), so the two differ only in the assignment.

Every decision in which the map changed (``Observation.map_stamp``), the cost matrix
``C[robot, cluster]`` (path cost [cells] from the robot to the cluster's nearest cell on the merged
map, through known free cells with ``clearance`` to walls) is solved for the least total cost. A
robot's goal is its cluster's nearest cell; a robot whose current goal is still within
``keep_radius`` of a cell of the cluster it is assigned keeps it (no re-send, so navigation is not
restarted for a goal that moved by a cell). More robots than clusters: the optimum assigns one
robot per cluster, and each robot left over goes to its own cheapest reachable cluster (shared),
since an idle robot explores nothing. A cluster no robot can reach is left out; an ABORTED goal is
avoided by that robot for ``blacklist_time`` [s] as in ``nearest``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from mrexplore.grid import Point
from mrexplore.params import param
from mrexplore.robot.frontiers import frontier_clusters
from mrexplore.strategies.base import GoalStatus, Observation, StrategySpec, TeamInfo
from mrexplore.strategies.baseline_common import (
    NO_PATH,
    BlacklistedAssigner,
    TimedBlacklist,
    cluster_nearest,
    drop_near,
    nothing_new,
    passable_cost,
    point_of_flat,
    robot_distances,
)


@dataclasses.dataclass(frozen=True)
class HungarianParams:
    rate_hz: float = param(1.0, "decisions per simulated second [Hz]", gt=0.0)
    min_cluster: int = param(3, "smallest frontier cluster considered [cells]", ge=1)
    keep_radius: float = param(0.3, "a goal is kept while a cell of its assigned cluster is this "
                               "close [m]", ge=0.0)
    blacklist_time: float = param(60.0, "an aborted goal is avoided this long [s]", ge=0.0)
    blacklist_radius: float = param(0.5, "around an aborted goal [m]", ge=0.0)
    clearance: float = param(0.2, "path cells need this clearance to mapped walls [m]", ge=0.0)


@dataclasses.dataclass(frozen=True)
class ClusterCosts:
    """Path costs of every robot to every frontier cluster of one decision.

    Attributes:
        labels: int32 (rows, cols) cluster labels 1..n of the merged map (0: none).
        cost: float64 (robots, n) least path cost [cells] to a cell of each cluster (``inf``:
            unreachable, blacklisted, or the robot is out).
        cell: int64 (robots, n) flat index of that nearest cell (-1 when unreachable).
    """

    labels: np.ndarray
    cost: np.ndarray
    cell: np.ndarray


def cluster_costs(obs: Observation, team: TeamInfo, min_cluster: int, clearance_m: float,
                  blacklist: TimedBlacklist | None = None) -> ClusterCosts:
    """Every robot's path cost to every frontier cluster of the merged map."""
    labels, n = frontier_clusters(obs.merged, min_cluster)
    cost = np.full((team.n_robots, n), np.inf)
    cell = np.full((team.n_robots, n), -1, dtype=np.int64)
    if n == 0:
        return ClusterCosts(labels, cost, cell)
    grid_cost = passable_cost(obs.merged, obs.spec.resolution, clearance_m)
    for i in range(team.n_robots):
        if not obs.is_alive(i):
            continue
        usable = drop_near(labels, obs.spec, obs.poses[i], team.goal_tolerance)
        if blacklist is not None:
            usable = blacklist.mask_out(i, obs.spec, usable)
        usable[~np.isfinite(grid_cost)] = 0
        dist = robot_distances(obs, i, grid_cost, team.robot_radius, clearance_m)
        cost[i], cell[i] = cluster_nearest(dist, usable, n)
    return ClusterCosts(labels, cost, cell)


def optimal_assignment(cost: np.ndarray) -> dict[int, int]:
    """Robot -> cluster of least total cost, one robot per cluster; robots left over (more robots
    than reachable clusters) take their own cheapest cluster. ``inf`` entries are never used.

    Examples:
        >>> optimal_assignment(np.array([[1.0, 2.0], [1.5, 10.0]]))  # greedy would give 0->0, 1->1
        {0: 1, 1: 0}
    """
    from scipy.optimize import linear_sum_assignment  # only this strategy needs it

    if cost.size == 0:
        return {}
    finite = np.where(np.isfinite(cost), cost, NO_PATH)
    rows, cols = linear_sum_assignment(finite)
    out = {int(r): int(c) for r, c in zip(rows, cols, strict=True) if np.isfinite(cost[r, c])}
    for r in range(cost.shape[0]):
        if r not in out and np.isfinite(cost[r]).any():
            out[r] = int(np.argmin(finite[r]))
    return out


def keeps_goal(obs: Observation, i: int, labels: np.ndarray, cluster: int, radius: float) -> bool:
    """Whether robot ``i``'s goal under way lies within ``radius`` [m] of a cell of ``cluster``
    (0-based)."""
    goal = obs.goals[i]
    if goal is None or obs.statuses[i] not in (GoalStatus.ACTIVE, GoalStatus.PENDING):
        return False
    spec = obs.spec
    r, c = spec.cell_of(goal.x, goal.y)
    reach = max(1, int(round(radius / spec.resolution)))
    window = labels[max(r - reach, 0):r + reach + 1, max(c - reach, 0):c + reach + 1]
    return bool((window == cluster + 1).any())


class Hungarian(BlacklistedAssigner):
    """Least-total-cost assignment of robots to frontier clusters, re-solved when the map changes."""

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        assert self.team is not None
        p = self.params
        self.blacklist.update(obs)
        if nothing_new(obs, self.last_stamp):
            return {}  # the last solution stands
        self.last_stamp = obs.map_stamp
        costs = cluster_costs(obs, self.team, p.min_cluster, p.clearance, self.blacklist)
        assignment = optimal_assignment(costs.cost)
        goals: dict[int, Point | None] = {}
        for i in range(self.team.n_robots):
            if not obs.is_alive(i):
                continue
            if i not in assignment:
                if obs.goals[i] is not None:
                    goals[i] = None
                continue
            k = assignment[i]
            if keeps_goal(obs, i, costs.labels, k, p.keep_radius):
                continue
            goals[i] = point_of_flat(obs.spec, int(costs.cell[i, k]))
        return {i: g for i, g in goals.items() if g != obs.goals[i]}


SPEC = StrategySpec(
    "hungarian", "optimal one-to-one assignment of robots to frontier clusters by path cost "
    "(Kuhn 1955, scipy linear_sum_assignment)", HungarianParams, Hungarian,
    source="Kuhn 1955 (Naval Res. Logist. Q. 2); scipy.optimize.linear_sum_assignment; frontier "
    "clusters and path costs of mrexplore's nearest")
