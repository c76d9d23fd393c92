"""Per-robot occupancy mapping: log-odds integration of scans, and the published map.

Each robot integrates its own scans into a float32 log-odds grid (exact poses: the robot's map is
held in the world grid, as the known start transforms allow). Like gmapping, every cell a beam
passes through before its end point counts as a *miss*, the end point's cell as a *hit*, with
gmapping's range rules (openslam_gmapping ``ScanMatcher::registerScan``, slam_gmapping
``laserCallback``): a reading below the laser's ``range_min`` or with no return counts as the
laser's ``range_max`` (Gazebo's ray sensor reports a ray that hits nothing at its full length);
readings beyond ``max_range`` (maxRange) are skipped; readings beyond ``used_range`` (maxUrange)
are cut to it and only free the cells along them; only readings short of ``used_range`` mark a
hit. The default weights make a cell occupied when hits / visits > 0.25, gmapping's
``occ_thresh``. One departure from gmapping, ``hit_extension``: a cell boundary that the beam
crosses within 2 sigma of the range noise beyond the measured range takes the hit, otherwise half
of the beams that hit a wall face mark the free cell in front of it occupied and every wall grows
a cell toward the robot. A beam that measured its range exactly (no noise) never marks the cell
it hit free. What the robot *publishes* is a thresholded int8 snapshot (-1 unknown, 0 free, 100
occupied), refreshed every ``map_update_interval``. The compiled kernel is in ``_kernels.pyx``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mrexplore import _kernels
from mrexplore.config import MappingConfig
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec


def gmapping_readings(ranges: np.ndarray, config: MappingConfig,
                      sensor_max: float = math.inf) -> tuple[np.ndarray, np.ndarray]:
    """gmapping's range rules: the integrated length of each beam [m] (``inf``: skipped) and
    whether it marks a hit.

    Args:
        ranges: float64 (n,), the scan's ranges [m]; ``inf`` for no return or below range_min.
        config: ``max_range`` (maxRange) and ``used_range`` (maxUrange) [m].
        sensor_max: the laser's range_max [m], what it reports for ``inf``.

    Examples:
        >>> from mrexplore.config import MappingConfig
        >>> c = MappingConfig(max_range=4.0, used_range=3.0)
        >>> gmapping_readings(np.array([1.0, 3.5, 5.0, np.inf]), c, sensor_max=3.9)
        (array([1., 3., inf, 3.]), array([ True, False, False, False]))
    """
    reported = np.where(np.isinf(ranges), sensor_max, ranges)
    skipped = ~(reported <= config.max_range) | (reported == 0.0)
    length = np.where(skipped, np.inf, np.minimum(reported, config.used_range))
    return length, ~skipped & (reported < config.used_range)


def integrate_scan(logodds: np.ndarray, spec: GridSpec, sx: float, sy: float,
                   angles: np.ndarray, ranges: np.ndarray, config: MappingConfig,
                   sensor_max: float = math.inf) -> None:
    """Add one scan to a log-odds grid, in place.

    Args:
        logodds: float32 (rows, cols), updated in place; ``nan`` marks cells never observed.
        spec: grid geometry.
        sx, sy: sensor position [m].
        angles: float64 (n,), beam directions [rad], world frame.
        ranges: float64 (n,), measured ranges [m]; ``inf`` for no return (or below range_min).
        config: gmapping's ranges (:func:`gmapping_readings`), the weights and
            ``hit_extension`` [m]: the hit goes to the first cell the beam enters within
            ``[range, range + hit_extension]``, else to the end point's cell, so range noise does
            not put hits in the free cell before a wall.
        sensor_max: the laser's range_max [m] (what it reports for no return).
    """
    length, marks = gmapping_readings(ranges, config, sensor_max)
    _kernels.integrate_scan(logodds, (sx - spec.origin_x) / spec.resolution,
                            (sy - spec.origin_y) / spec.resolution,
                            np.ascontiguousarray(angles, dtype=np.float64),
                            length / spec.resolution, marks.view(np.uint8),
                            config.hit_extension / spec.resolution,
                            config.l_hit, config.l_miss, config.l_clamp)


def threshold_map(logodds: np.ndarray) -> np.ndarray:
    """The published int8 map: unknown where never observed (nan), occupied where log-odds > 0."""
    out = np.where(logodds > 0.0, OCCUPIED, FREE).astype(np.int8)
    out[np.isnan(logodds)] = UNKNOWN
    return out


@dataclass
class RobotMap:
    """One robot's belief: log-odds (``nan`` = never observed) and the last published map."""

    spec: GridSpec
    logodds: np.ndarray
    published: np.ndarray

    @classmethod
    def empty(cls, spec: GridSpec) -> RobotMap:
        return cls(
            spec=spec,
            logodds=np.full(spec.shape, np.nan, dtype=np.float32),
            published=np.full(spec.shape, UNKNOWN, dtype=np.int8),
        )

    def integrate(self, sx: float, sy: float, angles: np.ndarray, ranges: np.ndarray,
                  config: MappingConfig, sensor_max: float = math.inf) -> None:
        integrate_scan(self.logodds, self.spec, sx, sy, angles, ranges, config, sensor_max)

    def publish(self) -> np.ndarray:
        """Refresh and return the published map (a new read-only array each time)."""
        published = threshold_map(self.logodds)
        published.flags.writeable = False
        self.published = published
        return published
