"""MMPF: the multi-robot multi-target potential field of SMMR-Explore, as Explore-Bench ships it.

Source: J. Yu, J. Tong, Y. Xu, Z. Xu, H. Dong, T. Yang, Y. Wang, "SMMR-Explore: SubMap-based
Multi-Robot Exploration System with Multi-robot Multi-target Potential Field Exploration Method",
ICRA 2021; Y. Xu et al., "Explore-Bench: Data sets, metrics and evaluations for frontier-based and
deep-reinforcement-learning-based autonomous exploration", ICRA 2022; code:
github:efc-robot/Explore-Bench (commit ce3b98a) ``exploration_benchmark/src/mmpf_node.cpp``
(``main`` loop and ``dismapConstruction_start_target``). One node per robot, on the merged map,
every ``1 / rate`` seconds:

1. **Targets**: UNKNOWN cells (two cells in from the map's edge) with a free 4-neighbour that has
   a free cell beside it; targets closer than ``inflation_radius`` (Manhattan) to a mapped wall
   are dropped. Targets chain into a cluster when within Manhattan distance 2 cells
   (``dis_ < 3``); a cluster's centre is its target nearest (Manhattan) to its mean, its
   information gain is its number of targets.
2. **Distance maps**: from each centre, a 4-connected breadth-first wavefront over free cells.
3. **Potential** of a cell: ``sum_j -k_attract * gain_j / d_j`` over clusters with ``d_j >= 1``;
   plus ``5 * river_flow_gain`` for each time the cell is on the descent path so far; plus, for
   each teammate within ``robot_interfere_radius`` (Manhattan), that radius minus the distance.
4. **Descent**: from the robot's cell, step to the 4-neighbour of least potential while that
   lowers the potential, else raise ``river_flow_gain`` by one and try again; stop after 3000
   iterations or on a cell at most one step from a centre. The goal is the last cell, re-sent
   every loop (``ac.sendGoal`` each iteration). The first loop sends nothing
   (``start_condition``); after five loops in a row without a target the node exits.

Units: the original counts in cells of its hard-coded 0.05 m (``RESOLUTION``). Distances that are
lengths are kept as lengths: ``inflation_radius`` 6 cells = 0.3 m, ``ROBOT_INTERFERE_RADIUS`` 50
cells = 2.5 m, and the teammate repulsion ``radius - distance`` is counted in 0.05 m units, so its
weight against the attraction (``gain / d``, a ratio of cell counts, the same at any resolution) is
the original's. The clustering link (2 cells) and the stop rule (1 step) are counted in this map's
cells. The original also drops targets where the global costmap is above 0 (inflated); the
observation carries no costmap, and the ``inflation_radius`` test already drops targets next to
walls. Clusters whose centre lies within the goal tolerance of a robot are left out of that
robot's descent (they would count as reached before being seen: the cells behind a robot's 180
degree laser). The robots' footprints (radius plus a cell) count as free in the distance maps: teammates'
lasers map a robot as an obstacle and a robot's own cell lies behind its 180 degree laser, so the
descent would otherwise stop at once (costmap_2d clears the footprint likewise). Teammates' cells
are rounded (the original's ``round``), the robot's own floored.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from mrexplore import _baselines
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, Point
from mrexplore.params import param
from mrexplore.strategies.base import Observation, StrategySpec, TeamInfo
from mrexplore.strategies.baseline_common import bfs4, label_linked, own_disc

# mmpf_node.cpp: #define RESOLUTION 0.05, the cell the original's constants count in [m]
ORIGINAL_CELL = 0.05
# the descent's constants; the compiled descent (_baselines.pyx) restates them, and the twin test
# (tests/strategies/test_baselines_compiled.py) reads these, so the two cannot drift apart unseen
MAX_ITERATIONS = 3000  # mmpf_node.cpp: while(iteration < 3000 && ...)
EMPTY_LOOPS = 5  # the node exits on the fifth loop in a row without targets (no_targets_count)
# mmpf_node.cpp: attract += riverFlowPotentialGain*5 for a cell already on the path
PATH_PENALTY = 5.0


@dataclasses.dataclass(frozen=True)
class MMPFParams:
    rate: float = param(1.0, "mmpf_node: loops per second [Hz]", gt=0.0)
    inflation_radius: float = param(0.3, "mmpf_node: targets this close (Manhattan) to a wall are "
                                    "dropped (6 cells of 0.05 m) [m]", ge=0.0)
    k_attract: float = param(1.0, "mmpf_node K_ATTRACT: weight of the clusters' attraction", gt=0.0)
    robot_interfere_radius: float = param(2.5, "mmpf_node ROBOT_INTERFERE_RADIUS: teammates repel "
                                          "within this Manhattan distance (50 cells of 0.05 m) [m]",
                                          ge=0.0)
    cluster_link: int = param(2, "targets within this Manhattan distance chain into a cluster "
                              "(dis_ < 3) [cells]", ge=1)
    river_refill: bool = param(True, "a stuck descent re-evaluates its own cell with the raised "
                               "path penalty (the paper's river flow); false: the code's stale "
                               "potential, which never leaves a local minimum")
    free_only: bool = param(True, "the descent enters free cells only (false: any cell, as the "
                            "code, where a step into a wall or unknown cell ends it)")


@dataclasses.dataclass(frozen=True)
class Clusters:
    """Target clusters: centre cells (k, 2) (row, col), gains (k,), labels of the targets."""

    centres: np.ndarray
    gains: np.ndarray
    labels: np.ndarray


def targets(merged: np.ndarray, resolution: float, inflation_radius: float) -> np.ndarray:
    """bool (rows, cols): mmpf_node's target cells (see the module docstring, step 1)."""
    free = merged == FREE
    rows, cols = merged.shape
    pad = np.pad(free, 2)

    def f(dr: int, dc: int) -> np.ndarray:  # free at offset (dr, dc), False off the grid
        return pad[2 + dr:2 + dr + rows, 2 + dc:2 + dc + cols]

    found = np.zeros_like(free)
    # a free 4-neighbour n at (dr, dc) counts when n has a free cell beside it, not the target
    for dr, dc in ((1, 0), (0, 1), (-1, 0), (0, -1)):
        beside = f(2 * dr, 2 * dc) | f(dr + dc, dc + dr) | f(dr - dc, dc - dr)
        found |= f(dr, dc) & beside
    found &= merged == UNKNOWN
    edge = np.zeros_like(found)
    edge[2:rows - 2, 2:cols - 2] = True
    found &= edge
    walls = np.flatnonzero(merged == OCCUPIED)
    if walls.size and inflation_radius > 0:
        manhattan = bfs4(np.ones(merged.shape, dtype=bool), walls)
        found &= manhattan * resolution >= inflation_radius
    return found


def cluster_targets(found: np.ndarray, link: int) -> Clusters:
    """Chain targets within Manhattan ``link`` cells; centre = target nearest (Manhattan) to the
    cluster's mean (ties: lowest cell index); gain = number of targets."""
    labels, n = label_linked(found, link)
    centres = np.zeros((n, 2), dtype=np.int64)
    gains = np.zeros(n, dtype=np.int64)
    rr, cc = np.nonzero(labels)
    labs = labels[rr, cc] - 1
    for k in range(n):
        sel = labs == k
        r, c = rr[sel], cc[sel]
        d = np.abs(r - r.mean()) + np.abs(c - c.mean())
        j = int(np.argmin(d))  # nonzero lists cells in raster order: ties take the lowest index
        centres[k] = (r[j], c[j])
        gains[k] = sel.sum()
    return Clusters(centres, gains, labels)


def distance_maps(merged: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """int32 (k, rows, cols): each centre's wavefront steps over free cells where reached; where
    not, the original's map values (0 free, -1 unknown, -2 wall); 0 at the centre itself."""
    base = np.where(merged == FREE, 0, np.where(merged == UNKNOWN, -1, -2)).astype(np.int32)
    free = merged == FREE
    cols = merged.shape[1]
    out = np.empty((centres.shape[0], *merged.shape), dtype=np.int32)
    for k, (r, c) in enumerate(centres):
        steps = bfs4(free, [int(r) * cols + int(c)])
        out[k] = np.where(steps >= 0, steps, base)
    return out


def descend(dist: np.ndarray, gains: np.ndarray, centres: np.ndarray, start: tuple[int, int],
            others: np.ndarray, params: MMPFParams, resolution: float,
            free: np.ndarray | None = None) -> tuple[int, int]:
    """The goal cell of the potential-field descent from ``start`` (steps 3 and 4).

    Args:
        dist: int32 (k, rows, cols) from :func:`distance_maps`.
        gains: (k,) cluster sizes [targets].
        centres: int64 (k, 2) cluster centres (row, col).
        start: the robot's cell.
        others: int64 (m, 2) the teammates' cells.
        params: the strategy's parameters.
        resolution: [m] of the map.
        free: bool (rows, cols) cells the descent may enter (None: all, as the original).

    Returns:
        The last cell (row, col) of the descent (compiled: ``_baselines.descend``).

    Raises:
        ValueError: ``start`` lies outside the grid.
    """
    radius_cells = params.robot_interfere_radius / resolution
    scale = resolution / ORIGINAL_CELL  # one cell of this map in the original's 0.05 m units
    enter = (np.ones(dist.shape[1:], dtype=np.bool_) if free is None
             else np.ascontiguousarray(free, dtype=np.bool_))
    return _baselines.descend(
        np.ascontiguousarray(dist, dtype=np.int32), np.ascontiguousarray(gains, dtype=np.float64),
        float(params.k_attract), int(start[0]), int(start[1]),
        np.ascontiguousarray(others, dtype=np.int64).reshape(-1, 2), radius_cells, scale,
        np.ascontiguousarray(centres, dtype=np.int64).reshape(-1, 2), enter.view(np.uint8),
        params.river_refill)


class MMPF:
    """The MMPF node on every robot (see the module docstring)."""

    def __init__(self, params: MMPFParams):
        self.params = params
        self.rate_hz = params.rate
        self.team: TeamInfo | None = None
        self.loops = 0
        self.empty = [0]
        self.exited = [False]

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        self.team = team
        self.loops = 0
        self.empty = [0] * team.n_robots
        self.exited = [False] * team.n_robots

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        assert self.team is not None
        self.loops += 1
        spec, p = obs.spec, self.params
        found = targets(obs.merged, spec.resolution, p.inflation_radius)
        live = [i for i in range(self.team.n_robots) if obs.is_alive(i) and not self.exited[i]]
        if not found.any():
            for i in live:
                self.empty[i] += 1
                self.exited[i] = self.empty[i] >= EMPTY_LOOPS
            return {}
        for i in live:
            self.empty[i] = 0
        if self.loops == 1:
            return {}  # start_condition: the first loop sends no goal
        clusters = cluster_targets(found, p.cluster_link)
        # the robots' footprints count as free: teammates' lasers map a robot as an obstacle,
        # and a robot's own cell lies behind its 180 degree laser (costmap_2d clears it too)
        grid = obs.merged.copy()
        for i in live:
            grid[own_disc(spec, obs.poses[i], self.team.robot_radius + spec.resolution)] = FREE
        dist = distance_maps(grid, clusters.centres)  # the same for every robot's node
        cells = np.array([_rounded(spec, pose) for pose in obs.poses], dtype=np.int64)
        goals: dict[int, Point | None] = {}
        for i in live:
            start = spec.cell_of(obs.poses[i].x, obs.poses[i].y)
            if not spec.contains_cell(*start):
                continue
            others = np.array([cells[j] for j in range(self.team.n_robots)
                               if j != i and obs.is_alive(j)], dtype=np.int64).reshape(-1, 2)
            # clusters within the goal tolerance would count as reached before being seen (the
            # cells behind a robot's 180 degree laser): this robot leaves them out
            cx, cy = spec.point_of(clusters.centres[:, 0], clusters.centres[:, 1])
            near = np.hypot(cx - obs.poses[i].x, cy - obs.poses[i].y) <= self.team.goal_tolerance
            gains = np.where(near, 0, clusters.gains)
            if not gains.any():
                continue
            r, c = descend(dist, gains, clusters.centres, start, others, p,
                           spec.resolution, grid == FREE if p.free_only else None)
            goals[i] = Point(*spec.point_of(int(r), int(c)))  # re-sent every loop
        return goals


def _rounded(spec, pose) -> tuple[int, int]:
    return (int(round((pose.y - spec.origin_y) / spec.resolution)),
            int(round((pose.x - spec.origin_x) / spec.resolution)))


SPEC = StrategySpec(
    "mmpf", "SMMR-Explore's multi-robot multi-target potential field (Explore-Bench mmpf_node)",
    MMPFParams, MMPF,
    source="Yu et al., SMMR-Explore, ICRA 2021; Xu et al., Explore-Bench, ICRA 2022; "
    "github:efc-robot/Explore-Bench exploration_benchmark/src/mmpf_node.cpp (ce3b98a)",
    decentralised=True)
