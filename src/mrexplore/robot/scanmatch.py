"""Scan-to-map correction: a correlative scan matcher over the robot's own map.

The role gmapping's scan matcher plays (openslam_gmapping ``ScanMatcher::optimize``,
scanmatcher.cpp): starting from the odometry pose, hill-climb the match score by moving the pose
``lstep`` forward / back / left / right and turning it by ``astep`` either way, take the best move
while one improves the score, else halve both steps, until ``iterations`` halvings found nothing
better. The score is correlative (Olson 2009, "Real-time correlative scan matching"): the sum over
the scan's end points of a likelihood field, ``exp(-d^2 / (2 sigma^2))`` with ``d`` the distance
[m] from the end point to the nearest occupied cell of the robot's map, read bilinearly.
Departures from gmapping: one pose estimate instead of 30 particles, the likelihood field instead
of gmapping's kernel search around each end point, and every ``beam_skip``-th beam.
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore.grid import GridSpec, Pose

# the six moves of ScanMatcher::optimize, (dx [lstep], dy [lstep], dyaw [astep])
_MOVES = np.array([(1, 0, 0), (-1, 0, 0), (0, -1, 0), (0, 1, 0), (0, 0, 1), (0, 0, -1)], dtype=float)


def likelihood_field(logodds: np.ndarray, resolution: float, sigma: float) -> np.ndarray:
    """float32 of ``logodds.shape``: ``exp(-d^2 / (2 sigma^2))``, ``d`` [m] the distance from a
    cell centre to the nearest occupied cell's centre (log-odds > 0); all zeros for a map with no
    wall. A beam ends on a wall's face, half a cell before the peak: with the forward-only laser
    a single match is pulled up to about a cell ahead (measured: 0.09-0.13 m on office from a
    0.1 m guess); in the loop, where each match starts from the last one, the error stays
    bounded (docs/conditions.md). A field peaked at the faces was tried and drifted more in the
    loop (0.61 m in 90 s on office against 0.51 m uncorrected)."""
    occupied = logodds > 0.0
    if not occupied.any():
        return np.zeros(logodds.shape, dtype=np.float32)
    from scipy import ndimage  # here: importing it costs every run 0.2 s, drift or not

    d = ndimage.distance_transform_edt(~occupied) * resolution
    return np.exp(-(d * d) / (2.0 * sigma * sigma)).astype(np.float32)


def scores(field: np.ndarray, spec: GridSpec, poses: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The match score of each pose: the field summed over the points placed by that pose.

    Args:
        field: float32 (rows, cols) on ``spec``.
        poses: float64 (k, 3) candidate poses (x [m], y [m], yaw [rad]) in the map frame.
        points: float64 (n, 2) end points [m] in the robot frame.

    Returns:
        float64 (k,); points off the field score 0.
    """
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    x = poses[:, 0:1] + c * points[:, 0] - s * points[:, 1]
    y = poses[:, 1:2] + s * points[:, 0] + c * points[:, 1]
    # bilinear between cell centres
    u = (x - spec.origin_x) / spec.resolution - 0.5
    v = (y - spec.origin_y) / spec.resolution - 0.5
    c0, r0 = np.floor(u).astype(np.int64), np.floor(v).astype(np.int64)
    fu, fv = u - c0, v - r0
    inside = (c0 >= 0) & (r0 >= 0) & (c0 < spec.cols - 1) & (r0 < spec.rows - 1)
    c0, r0 = np.where(inside, c0, 0), np.where(inside, r0, 0)
    value = (field[r0, c0] * (1 - fu) * (1 - fv) + field[r0, c0 + 1] * fu * (1 - fv)
             + field[r0 + 1, c0] * (1 - fu) * fv + field[r0 + 1, c0 + 1] * fu * fv)
    return np.where(inside, value, 0.0).sum(axis=1)


def match(field: np.ndarray, spec: GridSpec, guess: Pose, points: np.ndarray, lstep: float,
          astep: float, iterations: int) -> tuple[Pose, float, float]:
    """Hill-climb from ``guess`` as ``ScanMatcher::optimize``.

    Returns:
        ``(pose, score, guess_score)``: the best pose found, its score and the score of ``guess``.
    """
    current = np.array([guess.x, guess.y, guess.yaw], dtype=float)
    start = best = float(scores(field, spec, current[None, :], points)[0])
    if points.size == 0 or start == 0.0 and not field.any():
        return guess, start, start
    steps = np.array([lstep, lstep, astep])
    refinement = 0
    while True:
        candidates = current + _MOVES * steps
        values = scores(field, spec, candidates, points)
        k = int(np.argmax(values))
        if values[k] > best:
            best, current = float(values[k]), candidates[k]
            continue
        refinement += 1
        if refinement >= iterations:
            break
        steps = steps * 0.5
    pose = Pose(float(current[0]), float(current[1]), math.remainder(float(current[2]), math.tau))
    return pose, best, start
