"""Nearest-frontier exploration for a team (Yamauchi 1998, "Frontier-based exploration using
multiple robots").

Each robot heads for the reachable frontier cluster nearest to it by path on the merged map; no two
robots take the same cluster (pairs are taken greedily, shortest path first). A robot keeps its goal
while the goal is still on a frontier and its navigation is under way; a goal that aborted is
avoided by that robot for ``blacklist_time`` seconds.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from mrexplore import _kernels
from mrexplore.grid import OCCUPIED, UNKNOWN, Point, disc_cells
from mrexplore.params import param
from mrexplore.robot.frontiers import frontier_clusters
from mrexplore.robot.planning import changed_tiles, too_close, too_close_reach
from mrexplore.strategies.base import GoalStatus, Observation, StrategySpec, TeamInfo


@dataclasses.dataclass(frozen=True)
class NearestParams:
    rate_hz: float = param(1.0, "decisions per simulated second [Hz]", gt=0.0)
    min_cluster: int = param(3, "smallest frontier cluster considered [cells]", ge=1)
    keep_radius: float = param(0.3, "a goal stays valid while a frontier cell is this close [m]", ge=0.0)
    blacklist_time: float = param(60.0, "an aborted goal is avoided this long [s]", ge=0.0)
    blacklist_radius: float = param(0.5, "around an aborted goal [m]", ge=0.0)
    clearance: float = param(0.2, "path cells need this clearance to mapped walls [m]", ge=0.0)


_TILE = 64  # [cells] the blocks in which nearest's step costs are brought up to date


def cost_grid(merged: np.ndarray, resolution: float, clearance: float) -> np.ndarray:
    """nearest's step costs of a merged map: 1 on known free cells whose clearance to the
    mapped walls is at least ``clearance`` [m], ``inf`` elsewhere (unknown, walls, too near)."""
    cost = np.ones(merged.shape)
    cost[(merged == UNKNOWN) | (merged == OCCUPIED)] = np.inf
    cost[too_close(merged, resolution, clearance)] = np.inf  # clearance() < it, windowed
    return cost


class Nearest:
    """Greedy nearest-frontier assignment on the merged map."""

    def __init__(self, params: NearestParams):
        self.params = params
        self.rate_hz = params.rate_hz
        self.team: TeamInfo | None = None
        self.blacklist: list[list[tuple[float, float, float]]] = []
        # the merged map the last step costs were made from, and those costs (updated in place)
        self._costs: tuple[np.ndarray, np.ndarray] | None = None

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        self.team = team
        self.blacklist = [[] for _ in range(team.n_robots)]
        self._costs = None

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        assert self.team is not None
        p = self.params
        self._update_blacklist(obs)
        labels, n = frontier_clusters(obs.merged, p.min_cluster)
        keep = self._keepers(obs, labels)
        taken = {int(labels[c]) for c in keep.values() if labels[c] > 0}
        free_robots = [i for i in range(self.team.n_robots) if i not in keep]
        if n == 0 or not free_robots:
            return {}
        cost = self._cost(obs.merged)
        candidates = []
        for i in free_robots:
            for dist, lab, cell in self._nearest_clusters(obs, i, cost, labels, n):
                candidates.append((dist, i, lab, cell))
        candidates.sort()
        goals: dict[int, Point | None] = {}
        for _, i, lab, cell in candidates:
            if i in goals or lab in taken:
                continue
            taken.add(lab)
            goals[i] = Point(*obs.spec.point_of(*cell))
        for i in free_robots:
            if i not in goals and obs.goals[i] is not None:
                goals[i] = None
        return {i: g for i, g in goals.items() if g != obs.goals[i]}

    def _update_blacklist(self, obs: Observation) -> None:
        for i, status in enumerate(obs.statuses):
            goal = obs.goals[i]
            entries = [e for e in self.blacklist[i] if obs.time - e[2] < self.params.blacklist_time]
            if status == GoalStatus.ABORTED and goal is not None and not any(
                    (e[0], e[1]) == (goal.x, goal.y) for e in entries):
                entries.append((goal.x, goal.y, obs.time))
            self.blacklist[i] = entries

    def _keepers(self, obs: Observation, labels: np.ndarray) -> dict[int, tuple[int, int]]:
        """Robots whose current goal is still worth following, with the goal's cell."""
        keep = {}
        reach = max(1, int(round(self.params.keep_radius / obs.spec.resolution)))
        for i, goal in enumerate(obs.goals):
            if goal is None or obs.statuses[i] not in (GoalStatus.ACTIVE, GoalStatus.PENDING):
                continue
            r, c = obs.spec.cell_of(goal.x, goal.y)
            window = labels[max(r - reach, 0):r + reach + 1, max(c - reach, 0):c + reach + 1]
            if window.any():
                keep[i] = (r, c)
        return keep

    def _cost(self, merged: np.ndarray) -> np.ndarray:
        """Step costs over known free space with clearance; unknown and walls are impassable.

        Computed again only near the blocks of the map that changed since the last decision
        (:func:`cost_grid` of each changed block's cells within ``too_close_reach``, from the map
        within twice that: a cell's cost depends on no cell farther), the same values as
        computing the whole grid (``tests/strategies/test_nearest.py``)."""
        assert self.team is not None
        res, clearance = self.team.resolution, self.params.clearance
        kept = self._costs
        if kept is None or kept[0].shape != merged.shape:
            cost = cost_grid(merged, res, clearance)
        else:
            old, cost = kept
            reach = too_close_reach(res, clearance)
            n_rows, n_cols = merged.shape
            for (r0, r1), (c0, c1) in changed_tiles(old, merged, _TILE):
                # the cells within reach of the block, from the map within 2 reach of it
                a0, a1 = max(r0 - reach, 0), min(r1 + reach, n_rows - 1)
                b0, b1 = max(c0 - reach, 0), min(c1 + reach, n_cols - 1)
                w0, w1 = max(r0 - 2 * reach, 0), min(r1 + 2 * reach, n_rows - 1)
                v0, v1 = max(c0 - 2 * reach, 0), min(c1 + 2 * reach, n_cols - 1)
                part = cost_grid(merged[w0:w1 + 1, v0:v1 + 1], res, clearance)
                cost[a0:a1 + 1, b0:b1 + 1] = part[a0 - w0:a1 - w0 + 1, b0 - v0:b1 - v0 + 1]
        self._costs = (merged.copy(), cost)
        return cost

    def _nearest_clusters(self, obs: Observation, i: int, cost: np.ndarray, labels: np.ndarray,
                          n: int) -> list[tuple[float, int, tuple[int, int]]]:
        """Up to ``n_robots`` nearest clusters of robot ``i``: (path cost, label, nearest cell)."""
        assert self.team is not None
        pose = obs.poses[i]
        spec = obs.spec
        start = spec.cell_of(pose.x, pose.y)
        own = self._own_disc(obs, i)
        window = (slice(max(start[0] - 2, 0), start[0] + 3), slice(max(start[1] - 2, 0), start[1] + 3))
        cost_one = None
        if not np.all(np.isfinite(cost[window])) or not np.all(np.isfinite(cost[own])):
            # let the robot leave the narrow spot it stands in: the window's cells that are not
            # walls cost 1 in its search, and so do the cells under the robot (they are the robot
            # as teammates' lasers see it, never a wall; costmap_2d clears the footprint the same way)
            rows, cols = np.nonzero(obs.merged[window] != OCCUPIED)
            cost_one = np.concatenate([(rows + window[0].start) * spec.cols + cols + window[1].start,
                                       own[0] * spec.cols + own[1]]).astype(np.int64)
        # cells whose labels do not count: blacklisted and too near (and, in the search, the
        # cells not of finite cost)
        excluded = np.concatenate([self._blacklisted(obs, i), self._near(obs, i)]).astype(np.int64)
        # distance_field cut short at n_robots labels, and per label the reached cell of least
        # cost (ties: lowest index), read from the cells the search touched (compiled)
        d, labs, flat = _kernels.nearest_in_labels(np.ascontiguousarray(cost, dtype=np.float64), start[0],
                                                   start[1], np.ascontiguousarray(labels, dtype=np.int32),
                                                   self.team.n_robots, n, cost_one, excluded)
        return [(float(d[k]), int(labs[k]), (int(flat[k] // spec.cols), int(flat[k] % spec.cols)))
                for k in range(len(d))]

    def _own_disc(self, obs: Observation, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Cells within the robot's radius plus the path clearance and a cell of its pose."""
        assert self.team is not None
        pose, spec = obs.poses[i], obs.spec
        reach = self.team.robot_radius + self.params.clearance + spec.resolution
        return disc_cells(spec, pose.x, pose.y, reach)

    def _near(self, obs: Observation, i: int) -> np.ndarray:
        """Flat indices of the cells within the goal tolerance: a frontier there would count as
        reached before being seen."""
        assert self.team is not None
        pose, res = obs.poses[i], obs.spec.resolution
        reach = int(math.ceil(self.team.goal_tolerance / res)) + 1
        r, c = obs.spec.cell_of(pose.x, pose.y)
        r_lo, c_lo = max(r - reach, 0), max(c - reach, 0)
        r_hi, c_hi = min(r + reach, obs.spec.rows - 1), min(c + reach, obs.spec.cols - 1)
        rows, cols = np.mgrid[r_lo:r_hi + 1, c_lo:c_hi + 1]
        xs, ys = obs.spec.point_of(rows, cols)
        near = np.hypot(xs - pose.x, ys - pose.y) <= self.team.goal_tolerance
        return rows[near] * obs.spec.cols + cols[near]

    def _blacklisted(self, obs: Observation, i: int) -> np.ndarray:
        """Flat indices of the cells within ``blacklist_radius`` (a square) of robot ``i``'s
        blacklisted goals."""
        reach = int(math.ceil(self.params.blacklist_radius / obs.spec.resolution))
        spec, flats = obs.spec, [np.zeros(0, dtype=np.int64)]
        for x, y, _ in self.blacklist[i]:
            r, c = spec.cell_of(x, y)
            # the rows and columns a slice [max(r - reach, 0):r + reach + 1] of the grid holds
            rows = np.array(range(spec.rows)[max(r - reach, 0):r + reach + 1], dtype=np.int64)
            cols = np.array(range(spec.cols)[max(c - reach, 0):c + reach + 1], dtype=np.int64)
            flats.append((rows[:, None] * spec.cols + cols[None, :]).ravel())
        return np.concatenate(flats)


SPEC = StrategySpec("nearest", "each robot to its nearest reachable frontier cluster "
                    "(Yamauchi 1998), no cluster shared", NearestParams, Nearest)
