"""Unicycle motion under velocity and acceleration limits, and disc collision tests.

A robot is a disc. A move is accepted only if the disc at the new pose overlaps no blocked truth cell
and no other robot's disc; otherwise the robot stays where it is (the runner stops it).
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore.config import RobotConfig
from mrexplore.grid import GridSpec, Pose


def limit_velocity(v: float, w: float, v_cmd: float, w_cmd: float, robot: RobotConfig,
                   dt: float) -> tuple[float, float]:
    """Velocities after one step of ``dt`` [s] toward the command, within the robot's limits.

    The change of each velocity is bounded by its acceleration limit times ``dt``; the result is
    bounded by ``v_max`` [m/s] and ``w_max`` [rad/s].
    """
    dv = robot.acc_lin * dt
    dw = robot.acc_ang * dt
    v_new = min(max(v_cmd, v - dv), v + dv)
    w_new = min(max(w_cmd, w - dw), w + dw)
    v_new = min(max(v_new, -robot.v_max), robot.v_max)
    w_new = min(max(w_new, -robot.w_max), robot.w_max)
    return v_new, w_new


def integrate(pose: Pose, v: float, w: float, dt: float) -> Pose:
    """Exact unicycle motion for ``dt`` [s] at constant ``v`` [m/s] and ``w`` [rad/s]."""
    yaw = pose.yaw
    if abs(w) < 1e-9:
        x = pose.x + v * dt * math.cos(yaw)
        y = pose.y + v * dt * math.sin(yaw)
    else:
        x = pose.x + v / w * (math.sin(yaw + w * dt) - math.sin(yaw))
        y = pose.y - v / w * (math.cos(yaw + w * dt) - math.cos(yaw))
    new_yaw = math.atan2(math.sin(yaw + w * dt), math.cos(yaw + w * dt))
    return Pose(x, y, new_yaw)


def disc_hits_cells(blocked: np.ndarray, spec: GridSpec, x: float, y: float, radius: float) -> bool:
    """True if the disc overlaps a blocked cell or leaves the grid.

    A disc overlaps a cell when the distance from its centre to the cell's square is below the
    radius (touching is allowed).
    """
    res = spec.resolution
    x0, x1, y0, y1 = spec.bounds
    if x - radius < x0 or x + radius > x1 or y - radius < y0 or y + radius > y1:
        return True
    c_lo = int(math.floor((x - radius - spec.origin_x) / res))
    c_hi = int(math.floor((x + radius - spec.origin_x) / res))
    r_lo = int(math.floor((y - radius - spec.origin_y) / res))
    r_hi = int(math.floor((y + radius - spec.origin_y) / res))
    c_lo, r_lo = max(c_lo, 0), max(r_lo, 0)
    window = blocked[r_lo:r_hi + 1, c_lo:c_hi + 1]
    if not window.any():
        return False
    rows, cols = np.nonzero(window)
    left = spec.origin_x + (cols + c_lo) * res
    bottom = spec.origin_y + (rows + r_lo) * res
    dx = np.maximum(np.maximum(left - x, 0.0), x - (left + res))
    dy = np.maximum(np.maximum(bottom - y, 0.0), y - (bottom + res))
    return bool(np.any(dx * dx + dy * dy < radius * radius))


def discs_overlap(x: float, y: float, others: list[tuple[float, float]], radius: float) -> bool:
    """True if a disc at ``(x, y)`` overlaps any disc of the same radius centred in ``others``."""
    limit = (2.0 * radius) ** 2
    return any((x - ox) ** 2 + (y - oy) ** 2 < limit for ox, oy in others)
