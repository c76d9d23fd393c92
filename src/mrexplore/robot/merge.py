"""Map merging with known transforms (thesis 4.4): cell-wise maximum, unknown < free < occupied.

Each input map has its own grid and a rigid transform ``T = (x, y, yaw)``: the pose of the map's
frame in the merged (global) frame. Every merged cell centre is mapped into each input map through
``T^-1`` and takes the largest value found there (-1 < 0 < 100). Because the values are ordered that
way, the maximum is exactly the thesis' rule "occupied wins over free wins over unknown".

Maps on one *lattice* (same resolution, origins a whole number of cells apart, identity
transforms: the simulator's robot maps, each with its own gmapping extent) take a fast path:
:func:`merge_aligned` merges them into the bounding box of their grids (the union the seed's
performance_evaluation builds, performance_evaluation.cpp:174-194, 298-327) by slicing, and
:func:`paste` puts one such map onto another grid of the lattice.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mrexplore.grid import UNKNOWN, GridSpec, Pose

IDENTITY = Pose(0.0, 0.0, 0.0)
_LATTICE_TOL = 1e-6  # [cells] origins this close to a whole number of cells apart share a lattice


def lattice_offset(src: GridSpec, dst: GridSpec) -> tuple[int, int] | None:
    """``(d_row, d_col)`` such that ``src`` cell ``(r, c)`` is ``dst`` cell ``(r + d_row, c + d_col)``,
    or None when the grids are not on one lattice (other resolution, or a fractional shift).

    Examples:
        >>> a = GridSpec(rows=4, cols=4, resolution=0.5, origin_x=1.0, origin_y=0.0)
        >>> b = GridSpec(rows=9, cols=9, resolution=0.5, origin_x=0.0, origin_y=-1.0)
        >>> lattice_offset(a, b)
        (2, 2)
    """
    if not math.isclose(src.resolution, dst.resolution, rel_tol=1e-9):
        return None
    d_col = (src.origin_x - dst.origin_x) / dst.resolution
    d_row = (src.origin_y - dst.origin_y) / dst.resolution
    if abs(d_col - round(d_col)) > _LATTICE_TOL or abs(d_row - round(d_row)) > _LATTICE_TOL:
        return None
    return int(round(d_row)), int(round(d_col))


def overlap(src: GridSpec, dst: GridSpec) -> tuple[tuple[slice, slice], tuple[slice, slice]] | None:
    """The slices ``(dst_index, src_index)`` of the cells two grids of one lattice share, or None
    when they share none.

    Raises:
        ValueError: the grids are not on one lattice.
    """
    offset = lattice_offset(src, dst)
    if offset is None:
        raise ValueError(f"grids {src} and {dst} are not on one lattice")
    d_row, d_col = offset
    r0, r1 = max(0, d_row), min(dst.rows, d_row + src.rows)
    c0, c1 = max(0, d_col), min(dst.cols, d_col + src.cols)
    if r1 <= r0 or c1 <= c0:
        return None
    return ((slice(r0, r1), slice(c0, c1)),
            (slice(r0 - d_row, r1 - d_row), slice(c0 - d_col, c1 - d_col)))


def paste(grid: np.ndarray, src: GridSpec, dst: GridSpec, fill: int = UNKNOWN) -> np.ndarray:
    """``grid`` (of ``src``) on ``dst``'s cells: a new array of ``dst.shape`` and ``grid``'s dtype,
    ``fill`` where ``src`` does not reach. Both grids must be on one lattice."""
    if src == dst:
        return np.array(grid, copy=True)
    out = np.full(dst.shape, fill, dtype=grid.dtype)
    shared = overlap(src, dst)
    if shared is not None:
        out[shared[0]] = grid[shared[1]]
    return out


def union_spec(specs: Sequence[GridSpec]) -> GridSpec:
    """The bounding box of grids on one lattice (on that lattice, origin of the first grid's)."""
    first = specs[0]
    lo_r = lo_c = 0
    hi_r, hi_c = first.rows, first.cols
    for spec in specs[1:]:
        offset = lattice_offset(spec, first)
        if offset is None:
            raise ValueError(f"grids {spec} and {first} are not on one lattice")
        lo_r, lo_c = min(lo_r, offset[0]), min(lo_c, offset[1])
        hi_r, hi_c = max(hi_r, offset[0] + spec.rows), max(hi_c, offset[1] + spec.cols)
    res = first.resolution
    return GridSpec(rows=hi_r - lo_r, cols=hi_c - lo_c, resolution=res,
                    origin_x=first.origin_x + lo_c * res, origin_y=first.origin_y + lo_r * res)


def merge_aligned(maps: Sequence[np.ndarray], specs: Sequence[GridSpec],
                  out: GridSpec | None = None) -> tuple[np.ndarray, GridSpec]:
    """Cell-wise maximum of maps on one lattice, into ``out`` (default: their bounding box).

    Returns:
        ``(merged, spec)``: a new int8 array and its geometry.
    """
    spec = union_spec(specs) if out is None else out
    if all(s == spec for s in specs):
        return np.maximum.reduce(list(maps)).astype(np.int8, copy=True), spec
    merged = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    for grid, src in zip(maps, specs, strict=True):
        shared = overlap(src, spec)
        if shared is not None:
            np.maximum(merged[shared[0]], grid[shared[1]], out=merged[shared[0]])
    return merged, spec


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
