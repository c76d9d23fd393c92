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


class LocalCostmap:
    """A rolling window around the robot: laser obstacles (marking and ray-trace clearing) and
    their inflation, like the seed's local_costmap (static_map false, track_unknown_space false:
    no static layer and no unknown cells).

    Attributes:
        obstacles: uint8 (rows, cols), the obstacle layer (0 free, 254 lethal); it rolls with the
            window and keeps what it saw, like costmap_2d's ObstacleLayer.
        cost: uint8 (rows, cols), the master grid after inflation.
        box_max: uint8 (rows, cols), the largest cost within ``box`` cells of each cell (255 near
            the border): lets the rollout skip footprint walks that cannot matter.
        origin_x, origin_y: lower-left corner [m]; it moves in whole cells.
    """

    def __init__(self, config: LocalPlannerConfig):
        self.config = config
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
        # a box of +-box cells around a cell holds the footprint's outline at any yaw (the corner
        # cells lie within ceil(r / res) of the centre cell, plus one for the truncation)
        self.box = int(math.ceil(float(np.hypot(*self.footprint.T).max()) / self.resolution)) + 1
        self.box_max = np.zeros((self.rows, self.cols), dtype=np.uint8)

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
                                  cfg.obstacle_range, cfg.raytrace_range)
        if cfg.footprint_clearing_enabled:
            inside = self.footprint_cells(pose)
            if inside is not None:
                self.obstacles[inside] = 0
        _rollout.inflate(self.obstacles, self._table, self.cost)
        _rollout.box_max(self.cost, self.box, self.box_max)

    def footprint_cells(self, pose: Pose) -> np.ndarray | None:
        """bool (rows, cols): the footprint's outline cells and the cells between them per column
        (Costmap2D::convexFillCells); None if a corner lies off the window."""
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        fx, fy = self.footprint[:, 0], self.footprint[:, 1]
        wx = pose.x + (fx * c - fy * s)
        wy = pose.y + (fx * s + fy * c)
        if np.any(wx < self.origin_x) or np.any(wy < self.origin_y):
            return None
        mx = ((wx - self.origin_x) / self.resolution).astype(np.int64)
        my = ((wy - self.origin_y) / self.resolution).astype(np.int64)
        if np.any(mx >= self.cols) or np.any(my >= self.rows):
            return None
        corners = np.ascontiguousarray(np.stack([mx, my], axis=1))
        return _rollout.polygon_cells(self.rows, self.cols, corners)

    def footprint_cost(self, x: float, y: float, yaw: float) -> float:
        """The worst cost on the footprint outline at a pose; -1 lethal, -3 off the window."""
        return _rollout.footprint_cost(self.cost, self.origin_x, self.origin_y, self.resolution,
                                       self.footprint, x, y, yaw)
