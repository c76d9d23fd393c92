"""Pieces the baseline strategies share: path costs from a robot, per-cluster distances, a
4-connected wavefront, and a timed goal blacklist.

The path costs are those of :mod:`mrexplore.strategies.nearest` (known free cells with a clearance to
mapped walls, the robot's own footprint passable), computed with the project's Dijkstra
(:func:`mrexplore.robot.planning.distance_field`). The 4-connected breadth-first wavefront and the
4-connected labelling are what nav2d and Explore-Bench use (uniform steps to the four neighbours);
they are compiled ahead of time (``_baselines.pyx``, Cython).
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore import _baselines
from mrexplore.grid import OCCUPIED, UNKNOWN, GridSpec, Point, Pose, disc_cells
from mrexplore.robot.planning import clearance, distance_field
from mrexplore.strategies.base import GoalStatus, Observation, TeamInfo

# a path cost that stands for "no path" in assignment matrices (scipy wants finite entries)
NO_PATH = 1e12


def passable_cost(merged: np.ndarray, resolution: float, clearance_m: float) -> np.ndarray:
    """float64 step costs: 1 on known free cells at least ``clearance_m`` [m] from a mapped wall,
    ``inf`` on unknown, walls and cells too close to walls (as ``nearest`` plans)."""
    cost = np.ones(merged.shape)
    cost[(merged == UNKNOWN) | (merged == OCCUPIED)] = np.inf
    cost[clearance(merged, resolution) < clearance_m] = np.inf
    return cost


def own_disc(spec: GridSpec, pose: Pose, reach: float) -> tuple[np.ndarray, np.ndarray]:
    """Cells ``(rows, cols)`` whose centres lie within ``reach`` [m] of ``pose``."""
    return disc_cells(spec, pose.x, pose.y, reach)


def robot_distances(obs: Observation, i: int, cost: np.ndarray, robot_radius: float,
                    clearance_m: float) -> np.ndarray:
    """Path costs [cells] from robot ``i`` to every cell (``inf``: unreachable).

    The cells under the robot (its radius plus the clearance) are passable: teammates' lasers map
    a robot as an obstacle, and costmap_2d clears the footprint the same way (as ``nearest``).
    """
    pose, spec = obs.poses[i], obs.spec
    start = spec.cell_of(pose.x, pose.y)
    disc = own_disc(spec, pose, robot_radius + clearance_m + spec.resolution)
    if not np.all(np.isfinite(cost[disc])):
        cost = cost.copy()
        cost[disc] = 1.0
    dist, _ = distance_field(cost, start)
    return dist


def cluster_nearest(dist: np.ndarray, labels: np.ndarray, n: int
                    ) -> tuple[np.ndarray, np.ndarray]:
    """For each label 1..n: the least path cost to one of its cells and that cell's flat index.

    Returns:
        ``(cost, cell)``: float64 (n,) (``inf`` for unreachable clusters) and int64 (n,) (-1 then).
    """
    best = np.full(n, np.inf)
    cell = np.full(n, -1, dtype=np.int64)
    flat = np.flatnonzero((labels > 0) & np.isfinite(dist))
    if flat.size == 0:
        return best, cell
    labs, d = labels.ravel()[flat] - 1, dist.ravel()[flat]
    order = np.lexsort((flat, d, labs))  # per label: nearest first, then lowest index
    first = order[np.r_[True, labs[order][1:] != labs[order][:-1]]]
    best[labs[first]] = d[first]
    cell[labs[first]] = flat[first]
    return best, cell


def drop_near(labels: np.ndarray, spec: GridSpec, pose: Pose, radius: float) -> np.ndarray:
    """``labels`` with the cells within ``radius`` [m] of ``pose`` set to 0 (a copy): a frontier
    within the goal tolerance would count as reached before it is seen."""
    out = labels.copy()
    out[own_disc(spec, pose, radius)] = 0
    return out


class BlacklistedAssigner:
    """The state that ``hungarian`` and ``fplus`` share: their parameters (with ``rate_hz``,
    ``blacklist_time``, ``blacklist_radius``), the team, each robot's timed blacklist of aborted
    goals, and the map stamp of the last solution."""

    def __init__(self, params) -> None:
        self.params = params
        self.rate_hz = params.rate_hz
        self.team: TeamInfo | None = None
        self.blacklist = TimedBlacklist(0, params.blacklist_time, params.blacklist_radius)
        self.last_stamp: int | None = None

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        self.team = team
        self.blacklist = TimedBlacklist(team.n_robots, self.params.blacklist_time,
                                        self.params.blacklist_radius)
        self.last_stamp = None


def nothing_new(obs: Observation, last_stamp: int | None) -> bool:
    """Whether the last assignment still stands: no new map since ``last_stamp`` and no live
    robot's goal ended (SUCCEEDED, ABORTED) or missing (NONE)."""
    ended = any(s in (GoalStatus.SUCCEEDED, GoalStatus.ABORTED, GoalStatus.NONE)
                for k, s in enumerate(obs.statuses) if obs.is_alive(k))
    return obs.map_stamp == last_stamp and not ended


def point_of_flat(spec: GridSpec, flat: int) -> Point:
    return Point(*spec.point_of(flat // spec.cols, flat % spec.cols))


class TimedBlacklist:
    """Per robot, goals that ABORTED, avoided for ``duration`` [s] within ``radius`` [m]."""

    def __init__(self, n_robots: int, duration: float, radius: float):
        self.duration, self.radius = duration, radius
        self.entries: list[list[tuple[float, float, float]]] = [[] for _ in range(n_robots)]

    def update(self, obs: Observation) -> None:
        for i, status in enumerate(obs.statuses):
            goal = obs.goals[i]
            kept = [e for e in self.entries[i] if obs.time - e[2] < self.duration]
            if status == GoalStatus.ABORTED and goal is not None and not any(
                    (e[0], e[1]) == (goal.x, goal.y) for e in kept):
                kept.append((goal.x, goal.y, obs.time))
            self.entries[i] = kept

    def mask_out(self, i: int, spec: GridSpec, labels: np.ndarray) -> np.ndarray:
        """``labels`` with robot ``i``'s blacklisted squares set to 0 (a copy when any)."""
        if not self.entries[i]:
            return labels
        out = labels.copy()
        reach = int(math.ceil(self.radius / spec.resolution))
        for x, y, _ in self.entries[i]:
            r, c = spec.cell_of(x, y)
            out[max(r - reach, 0):r + reach + 1, max(c - reach, 0):c + reach + 1] = 0
        return out


def bfs4(passable: np.ndarray, sources) -> np.ndarray:
    """int32 (rows, cols): 4-connected steps from the nearest source cell over ``passable``
    cells (-1: not reached). Sources are flat indices; they are entered even when not passable
    (a source outside the grid raises ``ValueError``).

    Examples:
        >>> bfs4(np.array([[1, 1, 0, 1]], dtype=bool), [0])
        array([[ 0,  1, -1, -1]], dtype=int32)
    """
    return _baselines.bfs4(np.ascontiguousarray(passable, dtype=np.bool_).view(np.uint8),
                           np.ascontiguousarray(np.atleast_1d(np.asarray(sources, dtype=np.int64))))


def linked_offsets(max_l1: int) -> np.ndarray:
    """int64 (k, 2): every (row, col) offset with 0 < |dr| + |dc| <= ``max_l1``."""
    return np.array([(dr, dc) for dr in range(-max_l1, max_l1 + 1) for dc in range(-max_l1, max_l1 + 1)
                     if 0 < abs(dr) + abs(dc) <= max_l1], dtype=np.int64)


def label_linked(mask: np.ndarray, max_l1: int = 1) -> tuple[np.ndarray, int]:
    """Components of ``mask`` whose cells chain by steps of Manhattan length <= ``max_l1``
    (1: 4-connected): int32 labels 1..n in raster order, and n.

    Examples:
        >>> label_linked(np.array([[1, 0, 1], [0, 1, 1]], dtype=bool))[0]
        array([[1, 0, 2],
               [0, 2, 2]], dtype=int32)
        >>> label_linked(np.array([[1, 0, 1, 0, 0, 1]], dtype=bool), 2)[0]
        array([[1, 0, 1, 0, 0, 2]], dtype=int32)
    """
    return _baselines.label_linked(np.ascontiguousarray(mask, dtype=np.bool_).view(np.uint8),
                                   linked_offsets(max_l1))
