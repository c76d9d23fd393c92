"""Map merging with known transforms (thesis 4.4): cell-wise maximum, unknown < free < occupied.

Each input map has its own grid and a rigid transform ``T = (x, y, yaw)``: the pose of the map's
frame in the merged (global) frame. Every merged cell centre is mapped into each input map through
``T^-1`` and takes the largest value found there (-1 < 0 < 100). Because the values are ordered that
way, the maximum is exactly the thesis' rule "occupied wins over free wins over unknown".
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mrexplore.grid import UNKNOWN, GridSpec, Pose

IDENTITY = Pose(0.0, 0.0, 0.0)


def lookup_indices(out: GridSpec, src: GridSpec, transform: Pose) -> tuple[np.ndarray, np.ndarray]:
    """For each cell of ``out``, the flat index of the ``src`` cell under it, and a validity mask.

    Returns:
        ``(flat_index, inside)``, both of ``out.shape``; ``flat_index`` is only meaningful where
        ``inside``.
    """
    rows, cols = np.indices(out.shape)
    gx, gy = out.point_of(rows, cols)
    # global -> map frame: p_map = R(-yaw) (p_global - t)
    c, s = math.cos(transform.yaw), math.sin(transform.yaw)
    dx, dy = gx - transform.x, gy - transform.y
    mx = c * dx + s * dy
    my = -s * dx + c * dy
    r, q = src.cell_of(mx, my)
    inside = src.contains_cell(r, q)
    flat = np.where(inside, r * src.cols + q, 0)
    return flat, inside


class Merger:
    """Merges maps of fixed grids and transforms into ``out``; index tables are built once."""

    def __init__(self, out: GridSpec, specs: Sequence[GridSpec], transforms: Sequence[Pose]):
        self.out = out
        self.identity = all(s == out for s in specs) and all(t == IDENTITY for t in transforms)
        self.tables = [] if self.identity else [
            lookup_indices(out, s, t) for s, t in zip(specs, transforms, strict=True)
        ]

    def merge(self, maps: Sequence[np.ndarray]) -> np.ndarray:
        """The merged int8 map of ``out.shape`` (a new array)."""
        if self.identity:
            return np.maximum.reduce(list(maps)).astype(np.int8, copy=True)
        merged = np.full(self.out.shape, UNKNOWN, dtype=np.int8)
        for grid, (flat, inside) in zip(maps, self.tables, strict=True):
            values = np.where(inside, grid.ravel()[flat], UNKNOWN).astype(np.int8)
            np.maximum(merged, values, out=merged)
        return merged


def merge_maps(maps: Sequence[np.ndarray], specs: Sequence[GridSpec],
               transforms: Sequence[Pose], out: GridSpec) -> np.ndarray:
    """Merge ``maps`` (each int8 of its spec's shape) into a new int8 grid of ``out``."""
    return Merger(out, specs, transforms).merge(maps)
