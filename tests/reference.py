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
    sx, sy = float(sx), float(sy)  # Python floats: a tiny direction divides to inf, silently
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


def ray_cells(spec: GridSpec, sx: float, sy: float, angle: float, length: float
              ) -> list[tuple[float, float, int, int]]:
    """``(t_in, t_out, row, col)`` of every grid cell the ray from ``(sx, sy)`` along ``angle``
    crosses with positive length and enters at ``t_in <= length`` [m], in the order it enters
    them (each cell's square clipped by the slab method; ``t_in`` is 0 for the start cell)."""
    sx, sy = float(sx), float(sy)
    dx, dy = math.cos(angle), math.sin(angle)
    reach = length + 2.0 * spec.resolution
    r_a, c_a = _cell(spec, sx, sy)
    r_b, c_b = _cell(spec, sx + reach * dx, sy + reach * dy)
    cells = []
    # only cells of the bounding box of the ray's first `reach` metres can be entered by `length`
    for row in range(max(min(r_a, r_b) - 1, 0), min(max(r_a, r_b) + 1, spec.rows - 1) + 1):
        for col in range(max(min(c_a, c_b) - 1, 0), min(max(c_a, c_b) + 1, spec.cols - 1) + 1):
            t_in, t_out = _slab(sx, sy, dx, dy, *_square(spec, row, col))
            t_in = max(t_in, 0.0)
            if t_out > t_in and t_in <= length:
                cells.append((t_in, t_out, row, col))
    cells.sort()
    return cells


# The kernel's tolerance [cells] for an entry parameter to count as "at" the measured range.
AT_RANGE_CELLS = 1e-9


def integrate_reference(logodds: np.ndarray, spec: GridSpec, sx: float, sy: float,
                        angles: np.ndarray, ranges: np.ndarray, config) -> None:
    """Twin of :func:`mrexplore.robot.mapping.integrate_scan` (in place, float32 like the kernel).

    Per beam, with the sensor on the grid: skipped unless ``range <= used_range``. Going along
    the cells the beam crosses, in order, the *hit cell* is the first one that the beam enters at
    or after the measured range (but not the start cell), or else the one holding the end point
    ``range + hit_extension``; every cell before it gets ``-l_miss``, it gets ``+l_hit``; a beam
    that leaves the grid first has no hit. Values are clamped to ``[-l_clamp, l_clamp]``; a
    ``nan`` cell starts from 0.
    """

    def add(row: int, col: int, delta: float) -> None:
        old = float(logodds[row, col])
        if math.isnan(old):
            old = 0.0
        logodds[row, col] = min(max(old + delta, -config.l_clamp), config.l_clamp)

    at_range = AT_RANGE_CELLS * spec.resolution
    for angle, measured in zip(angles.tolist(), ranges.tolist(), strict=True):
        if not measured <= config.used_range:
            continue
        end = measured + config.hit_extension
        for t_in, t_out, row, col in ray_cells(spec, sx, sy, angle, end):
            if (t_in >= measured - at_range and t_in > 0.0) or t_out > end:
                add(row, col, config.l_hit)
                break
            add(row, col, -config.l_miss)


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
