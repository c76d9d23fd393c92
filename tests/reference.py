"""Slow, obviously-correct twins of the compiled kernels, for differential tests.

Each twin restates what its kernel promises, in plain Python loops over cells and beams, with no
grid walk, no distance-field march and no cleverness; the tests check the fast kernels against them
on seeded random scenes. Positions are in metres and cells follow the project's rule
``row = floor((y - origin_y) / res)``, ``col = floor((x - origin_x) / res)``.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph

from mrexplore.grid import FREE, UNKNOWN, GridSpec


def _slab(sx: float, sy: float, dx: float, dy: float, x0: float, x1: float, y0: float,
          y1: float) -> tuple[float, float]:
    """Parameters ``(t_in, t_out)`` of the line ``s + t d`` inside the closed square
    ``[x0, x1] x [y0, y1]`` (slab method); ``t_in > t_out`` when the line misses it."""
    t_in, t_out = -math.inf, math.inf
    for s, d, lo, hi in ((sx, dx, x0, x1), (sy, dy, y0, y1)):
        if d == 0.0:
            if s < lo or s > hi:
                return math.inf, -math.inf
            continue
        a = (lo - s) / d
        b = (hi - s) / d
        t_in = max(t_in, min(a, b))
        t_out = min(t_out, max(a, b))
    return t_in, t_out


def _square(spec: GridSpec, row: int, col: int) -> tuple[float, float, float, float]:
    """``(x0, x1, y0, y1)`` [m] of a cell's square."""
    x0 = spec.origin_x + col * spec.resolution
    y0 = spec.origin_y + row * spec.resolution
    return x0, x0 + spec.resolution, y0, y0 + spec.resolution


def _cell(spec: GridSpec, x: float, y: float) -> tuple[int, int]:
    return (math.floor((y - spec.origin_y) / spec.resolution),
            math.floor((x - spec.origin_x) / spec.resolution))


def ray_hit_reference(blocked: np.ndarray, spec: GridSpec, sx: float, sy: float, angle: float,
                      max_range: float) -> float:
    """Range [m] from ``(sx, sy)`` along ``angle`` to the first blocked cell, or ``inf``.

    Every blocked cell's closed square is intersected with the ray (touching an edge or a corner
    counts as a hit); the answer is the smallest entry parameter ``t >= 0`` if it is at most
    ``max_range``. A ray that starts in a blocked cell returns 0; a ray that starts off the grid
    returns ``inf`` (like the kernel, which only walks the grid).
    """
    rows, cols = blocked.shape
    r0, c0 = _cell(spec, sx, sy)
    if not (0 <= r0 < rows and 0 <= c0 < cols):
        return math.inf
    if blocked[r0, c0]:
        return 0.0
    dx, dy = math.cos(angle), math.sin(angle)
    best = math.inf
    for row, col in zip(*np.nonzero(blocked), strict=True):
        t_in, t_out = _slab(sx, sy, dx, dy, *_square(spec, int(row), int(col)))
        if t_in <= t_out and t_out >= 0.0:
            best = min(best, max(t_in, 0.0))
    return best if best <= max_range else math.inf


def traversed_cells(spec: GridSpec, sx: float, sy: float, ex: float, ey: float
                    ) -> list[tuple[int, int]]:
    """Grid cells the segment from ``(sx, sy)`` to ``(ex, ey)`` crosses with positive length,
    in the order the segment enters them (each cell's square clipped by the slab method)."""
    dx, dy = ex - sx, ey - sy
    r_a, c_a = _cell(spec, sx, sy)
    r_b, c_b = _cell(spec, ex, ey)
    hits = []
    # only cells of the segment's bounding box can meet it; one cell of margin for rounding
    for row in range(max(min(r_a, r_b) - 1, 0), min(max(r_a, r_b) + 1, spec.rows - 1) + 1):
        for col in range(max(min(c_a, c_b) - 1, 0), min(max(c_a, c_b) + 1, spec.cols - 1) + 1):
            t_in, t_out = _slab(sx, sy, dx, dy, *_square(spec, row, col))
            t_in, t_out = max(t_in, 0.0), min(t_out, 1.0)
            if t_out > t_in:
                hits.append((t_in, row, col))
    hits.sort()
    return [(row, col) for _, row, col in hits]


def integrate_reference(logodds: np.ndarray, spec: GridSpec, sx: float, sy: float,
                        angles: np.ndarray, ranges: np.ndarray, config) -> None:
    """Twin of :func:`mrexplore.mapping.integrate_scan` (in place, float32 like the kernel).

    Per beam: skipped unless ``range <= used_range``; end point ``s + (range + hit_extension) d``;
    every crossed cell before the end point's cell gets ``-l_miss``, the end point's cell (if on
    the grid) ``+l_hit``; clamped to ``[-l_clamp, l_clamp]``; a ``nan`` cell starts from 0.
    """

    def add(row: int, col: int, delta: float) -> None:
        old = float(logodds[row, col])
        if math.isnan(old):
            old = 0.0
        logodds[row, col] = min(max(old + delta, -config.l_clamp), config.l_clamp)

    for angle, measured in zip(angles, ranges, strict=True):
        if not measured <= config.used_range:
            continue
        length = measured + config.hit_extension
        ex = sx + length * math.cos(angle)
        ey = sy + length * math.sin(angle)
        end = _cell(spec, ex, ey)
        for cell in traversed_cells(spec, sx, sy, ex, ey):
            if cell == end:
                break
            add(*cell, -config.l_miss)
        if 0 <= end[0] < spec.rows and 0 <= end[1] < spec.cols:
            add(*end, config.l_hit)


def dijkstra_reference(cost: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Path costs from ``start`` over the 8-connected grid: scipy's Dijkstra on an explicit graph.

    Edge ``u -> v`` for each of the 8 neighbours ``v`` of ``u`` with finite ``cost[v]``, weight
    ``cost[v]`` times the step length (1 or sqrt 2). Costs must be > 0 (scipy drops zero edges).
    """
    rows, cols = cost.shape
    src, dst, weight = [], [], []
    for r in range(rows):
        for c in range(cols):
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    nr, nc = r + dr, c + dc
                    if (dr, dc) == (0, 0) or not (0 <= nr < rows and 0 <= nc < cols):
                        continue
                    if not math.isfinite(cost[nr, nc]):
                        continue
                    src.append(r * cols + c)
                    dst.append(nr * cols + nc)
                    weight.append(cost[nr, nc] * math.hypot(dr, dc))
    graph = scipy.sparse.csr_matrix((weight, (src, dst)), shape=(rows * cols, rows * cols))
    dist = scipy.sparse.csgraph.dijkstra(graph, directed=True, indices=start[0] * cols + start[1])
    return dist.reshape(rows, cols)


def frontier_reference(grid: np.ndarray) -> np.ndarray:
    """bool: free cells with at least one unknown 4-neighbour on the grid (nested loops)."""
    rows, cols = grid.shape
    out = np.zeros((rows, cols), dtype=bool)
    for r in range(rows):
        for c in range(cols):
            if grid[r, c] != FREE:
                continue
            for nr, nc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
                if 0 <= nr < rows and 0 <= nc < cols and grid[nr, nc] == UNKNOWN:
                    out[r, c] = True
    return out
