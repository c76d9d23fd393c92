"""CFE allocator: centroid validation, path cost, goal and pose discounts, utility (thesis 4.3).

As the seed's ``Environment::compileCentroid``, ``findFeasibleCentroid``, ``cellDiscount`` and
``evaluateFrontiers`` really behave (``reference/cfe_as_implemented.md`` 4.4):

* **Which centroids.** The filter's list (or the robot's own centroids when no filter list was
  ever received). A filter centroid off the merged map is projected onto the border along the line
  from the robot; one inside is kept only if it is still a Sobel frontier of the merged map or
  "unknown" (more than ``unknown_cell_thres`` of its 8 neighbours unknown). Own centroids are not
  re-checked. Centroids on the same cell collapse into the last one.
* **Cost.** The original plans with navfn on a costmap without sensor sources, so its path is in
  practice a straight line; here it is the digital straight line (Bresenham-equivalent) from the
  robot's cell to the centroid's cell over the merged grid. The length of each step (1 or sqrt 2
  cells) is counted as free, non-free (unknown or occupied) or out-of-map by the cell it enters,
  and ``cost = min(1, (free + obs_mult * nonfree + oob_mult * oob) / diag)`` with ``diag`` the
  merged grid's diagonal in cells.
* **Discount.** Alpha blending over the teammates' current goals within ``radius``:
  ``gd <- gd + (1 - gd)(1 - dist / radius)``; the same over the teammates' poses, after each
  teammate multiplied by ``w = min(1, dist(self, teammate) / damping)``; then
  ``d = max(gd, pd) + (1 - max(gd, pd)) min(gd, pd)``. Only teammates strictly within ``radius``
  count. The discount is evaluated at the centroid's cell.
* **Utility.** ``u = -c_weight cost + i_weight ig - d_weight d``; the ranking is by utility,
  highest first (ties: the first in (col, row) order).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from mrexplore import _kernels
from mrexplore.grid import FREE, OCCUPIED, GridSpec, Point, Pose
from mrexplore.robot.planning import distance_field, extract_path
from mrexplore.strategies.cfe.detect import Centroid


class Candidate(NamedTuple):
    """One evaluated centroid (a row of the thesis' Appendix E table).

    Attributes:
        row, col: the goal cell in the merged grid.
        x, y: the goal sent to navigation [m]: the cell's centre, or with ``Weights.corner_goals``
            its lower-left corner in float32, as the original's ``coordToPoint``
            (``originx_ + cx * resolution`` in ``float``, environment.cpp:766-779).
        ig: normalised information gain.
        free, nonfree, oob: path length [cells] through free, non-free and off-map cells.
        cost: normalised path cost in [0, 1].
        goal_discount, pose_discount, discount: the blended discounts in [0, 1].
        utility: the weighted sum.
    """

    row: int
    col: int
    x: float
    y: float
    ig: float
    free: float
    nonfree: float
    oob: float
    cost: float
    goal_discount: float
    pose_discount: float
    discount: float
    utility: float


class Weights(NamedTuple):
    """Allocator constants (see :class:`mrexplore.strategies.cfe.CFEParams`)."""

    obs_mult: float
    oob_mult: float
    c_weight: float
    d_weight: float
    i_weight: float
    radius: float  # discount radius [m]
    damping: float  # pose damping distance [m]; 0 disables the damping
    diag: float  # merged grid diagonal [cells]
    planned: bool = False  # cost along the cheapest path on the merged map, not the straight line
    corner_goals: bool = False  # goals at the cell's lower-left corner in float32 (coordToPoint)


def corner_point(spec: GridSpec, row: int, col: int) -> tuple[float, float]:
    """The original's ``coordToPoint``: a cell's lower-left corner computed in float32 [m].

    Examples:
        >>> s = GridSpec(rows=4, cols=4, resolution=0.1, origin_x=-12.3, origin_y=0.0)
        >>> corner_point(s, 0, 3)
        (-12.0, 0.0)
    """
    f32 = np.float32
    res = f32(spec.resolution)
    x = f32(spec.origin_x) + f32(col) * res
    y = f32(spec.origin_y) + f32(row) * res
    return float(x), float(y)


def project_to_border(
    row: int, col: int, robot_row: int, robot_col: int, rows: int, cols: int
) -> tuple[int, int]:
    """Project an off-map cell onto the map border along the line from the robot (``findInMap``).

    The side is the one the cell lies farthest beyond; the crossing is truncated to a cell and
    clamped into the grid. (The original's axis-parallel branches always pick the top row or the
    last column through a misplaced ternary; here they pick the side the cell lies beyond.)

    Examples:
        >>> project_to_border(5, 14, 5, 2, 10, 10)   # straight east, past the last column
        (5, 9)
    """
    beyond = {"south": row, "west": col, "east": cols - 1 - col, "north": rows - 1 - row}
    side = min(beyond, key=lambda s: beyond[s])  # ties: the original's if-chain order
    d_row, d_col = row - robot_row, col - robot_col
    if d_row == 0 and d_col == 0:
        return row, col
    if d_col == 0:
        row = 0 if beyond["south"] < beyond["north"] else rows - 1
    elif d_row == 0:
        col = 0 if beyond["west"] < beyond["east"] else cols - 1
    else:
        slope = d_row / d_col
        offset = robot_row - slope * robot_col
        if side == "south":
            row, col = 0, int(-offset / slope)
        elif side == "west":
            row, col = int(offset), 0
        elif side == "east":
            row, col = int(slope * (cols - 1) + offset), cols - 1
        else:
            row, col = rows - 1, int((rows - 1 - offset) / slope)
    return min(max(row, 0), rows - 1), min(max(col, 0), cols - 1)


def line_cells(r0: int, c0: int, r1: int, c1: int) -> tuple[np.ndarray, np.ndarray]:
    """Cells of the digital straight line from ``(r0, c0)`` to ``(r1, c1)``, both included.

    Each step moves at most one cell along each axis (a Bresenham-equivalent DDA, rounding half up).

    Returns:
        ``(rows, cols)``: int64 arrays of ``max(|dr|, |dc|) + 1`` cells.

    Examples:
        >>> rows, cols = line_cells(0, 0, 1, 3)
        >>> rows.tolist(), cols.tolist()
        ([0, 0, 1, 1], [0, 1, 2, 3])
    """
    d_row, d_col = r1 - r0, c1 - c0
    n = max(abs(d_row), abs(d_col))
    if n == 0:
        return np.array([r0], dtype=np.int64), np.array([c0], dtype=np.int64)
    k = np.arange(n + 1, dtype=np.int64)
    rows = r0 + np.floor_divide(2 * k * d_row + n, 2 * n)
    cols = c0 + np.floor_divide(2 * k * d_col + n, 2 * n)
    return rows, cols


def path_lengths(
    grid: np.ndarray, start: tuple[int, int], goal: tuple[int, int]
) -> tuple[float, float, float]:
    """Path length [cells] of the straight line from ``start`` to ``goal``, split by cell class.

    The rule as written; :func:`rank` reads the same values for all its targets at once from
    ``_kernels.cfe_path_lengths`` (``tests/strategies/test_cfe_compiled.py`` holds the two equal).

    Args:
        grid: int8 (rows, cols) merged map.
        start, goal: ``(row, col)`` cells (the start may lie off the grid).

    Returns:
        ``(free, nonfree, oob)``: each step's length (1 or sqrt 2) goes to the class of the cell
        it enters: free (value 0), non-free (unknown or occupied), or off the grid.
    """
    rows, cols = line_cells(start[0], start[1], goal[0], goal[1])
    step = np.hypot(np.diff(rows), np.diff(cols))
    rows, cols = rows[1:], cols[1:]
    inside = (rows >= 0) & (rows < grid.shape[0]) & (cols >= 0) & (cols < grid.shape[1])
    value = np.full(rows.shape, FREE, dtype=np.int16)
    value[inside] = grid[rows[inside], cols[inside]]
    free = float(step[inside & (value == FREE)].sum())
    nonfree = float(step[inside & (value != FREE)].sum())
    oob = float(step[~inside].sum())
    return free, nonfree, oob


def planned_field(grid: np.ndarray, start: tuple[int, int], weights: Weights
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Dijkstra from ``start`` over the merged map: free cells cost 1, unknown ``obs_mult``,
    occupied cells are impassable (what a planner on the merged map would do)."""
    cost = np.where(grid == FREE, 1.0, weights.obs_mult)
    cost[grid == OCCUPIED] = np.inf
    r, c = start
    inside = 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1]
    if not inside:
        return np.full(grid.shape, np.inf), np.full(grid.size, -1, dtype=np.int64)
    return distance_field(cost, (r, c))


def planned_lengths(grid: np.ndarray, parent: np.ndarray, goal: tuple[int, int]
                    ) -> tuple[float, float, float] | None:
    """``(free, nonfree, 0)`` step lengths [cells] along the planned path to ``goal``, or None."""
    flat = goal[0] * grid.shape[1] + goal[1]
    cells = extract_path(parent, grid.shape[1], goal)
    if len(cells) < 2 and parent[flat] < 0:
        return None if len(cells) < 1 else (0.0, 0.0, 0.0)
    step = np.hypot(*np.diff(cells, axis=0).T)
    value = grid[cells[1:, 0], cells[1:, 1]]
    return float(step[value == FREE].sum()), float(step[value != FREE].sum()), 0.0


def path_cost(free: float, nonfree: float, oob: float, weights: Weights) -> float:
    """``min(1, (free + obs_mult nonfree + oob_mult oob) / diag)``."""
    total = free + weights.obs_mult * nonfree + weights.oob_mult * oob
    return min(1.0, total / weights.diag)


def blend(discount: float, dist: float, radius: float) -> float:
    """One alpha-blending step: ``d + (1 - d)(1 - dist / radius)``."""
    return discount + (1.0 - discount) * (1.0 - dist / radius)


def discounts(
    point: Point,
    me: Pose,
    team_goals: Sequence[Point],
    team_poses: Sequence[Pose],
    radius: float,
    damping: float,
) -> tuple[float, float, float]:
    """Goal, pose and combined discount of a target ``point`` [m] (``cellDiscount``).

    The rule as written; :func:`rank_table` reads the same values for all its targets at once
    from ``_kernels.cfe_evaluate`` (with :func:`path_cost` and :func:`utility`).

    Args:
        point: the target [m].
        me: this robot's pose (for the pose damping).
        team_goals: the teammates' current goals, in robot order.
        team_poses: the teammates' poses, in robot order.
        radius: only teammates (goals, poses) closer than this [m] count.
        damping: a teammate's pose term is scaled by ``min(1, dist(me, it) / damping)`` [m];
            ``0`` disables the damping (weight 1).

    Returns:
        ``(goal_discount, pose_discount, discount)``.
    """
    goal_disc = 0.0
    for goal in team_goals:
        dist = math.hypot(point.x - goal.x, point.y - goal.y)
        if dist < radius:
            goal_disc = blend(goal_disc, dist, radius)
    pose_disc = 0.0
    for pose in team_poses:
        dist = math.hypot(point.x - pose.x, point.y - pose.y)
        if dist < radius:
            apart = math.hypot(me.x - pose.x, me.y - pose.y)
            weight = min(1.0, apart / damping) if damping > 0 else 1.0
            pose_disc = blend(pose_disc, dist, radius) * weight
    high, low = max(goal_disc, pose_disc), min(goal_disc, pose_disc)
    return goal_disc, pose_disc, high + (1.0 - high) * low


def utility(cost: float, ig: float, discount: float, weights: Weights) -> float:
    """``-c_weight cost + i_weight ig - d_weight discount``."""
    return -weights.c_weight * cost + weights.i_weight * ig - weights.d_weight * discount


def target_cells(
    centroids: Sequence[Centroid],
    spec: GridSpec,
    robot_cell: tuple[int, int],
    magnitude: np.ndarray,
    unknown_count: np.ndarray,
    *,
    validate: bool,
    frontier_thres: float,
    upper_thres: float,
    unknown_cell_thres: int,
) -> dict[tuple[int, int], float]:
    """The goal cells ``{(col, row): ig}`` that the allocator evaluates (``compileCentroid``).

    The rule as written; CFE runs it on arrays, the validation once per decision for every robot
    (:func:`centroid_cells`, then :func:`targets_of` per robot).

    Args:
        centroids: the filter's list, or the robot's own centroids.
        spec: merged map geometry.
        robot_cell: ``(row, col)`` of the robot.
        magnitude, unknown_count: float / int (rows, cols) of the merged map.
        validate: check in-map centroids against the merged map (the filter's list only).
        frontier_thres, upper_thres: magnitude band of a frontier.
        unknown_cell_thres: "unknown" means more than this many unknown neighbours.
    """
    rows, cols = spec.shape
    targets: dict[tuple[int, int], float] = {}
    for centroid in centroids:
        row, col = spec.cell_of(centroid.x, centroid.y)
        if not spec.contains_cell(row, col):
            row, col = project_to_border(row, col, *robot_cell, rows, cols)
        elif validate:
            inner = 0 < row < rows - 1 and 0 < col < cols - 1
            edge = inner and frontier_thres <= magnitude[row, col] <= upper_thres
            if not edge and unknown_count[row, col] <= unknown_cell_thres:
                continue
        targets[(col, row)] = centroid.ig
    return targets


class TargetTable(NamedTuple):
    """The goal cells of one ranking as arrays, in (col, row) order (:func:`target_cells`' dict).

    Attributes:
        rows, cols: int64 (n,) the cells.
        ig: float64 (n,) their information gain.
    """

    rows: np.ndarray
    cols: np.ndarray
    ig: np.ndarray

    @classmethod
    def of(cls, targets: dict[tuple[int, int], float]) -> TargetTable:
        """The table of a ``{(col, row): ig}`` dict."""
        order = sorted(targets)
        return cls(np.array([row for _, row in order], dtype=np.int64),
                   np.array([col for col, _ in order], dtype=np.int64),
                   np.array([targets[key] for key in order], dtype=np.float64))


class CentroidCells(NamedTuple):
    """What :func:`target_cells` computes alike for every robot of a decision: each centroid's
    cell, after the validation, and whether it lies off the map (then projected per robot).

    Attributes:
        rows, cols: int64 (n,) the cells of the centroids kept, in list order.
        ig: float64 (n,) their information gain.
        off: bool (n,) off the merged map.
    """

    rows: np.ndarray
    cols: np.ndarray
    ig: np.ndarray
    off: np.ndarray


def centroid_cells(
    centroids: Sequence[Centroid],
    spec: GridSpec,
    magnitude: np.ndarray,
    unknown_count: np.ndarray,
    *,
    validate: bool,
    frontier_thres: float,
    upper_thres: float,
    unknown_cell_thres: int,
) -> CentroidCells:
    """:func:`target_cells` up to the robot's projection, on all centroids at once (arguments as
    there; ``tests/strategies/test_cfe_compiled.py`` holds :func:`targets_of` of this equal to it)."""
    n_rows, n_cols = spec.shape
    rows, cols = spec.cell_of(np.array([c.x for c in centroids], dtype=np.float64),
                              np.array([c.y for c in centroids], dtype=np.float64))
    ig = np.array([c.ig for c in centroids], dtype=np.float64)
    off = ~spec.contains_cell(rows, cols)
    if validate and rows.size:
        r, c = np.where(off, 0, rows), np.where(off, 0, cols)
        inner = (rows > 0) & (rows < n_rows - 1) & (cols > 0) & (cols < n_cols - 1)
        value = magnitude[r, c]
        edge = inner & (value >= frontier_thres) & (value <= upper_thres)
        keep = off | edge | (unknown_count[r, c] > unknown_cell_thres)
        rows, cols, ig, off = rows[keep], cols[keep], ig[keep], off[keep]
    return CentroidCells(rows, cols, ig, off)


def targets_of(cells: CentroidCells, robot_cell: tuple[int, int], shape: tuple[int, int]
               ) -> TargetTable:
    """One robot's :class:`TargetTable`: off-map centroids projected onto the border from
    ``robot_cell``, centroids on one cell collapsed into the last one, sorted by (col, row)."""
    rows, cols = cells.rows, cells.cols
    if cells.off.any():
        rows, cols = rows.copy(), cols.copy()
        for k in np.flatnonzero(cells.off).tolist():
            rows[k], cols[k] = project_to_border(int(rows[k]), int(cols[k]), *robot_cell, *shape)
    key = cols * shape[0] + rows  # (col, row) order: every row is inside the grid now
    _, first_reversed = np.unique(key[::-1], return_index=True)
    last = key.size - 1 - first_reversed
    return TargetTable(rows[last], cols[last], cells.ig[last])


def corner_points(spec: GridSpec, rows: np.ndarray, cols: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`corner_point` of many cells (the same float32 operations): float32 (n,) x, y [m]."""
    f32 = np.float32
    res = f32(spec.resolution)
    return (f32(spec.origin_x) + cols.astype(f32) * res, f32(spec.origin_y) + rows.astype(f32) * res)


def _xy(points: Sequence[Point] | Sequence[Pose]) -> np.ndarray:
    return np.array([(p.x, p.y) for p in points], dtype=np.float64).reshape(-1, 2)


def rank(
    targets: dict[tuple[int, int], float],
    grid: np.ndarray,
    spec: GridSpec,
    me: Pose,
    team_goals: Sequence[Point],
    team_poses: Sequence[Pose],
    weights: Weights,
) -> list[Candidate]:
    """Evaluate every target cell and rank them by utility, highest first.

    Args:
        targets: ``{(col, row): ig}`` from :func:`target_cells`.
        grid: int8 (rows, cols) merged map.
        spec: its geometry.
        me: this robot's pose.
        team_goals, team_poses: the teammates' current goals and poses.
        weights: allocator constants.
    """
    return rank_table(TargetTable.of(targets), grid, spec, me, team_goals, team_poses, weights)


def rank_table(
    table: TargetTable,
    grid: np.ndarray,
    spec: GridSpec,
    me: Pose,
    team_goals: Sequence[Point],
    team_poses: Sequence[Pose],
    weights: Weights,
) -> list[Candidate]:
    """:func:`rank` of a :class:`TargetTable`. With the straight-line cost, every target's
    lengths, :func:`path_cost`, :func:`discounts` and :func:`utility` come from one compiled call
    (``_kernels.cfe_evaluate``, held equal to these rules by ``tests/strategies/test_cfe_compiled.py``).
    """
    if weights.planned:
        return _rank_planned(table, grid, spec, me, team_goals, team_poses, weights)
    start = spec.cell_of(me.x, me.y)
    rows, cols = table.rows, table.cols
    xs, ys = spec.point_of(rows, cols)
    values = _kernels.cfe_evaluate(
        np.ascontiguousarray(grid, dtype=np.int8), start[0], start[1],
        np.ascontiguousarray(np.stack([rows, cols], axis=1), dtype=np.int64),
        np.ascontiguousarray(np.stack([xs, ys], axis=1), dtype=np.float64),
        np.ascontiguousarray(table.ig, dtype=np.float64), me.x, me.y, _xy(team_goals),
        _xy(team_poses), weights.obs_mult, weights.oob_mult, weights.c_weight, weights.d_weight,
        weights.i_weight, weights.radius, weights.damping, weights.diag)
    if weights.corner_goals:
        xs, ys = corner_points(spec, rows, cols)
    order = np.argsort(-values[:, 7], kind="stable")  # stable: ties keep (col, row) order
    return [Candidate(row, col, x, y, ig, *v) for row, col, x, y, ig, v in zip(
        rows[order].tolist(), cols[order].tolist(), xs[order].tolist(), ys[order].tolist(),
        table.ig[order].tolist(), values[order].tolist(), strict=True)]


def _rank_planned(
    table: TargetTable,
    grid: np.ndarray,
    spec: GridSpec,
    me: Pose,
    team_goals: Sequence[Point],
    team_poses: Sequence[Pose],
    weights: Weights,
) -> list[Candidate]:
    """:func:`rank` with the cost along the cheapest path over the merged map."""
    start = spec.cell_of(me.x, me.y)
    out = []
    field = planned_field(grid, start, weights)
    for row, col, ig in zip(table.rows.tolist(), table.cols.tolist(), table.ig.tolist(), strict=True):
        x, y = spec.point_of(row, col)
        if not np.isfinite(field[0][row, col]):
            continue  # no plan: the centroid is dropped, like a failed makePlan
        lengths = planned_lengths(grid, field[1], (row, col))
        if lengths is None:
            continue
        free, nonfree, oob = lengths
        cost = path_cost(free, nonfree, oob, weights)
        gd, pd, d = discounts(Point(x, y), me, team_goals, team_poses, weights.radius,
                              weights.damping)
        u = utility(cost, ig, d, weights)
        if weights.corner_goals:
            x, y = corner_point(spec, row, col)
        out.append(Candidate(row, col, x, y, ig, free, nonfree, oob, cost, gd, pd, d, u))
    out.sort(key=lambda c: -c.utility)  # stable: ties keep (col, row) order
    return out
