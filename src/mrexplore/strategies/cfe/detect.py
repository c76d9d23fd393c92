"""CFE detector: Sobel frontier detection, radius clustering, centroid push and information gain.

Thesis section 4.1 (Algorithm 2), as the seed's ``Environment::getFrontierCells``,
``edgeGrad``, ``clusterFrontier`` and ``findNearestUnknown`` really behave
(``reference/cfe_as_implemented.md`` 4.1-4.2):

1. Sobel on the *absolute* cell values (unknown -1 -> 1, free 0, occupied 100). ``gx`` is the east
   column minus the west column, ``gy`` the north row minus the south row (weights 1-2-1); the
   magnitude is ``|gx| + |gy|`` and the gradient angle ``atan2(gy, gx)`` points toward the unknown.
   An unknown, non-border cell is a frontier cell if ``frontier_thres <= magnitude <= upper_thres``:
   a straight free/unknown edge gives 4, a corner 6, a lone free neighbour 2, and any occupied
   neighbour adds about 100.
2. Flood fill over frontier cells: the neighbours of a cell ``v`` are the frontier cells in the
   window ``[v - r, v + r - 1]`` on both axes (``r = cluster_rad`` cells; the original's loop
   bounds), clipped to ``[1, size - 3]``. The original's depth-first search pops the *last pushed*
   cell after each expansion instead of ``v``, so the last neighbour found is never expanded; that
   quirk changes which cells meet, and it is kept.
3. A cluster with more than ``cluster_size`` cells gives a centroid: the integer mean of its cells,
   pushed along the mean gradient angle, one cell per step, until it reaches a cell with more than
   ``unknown_cell_thres`` of its 8 neighbours unknown (or leaves the map).
4. ``ig`` = cluster size / the largest cluster size (small clusters included, as in the original).

Cells off the grid count as unknown wherever a 3x3 neighbourhood reaches past the border (the C++
reads past its array there; padding with unknown is the closest defined behaviour).

Grids are int8 ``(rows, cols)`` arrays, row 0 = south, as everywhere in mrexplore; "x" in the
original is our column and "y" our row.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from mrexplore import _kernels
from mrexplore.grid import UNKNOWN, GridSpec


class Centroid(NamedTuple):
    """A frontier centroid as the detectors publish it (``fyp_api/centroid``).

    Attributes:
        x, y: position [m] in the world frame (the centre of its cell; may lie off the map).
        ig: normalised information gain in (0, 1].
        grad: mean gradient angle [rad] of its cluster, pointing toward the unknown side.
    """

    x: float
    y: float
    ig: float
    grad: float


@dataclasses.dataclass(frozen=True)
class Detection:
    """What one detector pass over a map yields.

    Attributes:
        magnitude: float64 (rows, cols) Sobel magnitude ``|gx| + |gy|``.
        unknown_count: int (rows, cols) unknown cells among the 8 neighbours.
        frontier: bool (rows, cols) frontier cells.
        clusters: list of int64 (n, 2) ``(row, col)`` arrays, every cluster in search order.
        centroids: the centroids of the kept clusters, sorted by (col, row) of their cell.
        gx, gy: int32 (rows, cols) the Sobel gradients (:func:`sobel`).
    """

    magnitude: np.ndarray
    unknown_count: np.ndarray
    frontier: np.ndarray
    clusters: list[np.ndarray]
    centroids: list[Centroid]
    gx: np.ndarray
    gy: np.ndarray

    @functools.cached_property
    def angle(self) -> np.ndarray:
        """float64 (rows, cols) gradient angle ``atan2(gy, gx)`` [rad] (computed when first
        read: the detector itself needs it only on the kept clusters' cells)."""
        return np.arctan2(self.gy, self.gx).astype(np.float64)


def _padded_abs(grid: np.ndarray) -> np.ndarray:
    """int32 (rows + 2, cols + 2): ``|value|``, with a one-cell ring of unknown (1) around it."""
    return np.pad(np.abs(grid.astype(np.int32)), 1, mode="constant", constant_values=1)


def sobel(grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sobel gradients of the absolute cell values.

    Args:
        grid: int8 (rows, cols) occupancy grid (-1 / 0 / 100).

    Returns:
        ``(gx, gy)``: int32 (rows, cols); gx = east minus west column, gy = north minus south row.

    Examples:
        >>> g = np.array([[0, 0, -1], [0, 0, -1], [0, 0, -1]], dtype=np.int8)
        >>> gx, gy = sobel(g)
        >>> int(gx[1, 1]), int(gy[1, 1])
        (4, 0)
    """
    p = _padded_abs(grid)
    south, mid, north = p[:-2], p[1:-1], p[2:]
    west, east = slice(0, -2), slice(2, None)
    centre = slice(1, -1)
    gx = (south[:, east] + 2 * mid[:, east] + north[:, east]) - (
        south[:, west] + 2 * mid[:, west] + north[:, west]
    )
    gy = (north[:, west] + 2 * north[:, centre] + north[:, east]) - (
        south[:, west] + 2 * south[:, centre] + south[:, east]
    )
    return gx, gy


def sobel_magnitude(grid: np.ndarray) -> np.ndarray:
    """float64 (rows, cols): ``|gx| + |gy|`` of :func:`sobel` (the filter's ``calGrad``)."""
    gx, gy = sobel(grid)
    return (np.abs(gx) + np.abs(gy)).astype(np.float64)


def unknown_neighbours(grid: np.ndarray) -> np.ndarray:
    """int32 (rows, cols): how many of each cell's 8 neighbours are unknown (off-grid = unknown)."""
    unknown = np.pad(grid == UNKNOWN, 1, mode="constant", constant_values=True).astype(np.int32)
    rows, cols = grid.shape
    total = np.zeros((rows, cols), dtype=np.int32)
    for dr in (0, 1, 2):
        for dc in (0, 1, 2):
            if dr == 1 and dc == 1:
                continue
            total += unknown[dr : dr + rows, dc : dc + cols]
    return total


def border_mask(shape: tuple[int, int]) -> np.ndarray:
    """bool (rows, cols): the outermost ring of cells (never a frontier in the original)."""
    border = np.zeros(shape, dtype=bool)
    border[0, :] = border[-1, :] = border[:, 0] = border[:, -1] = True
    return border


def frontier_cells(
    grid: np.ndarray, magnitude: np.ndarray, frontier_thres: float, upper_thres: float
) -> np.ndarray:
    """bool (rows, cols): unknown non-border cells with ``frontier_thres <= magnitude <= upper``."""
    band = (magnitude >= frontier_thres) & (magnitude <= upper_thres)
    return (grid == UNKNOWN) & band & ~border_mask(grid.shape)


def cluster_frontier_cells(frontier: np.ndarray, cluster_rad: int) -> list[np.ndarray]:
    """Radius-search clustering of frontier cells, with the original's search order and quirk.

    Seeds are taken in the original's scan order (column-major: x outer, y inner). Expanding a
    cell ``v = (r, c)`` adds every not yet visited frontier cell of the window
    ``rows [max(1, r - rad), min(rows - 2, r + rad))`` x ``cols [max(1, c - rad),
    min(cols - 2, c + rad))`` to the cluster and to the stack (column-major), marks the window
    visited, and then pops the top of the stack (the last cell pushed, not ``v``).

    Args:
        frontier: bool (rows, cols) frontier cells.
        cluster_rad: window half-size [cells].

    Returns:
        Every cluster (also the small ones) as an int64 (n, 2) array of ``(row, col)``.
    """
    # compiled (the same seeds, windows and stack order); the plain loop is tests/reference.py's
    cells, starts = _kernels.cluster_cells(np.ascontiguousarray(frontier, dtype=np.uint8), int(cluster_rad))
    return [cells[starts[i]:starts[i + 1]] for i in range(len(starts) - 1)]


def push_to_unknown(
    unknown_count: np.ndarray, row: int, col: int, angle: float, unknown_cell_thres: int
) -> tuple[int, int]:
    """Walk from ``(row, col)`` along ``angle`` until a cell counts as unknown.

    The original's ``findNearestUnknown``.

    A cell counts as unknown when more than ``unknown_cell_thres`` of its 8 neighbours are unknown.
    The walk advances one cell length per step on a real-valued position and truncates it toward
    zero, like the original's ``(int)`` casts; it may stop one step off the map.

    Args:
        unknown_count: int (rows, cols) from :func:`unknown_neighbours`.
        row, col: start cell.
        angle: direction [rad] (0 = +col/east, pi/2 = +row/north).
        unknown_cell_thres: threshold on unknown neighbours.

    Returns:
        The final ``(row, col)``, possibly outside the grid.
    """
    rows, cols = unknown_count.shape
    dx, dy = math.cos(angle), math.sin(angle)
    raw_x, raw_y = float(col), float(row)
    while 0 <= row < rows and 0 <= col < cols:
        if unknown_count[row, col] > unknown_cell_thres:
            break
        raw_x += dx
        raw_y += dy
        col, row = int(raw_x), int(raw_y)
    return row, col


def centroids_of(
    clusters: list[np.ndarray],
    angle: np.ndarray,
    unknown_count: np.ndarray,
    spec: GridSpec,
    cluster_size: int,
    unknown_cell_thres: int,
) -> list[Centroid]:
    """Centroids of the clusters with more than ``cluster_size`` cells, pushed into the unknown.

    A centroid's gradient is the mean ``angle`` over its cluster's cells. Centroids landing on
    the same cell collapse into the last one (the original's map keyed by cell), and come out
    sorted by (col, row) of that cell.
    """
    return _centroids(clusters, lambda cells: float(angle[cells[:, 0], cells[:, 1]].mean()),
                      unknown_count, spec, cluster_size, unknown_cell_thres)


def _centroids(
    clusters: list[np.ndarray],
    mean_angle: Callable[[np.ndarray], float],
    unknown_count: np.ndarray,
    spec: GridSpec,
    cluster_size: int,
    unknown_cell_thres: int,
) -> list[Centroid]:
    """:func:`centroids_of` with the mean gradient angle of a cluster's cells from ``mean_angle``."""
    largest = max((len(c) for c in clusters), default=0)
    by_cell: dict[tuple[int, int], tuple[int, float]] = {}
    for cells in clusters:
        size = len(cells)
        if size <= cluster_size:
            continue
        row = int(cells[:, 0].sum()) // size
        col = int(cells[:, 1].sum()) // size
        grad = mean_angle(cells)
        row, col = push_to_unknown(unknown_count, row, col, grad, unknown_cell_thres)
        by_cell[(col, row)] = (size, grad)
    out = []
    for (col, row), (size, grad) in sorted(by_cell.items()):
        x, y = spec.point_of(row, col)
        out.append(Centroid(x, y, size / largest, grad))
    return out


def detect(
    grid: np.ndarray,
    spec: GridSpec,
    *,
    frontier_thres: float,
    upper_thres: float,
    cluster_rad: int,
    cluster_size: int,
    unknown_cell_thres: int,
) -> Detection:
    """One detector pass (thesis Algorithm 2) over ``grid``.

    Args:
        grid: int8 (rows, cols) map (the merged map in CFE).
        spec: its geometry (for centroid points).
        frontier_thres, upper_thres: magnitude band of a frontier cell.
        cluster_rad: clustering window half-size [cells].
        cluster_size: a cluster needs more than this many cells.
        unknown_cell_thres: unknown-neighbour count above which the centroid push stops.
    """
    # sobel(), unknown_neighbours(), the magnitude and frontier_cells() in one compiled pass
    # (the same integers and comparisons; tests/strategies/test_cfe_compiled.py)
    gx, gy, magnitude, unknown_count, frontier = _kernels.cfe_detect_maps(
        np.ascontiguousarray(grid, dtype=np.int8), float(frontier_thres), float(upper_thres))
    clusters = cluster_frontier_cells(frontier, cluster_rad)

    def mean_angle(cells: np.ndarray) -> float:  # Detection.angle's values on these cells only
        return float(np.arctan2(gy[cells[:, 0], cells[:, 1]], gx[cells[:, 0], cells[:, 1]]).mean())

    centroids = _centroids(clusters, mean_angle, unknown_count, spec, cluster_size,
                           unknown_cell_thres)
    return Detection(magnitude, unknown_count, frontier, clusters, centroids, gx, gy)
