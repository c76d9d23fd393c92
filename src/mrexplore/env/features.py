"""What an agent observes, as functions over arrays: the map crop and the frontier targets.

Observation codes of a map cell: 0 unknown, 1 free, 2 occupied (ordered like the merge rule,
unknown < free < occupied, so a block of cells takes its maximum).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mrexplore.grid import FREE, OCCUPIED, GridSpec
from mrexplore.robot.frontiers import frontier_clusters

CODE_UNKNOWN, CODE_FREE, CODE_OCCUPIED = 0, 1, 2


def map_codes(grid: np.ndarray) -> np.ndarray:
    """uint8 codes (rows, cols) of an int8 occupancy grid (-1 unknown, 0 free, 100 occupied).

    Examples:
        >>> map_codes(np.array([[-1, 0, 100]], dtype=np.int8))
        array([[0, 1, 2]], dtype=uint8)
    """
    codes = np.zeros(grid.shape, dtype=np.uint8)
    codes[grid == FREE] = CODE_FREE
    codes[grid == OCCUPIED] = CODE_OCCUPIED
    return codes


def crop(codes: np.ndarray, spec: GridSpec, x: float, y: float, cells: int, downsample: int) -> np.ndarray:
    """The ``cells x cells`` observation around the point ``(x, y)`` [m], world-aligned.

    A window of ``cells * downsample`` map cells whose cell ``(h, h)``, ``h = cells * downsample // 2``,
    holds the point is cut from ``codes`` (unknown beyond the map), then each ``downsample x
    downsample`` block takes its largest code. Row 0 is the south edge, as in every grid here.

    Args:
        codes: uint8 (rows, cols) map codes on ``spec``.
        spec: geometry of ``codes``.
        x, y: the centre [m].
        cells: side of the result [observation cells].
        downsample: map cells per observation cell.

    Returns:
        uint8 (cells, cells).

    Examples:
        >>> spec = GridSpec(rows=2, cols=2, resolution=1.0, origin_x=0.0, origin_y=0.0)
        >>> crop(np.array([[1, 2], [1, 1]], dtype=np.uint8), spec, 0.5, 0.5, 2, 2)
        array([[0, 0],
               [0, 2]], dtype=uint8)
    """
    size = cells * downsample
    row, col = spec.cell_of(x, y)
    r0, c0 = row - size // 2, col - size // 2
    window = np.zeros((size, size), dtype=np.uint8)
    rs, re = max(r0, 0), min(r0 + size, spec.rows)
    cs, ce = max(c0, 0), min(c0 + size, spec.cols)
    if rs < re and cs < ce:
        window[rs - r0:re - r0, cs - c0:ce - c0] = codes[rs:re, cs:ce]
    return window.reshape(cells, downsample, cells, downsample).max(axis=(1, 3))


@dataclass(frozen=True)
class FrontierTargets:
    """One goal point per frontier cluster of a map.

    Attributes:
        points: float64 (n, 2) [m]: the cluster's cell nearest to its centroid (a cell of the
            cluster, so a goal on a frontier, even for a curved cluster).
        sizes: int64 (n,) [cells] of each cluster.
    """

    points: np.ndarray
    sizes: np.ndarray

    def __len__(self) -> int:
        return int(self.sizes.size)


def frontier_targets(grid: np.ndarray, spec: GridSpec, min_cluster: int) -> FrontierTargets:
    """The frontier clusters (8-connected, at least ``min_cluster`` cells) of ``grid`` as targets,
    in label order (deterministic: ties of distance to the centroid go to the first cell in
    row-major order)."""
    labels, n = frontier_clusters(grid, min_cluster)
    if n == 0:
        return FrontierTargets(np.zeros((0, 2)), np.zeros(0, dtype=np.int64))
    rows, cols = np.nonzero(labels)
    lab = labels[rows, cols].astype(np.int64)
    counts = np.bincount(lab, minlength=n + 1)[1:]
    centre_r = np.bincount(lab, weights=rows, minlength=n + 1)[1:] / counts
    centre_c = np.bincount(lab, weights=cols, minlength=n + 1)[1:] / counts
    d2 = (rows - centre_r[lab - 1]) ** 2 + (cols - centre_c[lab - 1]) ** 2
    order = np.lexsort((d2, lab))  # by label, then distance; stable, so row-major among ties
    first = order[np.r_[True, lab[order][1:] != lab[order][:-1]]]
    xs, ys = spec.point_of(rows[first], cols[first])
    return FrontierTargets(np.stack([xs, ys], axis=1), counts.astype(np.int64))


def nearest(targets: FrontierTargets, x: float, y: float, k: int, beyond: float) -> np.ndarray:
    """Indices of the up to ``k`` targets nearest to ``(x, y)`` (straight line), nearest first,
    leaving out those within ``beyond`` [m] (a goal that close counts as reached before anything
    new is seen); ties go to the lower index.

    Examples:
        >>> t = FrontierTargets(np.array([[3.0, 0.0], [1.0, 0.0], [0.2, 0.0]]), np.ones(3, dtype=int))
        >>> nearest(t, 0.0, 0.0, k=5, beyond=0.5).tolist()
        [1, 0]
    """
    if not len(targets):
        return np.zeros(0, dtype=np.int64)
    d = np.hypot(targets.points[:, 0] - x, targets.points[:, 1] - y)
    index = np.flatnonzero(d > beyond)
    return index[np.lexsort((index, d[index]))][:k]
