"""Exact 2D ray casting on occupancy grids (Amanatides & Woo 1987 grid walk, sped up in open space
by marching along a distance field).

The walk visits, in order, every cell whose interior the ray passes through; where the ray passes
exactly through a cell corner both side cells are tested, so no ray slips through a diagonal gap
between two blocked cells. (A ray running exactly along a grid line tests the cells on one side.)
In open space the ray jumps ahead by the cell's clearance (the distance from the cell centre to the
nearest blocked cell centre, minus 1.5 cells, which no blocked cell can lie within), so the result
is the same as walking every cell.

Distances are in metres; grids use the project's rule ``row = floor((y - oy) / res)``
(:mod:`mrexplore.grid`). ``inf`` means "no hit". The compiled kernel is in ``_kernels.pyx``; its slow
twin, which tests each ray against every blocked cell's square, is ``tests/reference.py``.
"""

from __future__ import annotations

import numpy as np

from mrexplore import _kernels
from mrexplore.grid import GridSpec
from mrexplore.imaging import distance_to


def clearance_cells(blocked: np.ndarray) -> np.ndarray:
    """float32 (rows, cols): distance [cells] from each cell centre to the nearest blocked centre.

    A large finite value everywhere when nothing is blocked.
    """
    if not blocked.any():
        return np.full(blocked.shape, float(sum(blocked.shape)), dtype=np.float32)
    return distance_to(blocked).astype(np.float32)


class RayCaster:
    """Casts rays against a fixed ``blocked`` grid (bool (rows, cols)) of geometry ``spec``."""

    def __init__(self, blocked: np.ndarray, spec: GridSpec):
        self.spec = spec
        self.blocked = np.ascontiguousarray(blocked, dtype=np.uint8)
        self.clear = np.ascontiguousarray(clearance_cells(blocked.astype(bool)))

    def cast(self, sx: float, sy: float, angles: np.ndarray, max_range: float) -> np.ndarray:
        """Range [m] of each beam from ``(sx, sy)`` [m] to the first blocked cell.

        Args:
            sx, sy: ray origin [m], world frame.
            angles: float64 (n,), directions [rad], world frame.
            max_range: [m]; a ray that meets nothing within it returns ``inf``.

        Returns:
            float64 (n,) ranges [m].
        """
        s = self.spec
        t = _kernels.cast_rays(self.blocked, self.clear, (sx - s.origin_x) / s.resolution,
                               (sy - s.origin_y) / s.resolution,
                               np.ascontiguousarray(angles, dtype=np.float64),
                               max_range / s.resolution)
        return t * s.resolution


def cast_rays(blocked: np.ndarray, spec: GridSpec, sx: float, sy: float, angles: np.ndarray,
              max_range: float) -> np.ndarray:
    """One-off :meth:`RayCaster.cast` (builds the distance field each call)."""
    return RayCaster(blocked, spec).cast(sx, sy, angles, max_range)


def cast_discs(sx: float, sy: float, angles: np.ndarray, discs: np.ndarray) -> np.ndarray:
    """Range [m] of each beam from ``(sx, sy)`` to the nearest of ``discs``, analytically.

    A beam ``s + t d`` (``|d| = 1``) meets a disc of centre ``c`` and radius ``r`` where
    ``t^2 + 2 t (d . f) + |f|^2 - r^2 = 0`` with ``f = s - c``; the range is the smaller root if it
    is >= 0. A disc that holds the origin is not seen (a robot does not see itself).

    Args:
        sx, sy: ray origin [m].
        angles: float64 (n,) directions [rad], world frame.
        discs: float64 (k, 3) rows ``(x, y, radius)`` [m]; k may be 0.

    Returns:
        float64 (n,) ranges [m], ``inf`` where a beam meets no disc.
    """
    out = np.full(len(angles), np.inf)
    if len(discs) == 0:
        return out
    dx, dy = np.cos(angles)[:, None], np.sin(angles)[:, None]  # (n, 1)
    fx, fy = sx - discs[None, :, 0], sy - discs[None, :, 1]  # (1, k)
    b = dx * fx + dy * fy  # (n, k): d . f
    c = fx * fx + fy * fy - discs[None, :, 2] ** 2  # (1, k): > 0 when the origin is outside
    disc = b * b - c
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    hit = (disc >= 0.0) & (t >= 0.0) & (c > 0.0)
    return np.min(np.where(hit, t, np.inf), axis=1, initial=np.inf)


def min_disc_ranges(ranges: np.ndarray, dx: np.ndarray, dy: np.ndarray, sx: float, sy: float,
                    discs: np.ndarray) -> None:
    """``ranges`` (float64 (n,), [m]) lowered in place to :func:`cast_discs`'s ranges for beams
    of unit directions ``(dx, dy)`` (float64 (n,) each, ``np.cos`` / ``np.sin`` of the angles):
    the same floats, compiled, without the (n, k) temporaries."""
    _kernels.min_disc_ranges(ranges, np.ascontiguousarray(dx, dtype=np.float64),
                             np.ascontiguousarray(dy, dtype=np.float64), sx, sy, discs)


def beam_angles(n_beams: int, fov_rad: float) -> np.ndarray:
    """Beam angles [rad] relative to the heading: ``n_beams`` evenly over ``[-fov/2, +fov/2]``.

    Like Gazebo's ray sensor, the first and last beams lie on the edges of the field of view.
    """
    if n_beams == 1:
        return np.zeros(1)
    return np.linspace(-fov_rad / 2.0, fov_rad / 2.0, n_beams)
