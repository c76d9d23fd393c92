"""MinPos: each robot takes the frontier where it ranks best, the rank being the number of
teammates closer to that frontier (Bautin, Simonin and Charpillet 2012).

Source: A. Bautin, O. Simonin, F. Charpillet, "MinPos: a novel frontier allocation algorithm for
multi-robot exploration", ICIRA 2012, LNCS 7507, 496-508; code: nav2d (github:skasperski/
navigation_2d, commit 3c27da9), ``nav2d_exploration/src/MinPosPlanner.cpp``
(``findExplorationTarget``, ``findCluster``), ``nav2d_navigator/include/nav2d_navigator/
GridMap.h`` (``isFree``, ``isFrontier``) and ``nav2d_navigator/src/RobotNavigator.cpp``
(``receiveExploreGoal``: when a robot re-plans). Every robot runs it on the merged map with the
teammates' positions.

1. **Frontiers**: a wavefront from the robot over free cells (4-connected, uniform steps); a
   *frontier cell* is a free cell with an UNKNOWN 8-neighbour (``isFrontier``), a frontier is a
   4-connected group of them (``findCluster``), and frontiers are ordered by the step at which
   the wavefront met them. *Free* is nav2d's ``isFree`` on its inflated map, cost below the lethal
   cost: known free and at least the robot's radius from a mapped wall.
2. **Rank**: for each frontier, the number of teammates whose wavefront distance to the frontier
   is shorter than this robot's. The best frontier has the least rank, then the least distance;
   a frontier at distance 0 (under the robot) is skipped. No frontier with a distance: the first
   frontier (the original's ``bestFrontier = 0``).
3. **Goal**: the frontier's first cell (the one nearest the robot).
4. **When**: a robot re-plans when it has never planned, more than ``min_replanning_period`` [s]
   after its last plan, or more than ``max_replanning_period`` [s] after it when the path to the
   goal is at most ``exploration_goal_distance`` [m]. No frontier while the wavefront covered more
   than 50 cells: exploration finished for that robot (``EXPL_FINISHED``), its goal is cancelled.

Departures: nav2d computes a frontier's distances with a wavefront from the frontier's cells over
cells of inflated cost 0 only, which are at least ``map_inflation_radius`` (1.0 m) from walls;
that leaves out every door and corridor narrower than 2 m in these worlds, and the planner then
falls back to the first frontier without saying so. Here the rank wavefronts run from each robot
over the same free cells as step 1 (the distance from robot to frontier equals the frontier's
wavefront to the robot on this symmetric grid). Frontier cells within the goal tolerance of the
robot are left out (they would count as reached before being seen), and an ABORTED goal is avoided
for ``blacklist_time`` [s] (nav2d has its own navigator, which does not abort this way).
``findCluster`` also marks the free cells it touches so that the robot's wavefront never passes
through them; that changes only which cell of a frontier is met first and is not reproduced.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from mrexplore.grid import FREE, UNKNOWN, Point
from mrexplore.imaging import dilate8
from mrexplore.params import param
from mrexplore.robot.planning import clearance
from mrexplore.strategies.base import Observation, StrategySpec, TeamInfo
from mrexplore.strategies.baseline_common import (
    TimedBlacklist,
    bfs4,
    drop_near,
    label_linked,
    own_disc,
    point_of_flat,
)

# MinPosPlanner.cpp: "if(cellCount > 50) return EXPL_FINISHED" [cells]
FINISHED_CELLS = 50


@dataclasses.dataclass(frozen=True)
class MinPosParams:
    rate_hz: float = param(1.0, "decisions per simulated second (nav2d checks at 10 Hz) [Hz]",
                           gt=0.0)
    min_replanning_period: float = param(3.0, "nav2d: re-plan at least this often [s]", ge=0.0)
    max_replanning_period: float = param(1.0, "nav2d: near the goal, re-plan at most this "
                                         "often [s]", ge=0.0)
    exploration_goal_distance: float = param(3.0, "nav2d: the goal counts as near within this "
                                             "path length [m]", ge=0.0)
    blacklist_time: float = param(60.0, "an aborted goal is avoided this long [s]", ge=0.0)
    blacklist_radius: float = param(0.5, "around an aborted goal [m]", ge=0.0)


def free_cells(merged: np.ndarray, resolution: float, robot_radius: float) -> np.ndarray:
    """bool: nav2d's ``isFree`` on its inflated map: known free, ``robot_radius`` from walls."""
    return (merged == FREE) & (clearance(merged, resolution) >= robot_radius)


def frontier_cells(merged: np.ndarray, free: np.ndarray) -> np.ndarray:
    """bool: free cells with an UNKNOWN 8-neighbour (``GridMap::isFrontier``; off the grid
    counts as unknown, as ``getData`` returns -1 there)."""
    unknown = np.pad(merged == UNKNOWN, 1, constant_values=True)
    return free & dilate8(unknown)[1:-1, 1:-1]


def ranks(steps: np.ndarray, labels: np.ndarray, n: int, me: int) -> tuple[np.ndarray, np.ndarray]:
    """Per frontier 1..n: the number of robots closer than robot ``me`` and ``me``'s distance.

    Args:
        steps: int32 (robots, rows, cols) wavefront steps from each robot (-1: not reached).
        labels: int32 (rows, cols) frontier labels.
        n: number of frontiers.
        me: the deciding robot.

    Returns:
        ``(rank, distance)``: int64 (n,) and float64 (n,) [steps] (``inf``: not reached).

    Examples:
        >>> lab = np.array([[1, 0, 0, 2]], dtype=np.int32)
        >>> steps = np.array([[[0, 1, 2, 3]], [[3, 2, 1, 0]]], dtype=np.int32)
        >>> ranks(steps, lab, 2, 0)   # robot 1 stands on frontier 2: closer there
        (array([0, 1]), array([0., 3.]))
    """
    dist = np.full((steps.shape[0], n), np.inf)
    for r in range(steps.shape[0]):
        reached = (labels > 0) & (steps[r] >= 0)
        if reached.any():
            np.minimum.at(dist[r], labels[reached] - 1, steps[r][reached].astype(float))
    mine = dist[me]
    closer = dist < mine[None, :]
    closer[me] = False
    return closer.sum(axis=0), mine


def choose(rank: np.ndarray, distance: np.ndarray, order: np.ndarray) -> int:
    """The frontier (index into 0..n-1) of least rank, then least distance, taken in ``order``
    (discovery order) as MinPosPlanner's loop does; distance 0 or ``inf`` skipped; none: the
    first frontier in ``order``.

    Examples:
        >>> choose(np.array([1, 0, 0]), np.array([2.0, 9.0, 5.0]), np.array([0, 1, 2]))
        2
    """
    best, best_rank, best_dist = int(order[0]), None, np.inf
    for f in order:
        d = distance[f]
        if not (d > 0 and np.isfinite(d)):
            continue
        if best_rank is None or rank[f] < best_rank or (rank[f] == best_rank and d < best_dist):
            best, best_rank, best_dist = int(f), int(rank[f]), float(d)
    return best


class MinPos:
    """MinPos (see the module docstring), one planner per robot on the merged map."""

    def __init__(self, params: MinPosParams):
        self.params = params
        self.rate_hz = params.rate_hz
        self.team: TeamInfo | None = None
        self.last_check: list[float | None] = []
        self.finished: list[bool] = []
        self.blacklist = TimedBlacklist(0, params.blacklist_time, params.blacklist_radius)

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        self.team = team
        self.last_check = [None] * team.n_robots
        self.finished = [False] * team.n_robots
        self.blacklist = TimedBlacklist(team.n_robots, self.params.blacklist_time,
                                        self.params.blacklist_radius)

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        assert self.team is not None
        spec = obs.spec
        self.blacklist.update(obs)
        free = free_cells(obs.merged, spec.resolution, self.team.robot_radius)
        steps = np.stack([self._wavefront(obs, i) for i in range(self.team.n_robots)])
        labels, n = label_linked(frontier_cells(obs.merged, free), 1)
        goals: dict[int, Point | None] = {}
        for i in range(self.team.n_robots):
            if self.finished[i] or not obs.is_alive(i) or not self._due(obs, i, steps[i]):
                continue
            self.last_check[i] = obs.time
            goal = self._target(obs, i, steps, labels, n)
            if goal is None:
                self.finished[i] = (steps[i] >= 0).sum() > FINISHED_CELLS
                if self.finished[i] and obs.goals[i] is not None:
                    goals[i] = None
                continue
            if goal != obs.goals[i]:
                goals[i] = goal
        return goals

    def _wavefront(self, obs: Observation, i: int) -> np.ndarray:
        """Steps from robot ``i`` over free cells, its footprint cleared first (as
        ``RobotNavigator::preparePlan`` does: teammates' lasers map a robot as an obstacle)."""
        assert self.team is not None
        spec, pose = obs.spec, obs.poses[i]
        r, c = spec.cell_of(pose.x, pose.y)
        if not spec.contains_cell(r, c):
            return np.full(spec.shape, -1, dtype=np.int32)
        grid = obs.merged.copy()
        grid[own_disc(spec, pose, self.team.robot_radius)] = FREE
        free = free_cells(grid, spec.resolution, self.team.robot_radius)
        free[own_disc(spec, pose, self.team.robot_radius)] = True
        return bfs4(free, [r * spec.cols + c])

    def _due(self, obs: Observation, i: int, steps: np.ndarray) -> bool:
        last, p = self.last_check[i], self.params
        if last is None or obs.time - last > p.min_replanning_period + 1e-9:
            return True
        goal = obs.goals[i]
        if goal is None or obs.time - last <= p.max_replanning_period + 1e-9:
            return goal is None
        r, c = obs.spec.cell_of(goal.x, goal.y)
        if not obs.spec.contains_cell(r, c) or steps[r, c] < 0:
            return False
        return steps[r, c] * obs.spec.resolution <= p.exploration_goal_distance

    def _target(self, obs: Observation, i: int, steps: np.ndarray, labels: np.ndarray,
                n: int) -> Point | None:
        assert self.team is not None
        usable = drop_near(labels, obs.spec, obs.poses[i], self.team.goal_tolerance)
        usable = self.blacklist.mask_out(i, obs.spec, usable)
        reached = (usable > 0) & (steps[i] >= 0)
        if not reached.any():
            return None
        # renumber the frontiers this robot's wavefront met, in the order it met them
        flat = np.flatnonzero(reached)
        labs, d = usable.ravel()[flat], steps[i].ravel()[flat]
        order = np.lexsort((flat, d, labs))
        first = order[np.r_[True, labs[order][1:] != labs[order][:-1]]]
        met = first[np.lexsort((flat[first], d[first]))]  # frontiers by discovery
        relabel = np.zeros(n + 1, dtype=np.int32)
        relabel[labs[met]] = np.arange(1, met.size + 1, dtype=np.int32)
        rank, dist = ranks(steps, relabel[usable], met.size, i)
        best = choose(rank, dist, np.arange(met.size))
        return point_of_flat(obs.spec, int(flat[met[best]]))


SPEC = StrategySpec(
    "minpos", "MinPos (Bautin et al. 2012): each robot to the frontier with the fewest teammates "
    "closer to it", MinPosParams, MinPos,
    source="Bautin, Simonin, Charpillet, MinPos, ICIRA 2012, LNCS 7507:496-508; "
    "github:skasperski/navigation_2d nav2d_exploration/src/MinPosPlanner.cpp (3c27da9)")
