"""The planar lidar: exact ray casting on the ground truth plus Gaussian range noise.

Only the simulator calls this module (it reads the truth); mapping receives the resulting scan.
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore.config import LidarConfig
from mrexplore.grid import Pose
from mrexplore.sim.raycast import RayCaster, beam_angles, min_disc_ranges
from mrexplore.sim.scan import Scan


class Lidar:
    """A lidar of ``config`` mounted ``config.offset_x`` ahead of the robot centre, scanning the
    truth held by ``caster`` (a :class:`~mrexplore.sim.sensors.Sensor`)."""

    def __init__(self, config: LidarConfig, caster: RayCaster):
        self.config = config
        self.caster = caster
        self.relative_angles = beam_angles(config.beams, math.radians(config.fov_deg))

    def scan(self, pose: Pose, rng: np.random.Generator, discs: np.ndarray | None = None) -> Scan:
        """Scan the truth from ``pose``, seeing the teammates' discs too (as Gazebo's laser does);
        :meth:`scan_with_directions` without the directions."""
        return self.scan_with_directions(pose, rng, discs)[0]

    def scan_with_directions(self, pose: Pose, rng: np.random.Generator,
                             discs: np.ndarray | None = None
                             ) -> tuple[Scan, tuple[np.ndarray, np.ndarray]]:
        """The scan from ``pose`` and its beams' directions ``(np.cos(angles), np.sin(angles))``
        (which the discs' ranges need, and the simulator reuses for the end points).

        Args:
            pose: the robot's true pose.
            rng: the robot's noise generator.
            discs: float64 (k, 3) other robots ``(x, y, radius)`` [m], or None.

        Noise is added to every return; returns outside ``[range_min, range_max]`` become ``inf``.
        """
        c = self.config
        sx = pose.x + c.offset_x * math.cos(pose.yaw)
        sy = pose.y + c.offset_x * math.sin(pose.yaw)
        angles = self.relative_angles + pose.yaw
        ranges = self.caster.cast(sx, sy, angles, c.range_max)
        dx, dy = np.cos(angles), np.sin(angles)
        if discs is not None and len(discs):
            # cast_discs' arithmetic, compiled and folded into the ranges in place
            min_disc_ranges(ranges, dx, dy, sx, sy, np.ascontiguousarray(discs, dtype=np.float64))
        if c.noise_sigma > 0.0:
            ranges = ranges + rng.normal(0.0, c.noise_sigma, size=ranges.shape)
        ranges[(ranges < c.range_min) | (ranges > c.range_max)] = np.inf
        return Scan(sx, sy, angles, ranges), (dx, dy)
