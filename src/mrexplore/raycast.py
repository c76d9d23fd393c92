"""Exact 2D ray casting on occupancy grids (Amanatides & Woo 1987 grid traversal).

One traversal rule is shared by the lidar (where does a beam first enter an occupied cell of the
truth) and the mapper (which cells does a beam pass through). The traversal visits every cell the
ray's line touches, in order. Where the ray passes exactly through a cell corner, both side cells are
tested, so no ray slips through a diagonal gap between two occupied cells.

Distances are in metres; grids use the project's rule ``row = floor((y - oy) / res)`` (see
:mod:`mrexplore.grid`). ``inf`` means "no hit".
"""

from __future__ import annotations

import math

import numba
import numpy as np

# A step parameter below this is treated as a tie between the x and y crossings. Chosen well above
# float64 round-off for grids up to ~1e5 cells and far below any real geometric difference.
_TIE_EPS = 1e-12


@numba.njit(cache=True, fastmath=False)
def _first_hit(blocked, px, py, dx, dy, t_max):
    """Parameter t [cells] where the ray ``(px, py) + t (dx, dy)`` enters a blocked cell.

    ``(px, py)`` is the start in cell units (col, row as floats), ``(dx, dy)`` a unit direction.
    Returns ``inf`` when no blocked cell is met within ``t_max`` or the ray leaves the grid.
    """
    rows, cols = blocked.shape
    col = int(math.floor(px))
    row = int(math.floor(py))
    if row < 0 or row >= rows or col < 0 or col >= cols:
        return math.inf
    if blocked[row, col]:
        return 0.0
    step_c = 1 if dx > 0 else -1
    step_r = 1 if dy > 0 else -1
    # 1. distances along the ray to the first vertical / horizontal cell boundary
    if dx != 0.0:
        next_x = col + 1.0 if dx > 0 else float(col)
        t_x = (next_x - px) / dx
        dt_x = abs(1.0 / dx)
    else:
        t_x = math.inf
        dt_x = math.inf
    if dy != 0.0:
        next_y = row + 1.0 if dy > 0 else float(row)
        t_y = (next_y - py) / dy
        dt_y = abs(1.0 / dy)
    else:
        t_y = math.inf
        dt_y = math.inf
    # 2. walk cell by cell, always crossing the nearer boundary first
    while True:
        if abs(t_x - t_y) <= _TIE_EPS * max(1.0, t_x):
            t = t_x
            if t > t_max:
                return math.inf
            # 3. exact corner: the two side cells close the diagonal gap
            side_c = col + step_c
            side_r = row + step_r
            if 0 <= side_c < cols and blocked[row, side_c]:
                return t
            if 0 <= side_r < rows and blocked[side_r, col]:
                return t
            col = side_c
            row = side_r
            t_x += dt_x
            t_y += dt_y
        elif t_x < t_y:
            t = t_x
            if t > t_max:
                return math.inf
            col += step_c
            t_x += dt_x
        else:
            t = t_y
            if t > t_max:
                return math.inf
            row += step_r
            t_y += dt_y
        if row < 0 or row >= rows or col < 0 or col >= cols:
            return math.inf
        if blocked[row, col]:
            return t


@numba.njit(cache=True)
def cast_rays(blocked, origin_x, origin_y, resolution, sx, sy, angles, max_range):
    """Range [m] of each beam from the sensor at ``(sx, sy)`` to the first blocked cell.

    Args:
        blocked: bool (rows, cols), True where a beam stops (occupied truth cells).
        origin_x, origin_y, resolution: grid geometry [m].
        sx, sy: sensor position [m], world frame.
        angles: float64 (n_beams,), beam directions [rad], world frame.
        max_range: [m]; a beam that meets nothing within it returns ``inf``.

    Returns:
        float64 (n_beams,): ranges [m], ``inf`` for no hit.
    """
    n = angles.shape[0]
    out = np.empty(n, dtype=np.float64)
    px = (sx - origin_x) / resolution
    py = (sy - origin_y) / resolution
    t_max = max_range / resolution
    for i in range(n):
        t = _first_hit(blocked, px, py, math.cos(angles[i]), math.sin(angles[i]), t_max)
        out[i] = t * resolution
    return out


@numba.njit(cache=True)
def traverse(px, py, ex, ey, rows, cols, out_rows, out_cols):
    """Cells the segment from ``(px, py)`` to ``(ex, ey)`` (cell units) passes through, in order.

    Writes at most ``out_rows.shape[0]`` cells into ``out_rows`` / ``out_cols`` and returns how many.
    The last cell written is the one containing the end point when it lies inside the grid. At an
    exact corner the traversal steps diagonally (the mapper marks neither side cell).
    """
    capacity = out_rows.shape[0]
    col = int(math.floor(px))
    row = int(math.floor(py))
    end_c = int(math.floor(ex))
    end_r = int(math.floor(ey))
    dx = ex - px
    dy = ey - py
    length = math.hypot(dx, dy)
    count = 0
    if 0 <= row < rows and 0 <= col < cols and count < capacity:
        out_rows[count] = row
        out_cols[count] = col
        count += 1
    if length == 0.0:
        return count
    dx /= length
    dy /= length
    step_c = 1 if dx > 0 else -1
    step_r = 1 if dy > 0 else -1
    t_x = ((col + 1.0 if dx > 0 else float(col)) - px) / dx if dx != 0.0 else math.inf
    t_y = ((row + 1.0 if dy > 0 else float(row)) - py) / dy if dy != 0.0 else math.inf
    dt_x = abs(1.0 / dx) if dx != 0.0 else math.inf
    dt_y = abs(1.0 / dy) if dy != 0.0 else math.inf
    while (row != end_r or col != end_c) and count < capacity:
        if abs(t_x - t_y) <= _TIE_EPS * max(1.0, t_x):
            if t_x > length:
                break
            col += step_c
            row += step_r
            t_x += dt_x
            t_y += dt_y
        elif t_x < t_y:
            if t_x > length:
                break
            col += step_c
            t_x += dt_x
        else:
            if t_y > length:
                break
            row += step_r
            t_y += dt_y
        if row < 0 or row >= rows or col < 0 or col >= cols:
            break
        out_rows[count] = row
        out_cols[count] = col
        count += 1
    return count


def beam_angles(n_beams: int, fov_rad: float) -> np.ndarray:
    """Beam angles [rad] relative to the heading: ``n_beams`` evenly over ``[-fov/2, +fov/2]``.

    Like Gazebo's ray sensor, the first and last beams lie on the edges of the field of view.
    """
    if n_beams == 1:
        return np.zeros(1)
    return np.linspace(-fov_rad / 2.0, fov_rad / 2.0, n_beams)
