"""Greedy frontier exploration as explore_lite runs it, one instance per robot, no coordination.

Source: J. Hörner, "Map-merging for multi-robot system", Bachelor's thesis, Charles University in
Prague, 2016, and its code ``explore_lite`` (github:hrnr/m-explore, branch noetic-devel, commit
712bdd4): ``explore/src/frontier_search.cpp`` (``searchFrom``, ``buildNewFrontier``,
``isNewFrontierCell``, ``frontierCost``), ``explore/src/explore.cpp`` (``makePlan``,
``goalOnBlacklist``, ``reachedGoal``, the parameters and their defaults) and
``explore/src/costmap_client.cpp`` (the occupancy-to-cost translation). This is what most ROS users
run; in m-explore's multi-robot set-up every robot runs its own node on the merged map
(``map_merge``), so here every robot reads the merged map and none knows the others' goals.

What one robot's node does, every ``1 / planner_frequency`` seconds and at once when its goal ends:

1. **Frontier search** (``searchFrom``): a 4-connected breadth-first search over free cells from
   the free cell nearest to the robot; a *frontier cell* is an UNKNOWN cell with a free
   4-neighbour (explore_lite's definition, not :mod:`mrexplore.robot.frontiers`' free cell next to
   unknown: the goal it gives lies one cell further out, in the unknown); a frontier is an
   8-connected group of such cells met by the search. Frontiers shorter than
   ``min_frontier_size`` [m] (``size * resolution``) are dropped.
2. **Cost** (``frontierCost``): ``potential_scale * min_distance * resolution - gain_scale * size *
   resolution``, where ``min_distance`` [m] is the straight-line distance from the robot's cell to
   the frontier's nearest cell (not a path length; the code multiplies it by the resolution a
   second time) and ``size`` is the number of cells. With the defaults (1e-3, 1.0) the largest
   frontier wins almost regardless of distance. The goal is the frontier's ``centroid``.
3. **Blacklist** (``goalOnBlacklist``): frontiers whose centroid lies within 5 cells (in x and in
   y) of a blacklisted goal are skipped. A goal is blacklisted, for the rest of the run, when
   navigation ABORTS it (``reachedGoal``) or when the same goal made no progress (its
   ``min_distance`` did not shrink) for ``progress_timeout`` seconds.
4. **Goal**: a new goal is sent only when it differs (by 0.01 m or more) from the previous one; the
   same goal is never re-sent, so a robot that reached a goal whose frontier is still the best
   waits until the frontier changes or the progress timeout blacklists it (as the original does).
   No frontier left (or all blacklisted): the node cancels its goal and stops for good.

Kept quirks (``exact_centroid = False``): ``buildNewFrontier`` starts ``size`` at 1 for the first
cell but adds only the *other* cells to the centroid sum and to ``min_distance``, so the centroid
is pulled towards the map frame's origin by ``initial / size``. The first cell is the one the
breadth-first search meets first; it is taken here as the frontier cell next to the reachable cell
of fewest 4-connected steps (ties: lowest cell index), which decides only which cell that is.

Departures: the nearest free cell to start from (``nearestCell``, an 8-connected search over all
cells) is the free cell of least Chebyshev distance (ties: lowest index), which is the ring that
search reaches first. A goal off the merged map, which move_base would reject, is blacklisted at
once. The robot's footprint (its radius plus a cell) counts as free for its own search:
teammates' lasers map a robot as an obstacle, the merged map's cell-wise maximum keeps it, and a
robot walled into a pocket of its own cells would find no frontier and stop its node for good
(measured: maze, near start, one node stopped at 139 s). ``orientation_scale`` is read but
unused, as in the original (goals carry no heading here).
A goal that ends is handled at the next decision (``rate_hz``, 5 Hz) instead of at once.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from mrexplore.grid import FREE, UNKNOWN, GridSpec, Point
from mrexplore.imaging import label8
from mrexplore.params import param
from mrexplore.strategies.base import GoalStatus, Observation, StrategySpec, TeamInfo
from mrexplore.strategies.baseline_common import bfs4, own_disc

# explore.cpp goalOnBlacklist: constexpr static size_t tolerace = 5 [cells]
BLACKLIST_TOLERANCE_CELLS = 5
# explore.cpp operator== on points: goals closer than this are "the same goal" [m]
SAME_GOAL = 0.01


@dataclasses.dataclass(frozen=True)
class GreedyParams:
    planner_frequency: float = param(1.0, "explore_lite: how often a robot re-plans [Hz]", gt=0.0)
    progress_timeout: float = param(30.0, "explore_lite: a goal without progress this long is "
                                    "blacklisted [s]", gt=0.0)
    potential_scale: float = param(1e-3, "explore_lite: weight of the frontier's distance", ge=0.0)
    gain_scale: float = param(1.0, "explore_lite: weight of the frontier's size", ge=0.0)
    orientation_scale: float = param(0.0, "explore_lite: read but unused by the original", ge=0.0)
    min_frontier_size: float = param(0.5, "explore_lite: shortest frontier kept [m]", ge=0.0)
    exact_centroid: bool = param(False, "true: the mean of all frontier cells (explore_lite "
                                 "leaves the first cell out of the sum, not of the count)")
    rate_hz: float = param(5.0, "how often finished goals are noticed (the original reacts "
                           "at once) [Hz]", gt=0.0)


@dataclasses.dataclass(frozen=True)
class Frontier:
    """One explore_lite frontier: ``size`` [cells], ``min_distance`` [m], ``centroid`` [m],
    ``cost``, and ``initial``, the first cell met (flat index)."""

    size: int
    min_distance: float
    centroid: Point
    cost: float
    initial: int


def nearest_free_cell(grid: np.ndarray, cell: tuple[int, int]) -> tuple[int, int] | None:
    """The free cell of least Chebyshev distance to ``cell`` (ties: lowest flat index)."""
    rows, cols = np.nonzero(grid == FREE)
    if rows.size == 0:
        return None
    cheb = np.maximum(np.abs(rows - cell[0]), np.abs(cols - cell[1]))
    k = int(np.lexsort((rows * grid.shape[1] + cols, cheb))[0])
    return int(rows[k]), int(cols[k])


def search_frontiers(grid: np.ndarray, spec: GridSpec, robot: tuple[int, int],
                     params: GreedyParams) -> list[Frontier]:
    """explore_lite's ``searchFrom`` on ``grid`` from the robot's cell: frontiers sorted by cost."""
    start = nearest_free_cell(grid, robot)
    if start is None:
        return []
    free = grid == FREE
    steps = bfs4(free, [start[0] * spec.cols + start[1]])
    # a frontier cell is met from a reachable free 4-neighbour: its first meeting step
    big = np.iinfo(np.int32).max
    reach = np.where(steps >= 0, steps, big)
    met = np.full(grid.shape, big, dtype=np.int64)
    met[:, 1:] = np.minimum(met[:, 1:], reach[:, :-1])
    met[:, :-1] = np.minimum(met[:, :-1], reach[:, 1:])
    met[1:, :] = np.minimum(met[1:, :], reach[:-1, :])
    met[:-1, :] = np.minimum(met[:-1, :], reach[1:, :])
    padded = np.pad(free, 1)
    touches_free = padded[:-2, 1:-1] | padded[2:, 1:-1] | padded[1:-1, :-2] | padded[1:-1, 2:]
    labels, n = label8((grid == UNKNOWN) & touches_free)
    flat = np.flatnonzero(labels)
    if flat.size == 0:
        return []
    labs, met_at = labels.ravel()[flat], met.ravel()[flat]
    rx, ry = spec.point_of(*robot)
    xs, ys = spec.point_of(flat // spec.cols, flat % spec.cols)
    dist = np.hypot(xs - rx, ys - ry)
    order = np.lexsort((flat, met_at, labs))  # per frontier: its first cell met comes first
    starts = np.r_[0, np.flatnonzero(labs[order][1:] != labs[order][:-1]) + 1]
    first = order[starts]
    size = np.diff(np.r_[starts, order.size])
    res = spec.resolution
    others_d = dist[order]
    others_d[starts] = np.inf  # buildNewFrontier never measures its first cell
    min_distance = np.minimum.reduceat(others_d, starts)
    x_sorted, y_sorted = xs[order], ys[order]
    if not params.exact_centroid:  # buildNewFrontier adds only the other cells to the sum
        x_sorted[starts] = 0.0
        y_sorted[starts] = 0.0
    cx, cy = np.add.reduceat(x_sorted, starts) / size, np.add.reduceat(y_sorted, starts) / size
    cost = params.potential_scale * min_distance * res - params.gain_scale * size * res
    # not met by the search (behind walls, in another free region), or too short
    keep = (met_at[first] != big) & (size * res >= params.min_frontier_size)
    found = [(float(cost[k]), int(met_at[first[k]]),
              Frontier(int(size[k]), float(min_distance[k]), Point(float(cx[k]), float(cy[k])),
                       float(cost[k]), int(flat[first[k]])))
             for k in np.flatnonzero(keep)]
    found.sort(key=lambda item: (item[0], item[1]))
    return [f for _, _, f in found]


@dataclasses.dataclass
class _Node:
    """The state of one robot's explore_lite node."""

    next_plan: float = 0.0
    blacklist: list[Point] = dataclasses.field(default_factory=list)
    prev_goal: Point | None = None
    prev_distance: float = 0.0
    last_progress: float = 0.0
    stopped: bool = False
    end_handled: bool = False  # the end of the goal under way was acted on


class Greedy:
    """explore_lite on every robot (see the module docstring)."""

    def __init__(self, params: GreedyParams):
        self.params = params
        self.rate_hz = params.rate_hz
        self.team: TeamInfo | None = None
        self.nodes: list[_Node] = []

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        self.team = team
        self.nodes = [_Node() for _ in range(team.n_robots)]

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        assert self.team is not None
        if not (obs.merged == FREE).any():
            return {}  # the node waits for its first map (waitForMessage)
        goals: dict[int, Point | None] = {}
        for i, node in enumerate(self.nodes):
            if node.stopped or not obs.is_alive(i):
                continue
            status = obs.statuses[i]
            ended = (not node.end_handled and node.prev_goal is not None
                     and obs.goals[i] == node.prev_goal
                     and status in (GoalStatus.SUCCEEDED, GoalStatus.ABORTED))
            if ended and node.prev_goal is not None:
                node.end_handled = True
                if status == GoalStatus.ABORTED:
                    node.blacklist.append(node.prev_goal)  # reachedGoal
            due = obs.time + 1e-9 >= node.next_plan
            if not (due or ended):
                continue
            if due:
                node.next_plan = obs.time + 1.0 / self.params.planner_frequency
            answer = self._make_plan(obs, i, node)
            if answer is not _KEEP:
                goals[i] = answer
                node.end_handled = False
        return goals

    def _make_plan(self, obs: Observation, i: int, node: _Node):
        spec = obs.spec
        pose = obs.poses[i]
        assert self.team is not None
        # the robot's footprint counts as free: teammates' lasers map it as an obstacle, and
        # the merged map's cell-wise maximum keeps that, walling the robot into a pocket
        grid = obs.merged.copy()
        grid[own_disc(spec, pose, self.team.robot_radius + spec.resolution)] = FREE
        frontiers = search_frontiers(grid, spec, spec.cell_of(pose.x, pose.y), self.params)
        while True:
            frontier = next((f for f in frontiers if not self._on_blacklist(f.centroid, node, spec)),
                            None)
            if frontier is None:
                node.stopped = True  # stop(): cancelAllGoals, timer stopped
                return None
            target = frontier.centroid
            if not spec.contains_point(*target):
                node.blacklist.append(target)  # move_base would reject it
                continue
            same_goal = node.prev_goal is not None and _same(node.prev_goal, target)
            node.prev_goal = target
            if not same_goal or node.prev_distance > frontier.min_distance:
                node.last_progress = obs.time
                node.prev_distance = frontier.min_distance
            if obs.time - node.last_progress > self.params.progress_timeout:
                node.blacklist.append(target)  # then makePlan() again
                continue
            if same_goal:
                return _KEEP
            return target

    @staticmethod
    def _on_blacklist(goal: Point, node: _Node, spec: GridSpec) -> bool:
        tol = BLACKLIST_TOLERANCE_CELLS * spec.resolution
        return any(abs(goal.x - b.x) < tol and abs(goal.y - b.y) < tol for b in node.blacklist)


_KEEP = object()  # makePlan returned without sending a goal


def _same(a: Point, b: Point) -> bool:
    return float(np.hypot(a.x - b.x, a.y - b.y)) < SAME_GOAL


SPEC = StrategySpec(
    "greedy", "explore_lite on every robot: largest-nearest frontier, blacklist, progress "
    "timeout, no coordination (hrnr/m-explore)", GreedyParams, Greedy,
    source="Hörner 2016; github:hrnr/m-explore explore/src/frontier_search.cpp, explore.cpp, "
    "costmap_client.cpp (noetic-devel 712bdd4)",
    decentralised=True)
