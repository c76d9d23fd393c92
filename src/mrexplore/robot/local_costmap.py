"""Rolling-window local costmap like costmap_2d's local_costmap in the seed (obstacle layer with
marking and ray-trace clearing from the robot's own laser, and an inflation layer; no static layer).

Source: ros-planning/navigation (noetic) ``costmap_2d`` (``Costmap2D::updateOrigin``,
``ObstacleLayer::raytraceFreespace``, ``InflationLayer::computeCost``, ``footprint.cpp``), with the
seed's ``local_costmap_params.yaml`` and ``costmap_common_params.yaml``. ``docs/local_planner.md``
lists each value's source and what is simplified.

Frames: world frame (metres, yaw counter-clockwise from +x), as :mod:`mrexplore.grid`. Costmap
values are costmap_2d's: 0 free, 1..252 inflated, 253 inscribed, 254 lethal. The compiled kernels
are in ``_rollout.pyx``; their slow twins in ``tests/reference.py``.
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore import _rollout
from mrexplore.config import LocalPlannerConfig
from mrexplore.grid import GridSpec, Pose

LETHAL = 254  # costmap_2d::LETHAL_OBSTACLE
INSCRIBED = 253  # costmap_2d::INSCRIBED_INFLATED_OBSTACLE


def padded_footprint(config: LocalPlannerConfig) -> np.ndarray:
    """costmap_2d::padFootprint: (k, 2) float64 [m], each coordinate moved out by the padding."""
    fp = np.asarray(config.footprint, dtype=np.float64)
    return np.ascontiguousarray(fp + np.sign(fp) * config.footprint_padding)


def inscribed_radius(footprint: np.ndarray) -> float:
    """costmap_2d::calculateMinAndMaxDistances' minimum: nearest vertex or edge line [m]."""
    best = math.inf
    k = len(footprint)
    for i in range(k):
        (x0, y0), (x1, y1) = footprint[i], footprint[(i + 1) % k]
        length = math.hypot(x1 - x0, y1 - y0)
        edge = abs(x0 * y1 - x1 * y0) / length if length > 0 else math.hypot(x0, y0)
        best = min(best, math.hypot(x0, y0), edge)
    return best


def inflation_costs(config: LocalPlannerConfig, inscribed: float) -> np.ndarray:
    """InflationLayer::computeCost by squared cell distance: uint8 (cell_inflation_radius^2 + 1,)."""
    res = config.resolution
    cells = int(max(0.0, math.ceil(config.inflation_radius / res)))  # Costmap2D::cellDistance
    d = np.sqrt(np.arange(cells * cells + 1, dtype=np.float64))
    factor = np.exp(-1.0 * config.cost_scaling_factor * (d * res - inscribed))
    table = ((INSCRIBED - 1) * factor).astype(np.uint8)
    table[d * res <= inscribed] = INSCRIBED
    table[0] = LETHAL
    return table


def outline_bounds(cost_by_d2: np.ndarray, footprint: np.ndarray, resolution: float) -> np.ndarray:
    """An upper bound of the footprint outline's cost by the squared cell distance [cells^2] from
    the robot's centre cell to the nearest lethal cell: uint8 (k,), beyond it 0.

    Every outline cell lies within ``rho`` = R / res + 2 cells of the centre cell (R the largest
    vertex norm; the centre's and each corner's truncation to a cell move each by less than
    sqrt(2) cells, and a Bresenham cell lies within half a cell of its edge), so it is at least
    ``sqrt(d2) - rho`` from the nearest lethal cell and costs at most the table's largest value
    from there on. LETHAL where the outline may reach a lethal cell (walk it).
    """
    rho = float(np.hypot(*footprint.T).max()) / resolution + 2.0
    top = len(cost_by_d2)
    suffix_max = np.maximum.accumulate(cost_by_d2[::-1])[::-1]
    size = int(math.ceil((math.sqrt(top) + rho) ** 2)) + 1
    near = np.sqrt(np.arange(size, dtype=np.float64)) - rho  # [cells], a lower bound
    index = np.floor(np.where(near > 0, near, 0.0) ** 2).astype(np.int64)
    table = np.where(index < top, suffix_max[np.minimum(index, top - 1)], 0).astype(np.uint8)
    table[near <= 0] = LETHAL
    return table


class LocalCostmap:
    """A rolling window around the robot: laser obstacles (marking and ray-trace clearing) and
    their inflation, like the seed's local_costmap (static_map false, track_unknown_space false:
    no static layer and no unknown cells).

    Attributes:
        obstacles: uint8 (rows, cols), the obstacle layer (0 free, 254 lethal); it rolls with the
            window and keeps what it saw, like costmap_2d's ObstacleLayer.
        cost: uint8 (rows, cols), the master grid after inflation (read-only: :meth:`refresh`
            keeps it while the obstacle layer is unchanged).
        outline_bound: uint8 (rows, cols), an upper bound of the footprint outline's cost with
            the robot's centre in each cell, at any yaw (:func:`outline_bounds`; 255 near the
            edge): lets the rollout skip footprint walks that cannot matter.
        origin_x, origin_y: lower-left corner [m]; it moves in whole cells.
    """

    def __init__(self, config: LocalPlannerConfig, exact: bool = False):
        """``exact``: inflate with the plain whole-grid distance transform and keep no outline
        bound (``outline_bound`` stays 255: every outline is walked), the path that tests and
        ``benchmarks/bench_local_planner.py`` hold the fast one against. Same results."""
        self.config = config
        self.exact = exact
        self.resolution = config.resolution
        self.cols = int(config.width / config.resolution)
        self.rows = int(config.height / config.resolution)
        self.origin_x = 0.0  # costmap_2d starts at origin 0 and rolls from there
        self.origin_y = 0.0
        self.obstacles = np.zeros((self.rows, self.cols), dtype=np.uint8)
        self.cost = np.zeros((self.rows, self.cols), dtype=np.uint8)
        self.footprint = padded_footprint(config)
        self.inscribed_radius = inscribed_radius(self.footprint)
        self._table = inflation_costs(config, self.inscribed_radius)
        self._bound_table = outline_bounds(self._table, self.footprint, self.resolution)
        # a centre cell nearer than this to the edge may put a corner off the window (a corner
        # lies within R / res of the centre's point, which is less than one cell past its cell)
        self._margin = int(math.ceil(float(np.hypot(*self.footprint.T).max()) / self.resolution)) + 1
        self.outline_bound = np.full((self.rows, self.cols), 255, dtype=np.uint8)
        # the obstacle layer that ``cost`` and ``outline_bound`` were made from (fast path), as bytes
        self._inflated: bytes | None = None

    @property
    def spec(self) -> GridSpec:
        return GridSpec(self.rows, self.cols, self.resolution, self.origin_x, self.origin_y)

    def roll(self, x: float, y: float) -> None:
        """Centre the window on ``(x, y)`` [m] (Costmap2D::updateOrigin with
        getSizeInMeters = (cells - 0.5) * resolution): cells that leave are forgotten."""
        res = self.resolution
        cell_ox = int((x - (self.cols - 1 + 0.5) * res / 2 - self.origin_x) / res)
        cell_oy = int((y - (self.rows - 1 + 0.5) * res / 2 - self.origin_y) / res)
        if cell_ox == 0 and cell_oy == 0:
            return
        rolled = np.zeros_like(self.obstacles)
        r0, r1 = max(cell_oy, 0), min(cell_oy + self.rows, self.rows)
        c0, c1 = max(cell_ox, 0), min(cell_ox + self.cols, self.cols)
        if r0 < r1 and c0 < c1:
            rolled[r0 - cell_oy:r1 - cell_oy, c0 - cell_ox:c1 - cell_ox] = self.obstacles[r0:r1, c0:c1]
        self.obstacles = rolled
        self.origin_x += cell_ox * res
        self.origin_y += cell_oy * res

    def update(self, pose: Pose, sensor: tuple[float, float], points: np.ndarray,
               valid: np.ndarray | None = None) -> None:
        """One costmap update (Costmap2DROS::updateMap) from one laser scan.

        Args:
            pose: the robot's pose (the window's centre and the footprint to clear).
            sensor: the laser's origin ``(x, y)`` [m], world frame.
            points: float (n, 2) beam end points [m], world frame.
            valid: bool (n,), False for readings that LaserProjection drops (max range / no return,
                below range_min): they neither mark nor clear. None: all valid.
        """
        self.roll(pose.x, pose.y)
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if valid is not None:
            pts = pts[np.asarray(valid, dtype=bool)]
        cfg = self.config
        _rollout.update_obstacles(self.obstacles, self.origin_x, self.origin_y, self.resolution,
                                  float(sensor[0]), float(sensor[1]), np.ascontiguousarray(pts),
                                  cfg.obstacle_range, cfg.raytrace_range, self.exact)
        if cfg.footprint_clearing_enabled:
            corners = self.footprint_corners(pose)
            if corners is not None:
                _rollout.fill_polygon(self.obstacles, corners, 0)
        self.refresh()

    def refresh(self) -> None:
        """The inflation layer (``cost``) and ``outline_bound`` from the obstacle layer as it is.

        Both depend on the obstacle layer's values alone (not on the origin), so the fast path
        keeps them when the layer equals the one they were made from (a robot that stands or
        turns in place often sees the same cells; the window then rolls by no cell)."""
        if self.exact:
            _rollout.inflate_exact(self.obstacles, self._table, self.cost)
            return
        layer = self.obstacles.tobytes()  # (a bytes comparison is a memcmp: cheaper than numpy's)
        if layer == self._inflated:
            return
        _rollout.inflate(self.obstacles, self._table, self.cost, self._bound_table, self._margin,
                         self.outline_bound)
        self._inflated = layer

    def footprint_corners(self, pose: Pose) -> np.ndarray | None:
        """int64 (k, 2): the footprint's corner cells ``(mx, my)`` at ``pose``; None if a corner
        lies off the window. One compiled call (the same arithmetic); ``exact``: with numpy."""
        if not self.exact:
            return _rollout.footprint_corners(self.footprint, pose.x, pose.y, pose.yaw, self.origin_x,
                                              self.origin_y, self.resolution, self.rows, self.cols)
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        fx, fy = self.footprint[:, 0], self.footprint[:, 1]
        wx = pose.x + (fx * c - fy * s)
        wy = pose.y + (fx * s + fy * c)
        if wx.min() < self.origin_x or wy.min() < self.origin_y:
            return None
        mx = ((wx - self.origin_x) / self.resolution).astype(np.int64)
        my = ((wy - self.origin_y) / self.resolution).astype(np.int64)
        if mx.max() >= self.cols or my.max() >= self.rows:
            return None
        return np.ascontiguousarray(np.stack([mx, my], axis=1))

    def footprint_cells(self, pose: Pose) -> np.ndarray | None:
        """bool (rows, cols): the footprint's outline cells and the cells between them per column
        (Costmap2D::convexFillCells); None if a corner lies off the window."""
        corners = self.footprint_corners(pose)
        return None if corners is None else _rollout.polygon_cells(self.rows, self.cols, corners)

    def footprint_cost(self, x: float, y: float, yaw: float) -> float:
        """The worst cost on the footprint outline at a pose; -1 lethal, -3 off the window."""
        return _rollout.footprint_cost(self.cost, self.origin_x, self.origin_y, self.resolution,
                                       self.footprint, x, y, yaw)
