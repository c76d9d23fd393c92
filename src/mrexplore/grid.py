"""Occupancy grids and the one coordinate rule of the project.

World frame: metres, x east, y north, yaw counter-clockwise from +x. A grid is a numpy array indexed
``(row, col)`` with::

    row = floor((y - origin_y) / resolution)
    col = floor((x - origin_x) / resolution)

so row 0 is the *southern* edge (min y). map_server images store row 0 at the *top* (max y); the one
flip between the two happens in :mod:`mrexplore.world` when reading or writing a file.

Cell values follow ``nav_msgs/OccupancyGrid``: ``-1`` unknown, ``0`` free, ``100`` occupied (int8).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

UNKNOWN = -1
FREE = 0
OCCUPIED = 100


class Pose(NamedTuple):
    """A planar pose: x, y [m] and yaw [rad] in the world frame."""

    x: float
    y: float
    yaw: float = 0.0


class Point(NamedTuple):
    """A point x, y [m] in the world frame (a goal is a point: move_base ignores yaw here)."""

    x: float
    y: float


@dataclass(frozen=True)
class GridSpec:
    """Geometry of a grid: ``rows x cols`` cells of ``resolution`` metres, lower-left at origin."""

    rows: int
    cols: int
    resolution: float
    origin_x: float
    origin_y: float

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.cols)

    @property
    def width_m(self) -> float:
        return self.cols * self.resolution

    @property
    def height_m(self) -> float:
        return self.rows * self.resolution

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` [m] of the grid's outer edges."""
        return (
            self.origin_x,
            self.origin_x + self.width_m,
            self.origin_y,
            self.origin_y + self.height_m,
        )

    def cell_of(self, x, y):
        """Cell indices ``(row, col)`` of points; works on scalars and arrays alike.

        Examples:
            >>> spec = GridSpec(rows=10, cols=20, resolution=0.1, origin_x=-1.0, origin_y=0.0)
            >>> spec.cell_of(-1.0, 0.0)
            (0, 0)
            >>> spec.cell_of(0.999, 0.05)   # the last column, first row
            (0, 19)
        """
        row = np.floor((np.asarray(y, dtype=float) - self.origin_y) / self.resolution)
        col = np.floor((np.asarray(x, dtype=float) - self.origin_x) / self.resolution)
        if row.ndim == 0:
            return int(row), int(col)
        return row.astype(np.int64), col.astype(np.int64)

    def point_of(self, row, col):
        """Centre ``(x, y)`` [m] of cells; scalars or arrays."""
        x = self.origin_x + (np.asarray(col, dtype=float) + 0.5) * self.resolution
        y = self.origin_y + (np.asarray(row, dtype=float) + 0.5) * self.resolution
        if x.ndim == 0:
            return float(x), float(y)
        return x, y

    def contains_cell(self, row, col):
        """True where ``(row, col)`` lies inside the grid."""
        row = np.asarray(row)
        col = np.asarray(col)
        return (row >= 0) & (row < self.rows) & (col >= 0) & (col < self.cols)

    def contains_point(self, x, y):
        """True where the point ``(x, y)`` [m] lies inside the grid."""
        return self.contains_cell(*self.cell_of(x, y))


@dataclass(frozen=True)
class OccupancyMap:
    """An int8 occupancy grid with its geometry (``data.shape == spec.shape``)."""

    data: np.ndarray
    spec: GridSpec

    def __post_init__(self) -> None:
        if self.data.shape != self.spec.shape:
            raise ValueError(f"grid data shape {self.data.shape} does not match {self.spec.shape}")

    @property
    def resolution(self) -> float:
        return self.spec.resolution

    def known_area_m2(self) -> float:
        return float(np.count_nonzero(self.data != UNKNOWN)) * self.spec.resolution**2

    def free_area_m2(self) -> float:
        return float(np.count_nonzero(self.data == FREE)) * self.spec.resolution**2

    def occupied_area_m2(self) -> float:
        return float(np.count_nonzero(self.data == OCCUPIED)) * self.spec.resolution**2


def empty_grid(spec: GridSpec, value: int = UNKNOWN) -> np.ndarray:
    """A new int8 grid of ``spec.shape`` filled with ``value``."""
    return np.full(spec.shape, value, dtype=np.int8)


def disc_cells(spec: GridSpec, x: float, y: float, reach: float) -> tuple[np.ndarray, np.ndarray]:
    """Cells ``(rows, cols)`` of ``spec`` whose centres lie within ``reach`` [m] of ``(x, y)``."""
    r_lo, c_lo = spec.cell_of(x - reach, y - reach)
    r_hi, c_hi = spec.cell_of(x + reach, y + reach)
    r_lo, c_lo = max(r_lo, 0), max(c_lo, 0)
    r_hi, c_hi = min(r_hi, spec.rows - 1), min(c_hi, spec.cols - 1)
    rows, cols = np.mgrid[r_lo:r_hi + 1, c_lo:c_hi + 1]
    xs, ys = spec.point_of(rows, cols)
    inside = np.hypot(xs - x, ys - y) <= reach
    return rows[inside], cols[inside]
