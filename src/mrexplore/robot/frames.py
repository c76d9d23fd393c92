"""Planar rigid transforms as :class:`~mrexplore.grid.Pose` values: compose, invert, relate.

A pose ``T = (x, y, yaw)`` read as a transform maps a point ``p`` of its own frame to
``R(yaw) p + (x, y)`` in the parent frame. ``compose(a, b)`` is ``a ⊕ b`` (first ``b``, then
``a``: the pose ``b`` given in frame ``a``, expressed in ``a``'s parent), ``between(a, b)`` is
``a^-1 ⊕ b`` (``b`` seen from ``a``; openslam_gmapping's ``absoluteDifference(b, a)``).

Examples:
    >>> from mrexplore.grid import Pose
    >>> a, b = Pose(1.0, 2.0, 0.5), Pose(-3.0, 0.5, -1.0)
    >>> c = compose(a, between(a, b))
    >>> round(c.x, 12), round(c.y, 12), round(c.yaw, 12)
    (-3.0, 0.5, -1.0)
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore.grid import Pose

IDENTITY = Pose(0.0, 0.0, 0.0)


def wrap(angle: float) -> float:
    """``angle`` [rad] in [-pi, pi)."""
    return (angle + math.pi) % math.tau - math.pi


def compose(a: Pose, b: Pose) -> Pose:
    """``a ⊕ b``."""
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return Pose(a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrap(a.yaw + b.yaw))


def inverse(a: Pose) -> Pose:
    """``a^-1``, so that ``compose(a, inverse(a))`` is the identity."""
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return Pose(-c * a.x - s * a.y, s * a.x - c * a.y, wrap(-a.yaw))


def between(a: Pose, b: Pose) -> Pose:
    """``a^-1 ⊕ b``: ``b`` in the frame of ``a``."""
    return compose(inverse(a), b)


def apply(t: Pose, x, y) -> tuple[np.ndarray, np.ndarray]:
    """Points ``(x, y)`` [m] of ``t``'s frame in its parent frame (arrays or scalars)."""
    c, s = math.cos(t.yaw), math.sin(t.yaw)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return t.x + c * x - s * y, t.y + s * x + c * y


def error(estimate: Pose, truth: Pose) -> tuple[float, float]:
    """Translation [m] and absolute heading [rad] error of ``estimate`` against ``truth``."""
    return math.hypot(estimate.x - truth.x, estimate.y - truth.y), abs(wrap(estimate.yaw - truth.yaw))
