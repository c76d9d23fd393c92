"""Per-robot occupancy mapping: log-odds integration of scans, and the published map.

Each robot integrates its own scans into a float32 log-odds grid (exact poses: the robot's map is
held in the world grid, as the known start transforms allow). Like gmapping, every cell a beam passes
through before its end point counts as a *miss*, the end point's cell as a *hit*; beams longer than
the usable range are skipped. The default weights make a cell occupied when hits / visits > 0.25,
gmapping's ``occ_thresh``. One departure from gmapping, ``hit_extension``: a cell boundary that
the beam crosses within 2 sigma of the range noise beyond the measured range takes the hit,
otherwise half of the beams that hit a wall face mark the free cell in front of it occupied and
every wall grows a cell toward the robot. A beam that measured its range exactly (no noise) never
marks the cell it hit free.
What the robot *publishes* is a thresholded int8 snapshot (-1 unknown, 0 free, 100 occupied),
refreshed every ``map_update_interval``. The compiled kernel is in ``_kernels.pyx``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mrexplore import _kernels
from mrexplore.config import MappingConfig
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec


def integrate_scan(logodds: np.ndarray, spec: GridSpec, sx: float, sy: float,
                   angles: np.ndarray, ranges: np.ndarray, config: MappingConfig) -> None:
    """Add one scan to a log-odds grid, in place.

    Args:
        logodds: float32 (rows, cols), updated in place; ``nan`` marks cells never observed.
        spec: grid geometry.
        sx, sy: sensor position [m].
        angles: float64 (n,), beam directions [rad], world frame.
        ranges: float64 (n,), measured ranges [m]; ``inf`` (no return) and ranges beyond
            ``config.used_range`` are skipped, as gmapping does with maxRange = maxUrange.
        config: the weights and ``hit_extension`` [m]: the hit goes to the first cell the beam
            enters within ``[range, range + hit_extension]``, else to the end point's cell, so
            range noise does not put hits in the free cell before a wall.
    """
    cells = np.where(ranges <= config.used_range, ranges / spec.resolution, np.inf)
    _kernels.integrate_scan(logodds, (sx - spec.origin_x) / spec.resolution,
                            (sy - spec.origin_y) / spec.resolution,
                            np.ascontiguousarray(angles, dtype=np.float64), cells,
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
                  config: MappingConfig) -> None:
        integrate_scan(self.logodds, self.spec, sx, sy, angles, ranges, config)

    def publish(self) -> np.ndarray:
        """Refresh and return the published map (a new read-only array each time)."""
        published = threshold_map(self.logodds)
        published.flags.writeable = False
        self.published = published
        return published
