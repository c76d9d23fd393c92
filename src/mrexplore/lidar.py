"""The planar lidar: exact ray casting on the ground truth plus Gaussian range noise.

Only the simulator calls this module (it reads the truth); mapping receives the resulting scan.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from mrexplore.config import LidarConfig
from mrexplore.grid import Pose
from mrexplore.raycast import RayCaster, beam_angles


class Scan(NamedTuple):
    """One scan: sensor position [m], beam angles [rad] (world frame) and ranges [m] (inf: none)."""

    x: float
    y: float
    angles: np.ndarray
    ranges: np.ndarray


class Lidar:
    """A lidar of ``config`` mounted ``config.offset_x`` ahead of the robot centre."""

    def __init__(self, config: LidarConfig):
        self.config = config
        self.relative_angles = beam_angles(config.beams, math.radians(config.fov_deg))

    def scan(self, caster: RayCaster, pose: Pose, rng: np.random.Generator) -> Scan:
        """Scan the truth held by ``caster`` from ``pose``.

        Noise is added to every return; returns outside ``[range_min, range_max]`` become ``inf``.
        """
        c = self.config
        sx = pose.x + c.offset_x * math.cos(pose.yaw)
        sy = pose.y + c.offset_x * math.sin(pose.yaw)
        angles = self.relative_angles + pose.yaw
        ranges = caster.cast(sx, sy, angles, c.range_max)
        if c.noise_sigma > 0.0:
            ranges = ranges + rng.normal(0.0, c.noise_sigma, size=ranges.shape)
        ranges[(ranges < c.range_min) | (ranges > c.range_max)] = np.inf
        return Scan(sx, sy, angles, ranges)
