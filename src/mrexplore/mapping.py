"""Per-robot occupancy mapping: log-odds integration of scans, and the published map.

Each robot integrates its own scans into a float32 log-odds grid (exact poses: the robot's map is
held in the world grid, as the known start transforms allow). Like gmapping, every cell a beam passes
through before its end point counts as a *miss*, the end point's cell as a *hit*; beams longer than
the usable range are skipped. The default weights make a cell occupied when hits / visits > 0.25,
gmapping's ``occ_thresh``. What the robot *publishes* is a thresholded int8 snapshot
(-1 unknown, 0 free, 100 occupied), refreshed every ``map_update_interval``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec
from mrexplore.raycast import traverse


@numba.njit(cache=True)
def integrate_scan(logodds, observed, origin_x, origin_y, resolution, sx, sy, angles, ranges,
                   used_range, l_hit, l_miss, l_clamp):
    """Add one scan to a log-odds grid, in place.

    Args:
        logodds: float32 (rows, cols), updated in place.
        observed: bool (rows, cols), set True for every cell a beam touched.
        origin_x, origin_y, resolution: grid geometry [m].
        sx, sy: sensor position [m].
        angles: float64 (n,), beam directions [rad], world frame.
        ranges: float64 (n,), measured ranges [m]; ``inf`` (no return) and ranges beyond
            ``used_range`` are skipped, as gmapping does with maxRange = maxUrange.
        used_range: [m].
        l_hit, l_miss, l_clamp: log-odds increment at the end point, decrement along the beam,
            and the clamp bound.
    """
    rows, cols = logodds.shape
    px = (sx - origin_x) / resolution
    py = (sy - origin_y) / resolution
    capacity = int(2.0 * (used_range / resolution) + 4)
    cell_rows = np.empty(capacity, dtype=np.int64)
    cell_cols = np.empty(capacity, dtype=np.int64)
    for i in range(angles.shape[0]):
        r = ranges[i]
        if not (r <= used_range):  # also skips inf and nan
            continue
        ex = px + math.cos(angles[i]) * r / resolution
        ey = py + math.sin(angles[i]) * r / resolution
        n = traverse(px, py, ex, ey, rows, cols, cell_rows, cell_cols)
        if n == 0:
            continue
        end_inside = cell_rows[n - 1] == int(math.floor(ey)) and cell_cols[n - 1] == int(
            math.floor(ex))
        last_miss = n - 1 if end_inside else n
        for k in range(last_miss):
            a = cell_rows[k]
            b = cell_cols[k]
            value = logodds[a, b] - l_miss
            logodds[a, b] = value if value > -l_clamp else -l_clamp
            observed[a, b] = True
        if end_inside:
            a = cell_rows[n - 1]
            b = cell_cols[n - 1]
            value = logodds[a, b] + l_hit
            logodds[a, b] = value if value < l_clamp else l_clamp
            observed[a, b] = True


def threshold_map(logodds: np.ndarray, observed: np.ndarray) -> np.ndarray:
    """The published int8 map: unknown where never observed, occupied where log-odds > 0."""
    out = np.full(logodds.shape, UNKNOWN, dtype=np.int8)
    out[observed] = FREE
    out[observed & (logodds > 0.0)] = OCCUPIED
    return out


@dataclass
class RobotMap:
    """One robot's belief: log-odds, the observed mask, and the last published map."""

    spec: GridSpec
    logodds: np.ndarray
    observed: np.ndarray
    published: np.ndarray

    @classmethod
    def empty(cls, spec: GridSpec) -> RobotMap:
        return cls(
            spec=spec,
            logodds=np.zeros(spec.shape, dtype=np.float32),
            observed=np.zeros(spec.shape, dtype=bool),
            published=np.full(spec.shape, UNKNOWN, dtype=np.int8),
        )

    def integrate(self, sx: float, sy: float, angles: np.ndarray, ranges: np.ndarray,
                  used_range: float, l_hit: float, l_miss: float, l_clamp: float) -> None:
        s = self.spec
        integrate_scan(self.logodds, self.observed, s.origin_x, s.origin_y, s.resolution,
                       sx, sy, angles, ranges, used_range, l_hit, l_miss, l_clamp)

    def publish(self) -> np.ndarray:
        """Refresh and return the published map (a new read-only array each time)."""
        published = threshold_map(self.logodds, self.observed)
        published.flags.writeable = False
        self.published = published
        return published
