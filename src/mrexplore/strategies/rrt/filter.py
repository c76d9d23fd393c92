"""The filter node of rrt_exploration (``filter.py``): mean-shift clustering and validity tests.

Each cycle clusters the stored points plus the newly detected ones with a flat-kernel mean shift
(scikit-learn ``MeanShift(bandwidth=0.3)`` with its defaults), **replaces the store by the cluster
centres**, and only then drops invalid centres from the *published* list, so invalid centres stay
in the store for good (``keep_invalid_in_store``). A centre is invalid when any robot's global
costmap there is above ``costmap_clearing_threshold``, or when the unknown area within half the
info radius on the merged map is below 0.2 m^2.

The costmap is not simulated: its test is replaced by the distance from the centre's cell to the
nearest occupied cell of each robot's published map, against the distance at which costmap_2d's
inflation cost crosses the threshold (reference notes, sections 1.6 and 6.1). The distance is
tested only at the centres (a window of cell offsets), which gives the distance transform's answer
without computing it over the whole map.
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore import _rrt_filter
from mrexplore.grid import GridSpec
from mrexplore.strategies.rrt.assign import information_gain

BANDWIDTH = 0.3  # [m] MeanShift(bandwidth=0.3), hard-coded in filter.py
MAX_ITER = 300  # scikit-learn default
STOP_FRACTION = 1e-3  # sklearn: a seed has converged when it moves less than 1e-3 * bandwidth
MIN_GAIN = 0.2  # [m^2] filter.py: informationGain(map, c, 0.5 * info_radius) < 0.2 -> invalid


def mean_shift(points, bandwidth: float = BANDWIDTH, max_iter: int = MAX_ITER):
    """Flat-kernel mean shift with every point as a seed (sklearn ``MeanShift`` semantics).

    1. every seed climbs: ``mean <- average of the points within bandwidth`` until it moves less
       than ``1e-3 * bandwidth`` or after ``max_iter`` iterations;
    2. centres are ranked by ``(number of points, centre)`` descending;
    3. walking that ranking, each kept centre suppresses the later ones within ``bandwidth``.

    "Within" is ``dx^2 + dy^2 <= bandwidth^2``. Radius queries use a bucket grid of side
    ``bandwidth`` (compiled ahead of time: :mod:`mrexplore._rrt_filter`), which returns the same
    neighbour sets as a KD-tree query at a fraction of the cost; an isolated seed costs one query.

    Args:
        points: (M, 2) points [m], M >= 1.
        bandwidth: kernel radius [m].
        max_iter: iteration cap per seed.

    Returns:
        ``(centres, intensities)``: (k, 2) float64 centres [m] strongest first, (k,) int64 counts.
    """
    X = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 2))
    return _rrt_filter.mean_shift(X, float(bandwidth), int(max_iter), STOP_FRACTION * bandwidth)


# costmap_common_params.yaml (mrs_env_simulator): the Kobuki octagon, circumradius 0.18 m [m]
FOOTPRINT = ((-0.127, -0.127), (-0.18, 0.0), (-0.127, 0.127), (0.0, 0.18),
             (0.127, 0.127), (0.18, 0.0), (0.127, -0.127), (0.0, -0.18))
FOOTPRINT_RADIUS = 0.18  # [m] the octagon's circumradius, scaled to ``robot.radius``


def padded_inscribed_radius(footprint, padding: float) -> float:
    """Inscribed radius [m] of a footprint polygon after costmap_2d's ``padFootprint``.

    ``padFootprint`` (footprint.cpp:138-147) moves every non-zero coordinate ``padding`` further
    from zero; ``calculateMinAndMaxDistances`` (footprint.cpp:41-67) then takes the smallest
    distance from the centre to a vertex or an edge. For the thesis' octagon and
    ``footprint_padding`` 0.01 (navigation.launch:57) that is 0.1772 m (0.1661 m unpadded), less
    than robot radius + padding (0.19 m) because the octagon's edges lie inside its circle.

    Examples:
        >>> round(padded_inscribed_radius(FOOTPRINT, 0.01), 4)
        0.1772
    """
    pts = [(x + math.copysign(padding, x) * (x != 0), y + math.copysign(padding, y) * (y != 0))
           for x, y in footprint]
    best = math.inf
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1], strict=True):
        dx, dy = x1 - x0, y1 - y0
        u = min(max(-(x0 * dx + y0 * dy) / (dx * dx + dy * dy), 0.0), 1.0)
        best = min(best, math.hypot(x0, y0), math.hypot(x0 + u * dx, y0 + u * dy))
    return best


def costmap_margin(threshold: float, inscribed_radius: float, cost_scaling_factor: float = 10.0,
                   inflation_radius: float = 0.55) -> float:
    """Distance to an obstacle [m] up to which a costmap cell reads ``> threshold``.

    costmap_2d publishes raw cost ``c`` as ``1 + 97 * (c - 1) // 251`` (253 -> 99, 254 -> 100;
    costmap_2d_publisher.cpp:61-71), and inflates with ``c = 252 * exp(-factor * (d -
    r_inscribed))`` up to ``inflation_radius`` (inflation_layer.h:104-119). Threshold 70 needs
    ``c >= 183``, i.e. ``d <= r_inscribed + ln(252 / 183) / 10 = r_inscribed + 0.032``; with the
    thesis' padded octagon (``r_inscribed`` 0.1772 m, :func:`padded_inscribed_radius`) the
    cut-off is 0.1772 + 0.0320 = 0.2092 m. Threshold 50 gives ``r_inscribed + 0.065``.

    Returns:
        the margin [m]; ``-inf`` when no cost exceeds the threshold, 0 for lethal cells only.
    """
    table = [1 + (97 * (c - 1)) // 251 for c in range(1, 253)]
    raw = next((c for c, v in zip(range(1, 253), table, strict=True) if v > threshold), None)
    if raw is None:
        if threshold < 99:
            return inscribed_radius
        return 0.0 if threshold < 100 else -math.inf
    delta = math.log(252.0 / raw) / cost_scaling_factor
    return min(inscribed_radius + delta, inflation_radius)


def disc_offsets(resolution: float, margin: float) -> np.ndarray:
    """(k, 2) int64 cell offsets ``(drow, dcol)`` whose centre distance is ``<= margin`` [m]."""
    if margin < 0:
        return np.zeros((0, 2), dtype=np.int64)
    half = int(margin / resolution) + 1
    di, dj = np.mgrid[-half : half + 1, -half : half + 1]
    inside = np.sqrt((di * resolution) ** 2 + (dj * resolution) ** 2) <= margin
    return np.column_stack([di[inside], dj[inside]]).astype(np.int64)


def near_obstacle(grid: np.ndarray, spec: GridSpec, points, offsets: np.ndarray) -> np.ndarray:
    """The costmap test of one robot: is an occupied cell within the margin of each point?

    Equivalent to ``distance_transform_edt(grid != 100) * res <= margin`` at each point's cell
    (cell centre to cell centre), looked up only where needed; outside the grid is True.

    Args:
        grid: (rows, cols) int8 robot map.
        spec: geometry of ``grid``.
        points: (k, 2) points [m].
        offsets: (m, 2) cell offsets of the margin disc (:func:`disc_offsets`).

    Returns:
        (k,) bool, True where the costmap would read above the threshold.
    """
    pts = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 2))
    return _rrt_filter.near_obstacle(np.ascontiguousarray(grid, dtype=np.int8), spec.origin_x,
                                     spec.origin_y, spec.resolution, pts,
                                     np.ascontiguousarray(offsets, dtype=np.int64))


class FrontierFilter:
    """The filter's state: the point store, the per-robot "costmaps" and the published list.

    Args:
        n_robots: team size.
        info_radius: [m]; the information test uses half of it.
        margin: [m] costmap-test distance (see :func:`costmap_margin`).
        keep_invalid_in_store: faithful True; False also prunes the store.
        float32_resolution: keep the ROS float32 window quirk in the information test.
    """

    def __init__(self, n_robots: int, info_radius: float, margin: float,
                 keep_invalid_in_store: bool = True, float32_resolution: bool = True) -> None:
        self.info_radius = info_radius
        self.margin = margin
        self.keep_invalid_in_store = keep_invalid_in_store
        self.float32_resolution = float32_resolution
        self.store = np.zeros((0, 2))
        self.published = np.zeros((0, 2))
        self.clusterings = 0
        self.n_centres = 0  # mean-shift centres of the last cycle, before any deletion
        self._pending: list[np.ndarray] = []
        self._offsets: dict[float, np.ndarray] = {}
        self._valid = np.zeros(0, dtype=bool)  # validity of the store at map stamp _stamp
        self._stamp: int | None = None

    def add(self, points: np.ndarray) -> None:
        """Queue detected points (k, 2) [m] for the next cycle."""
        if len(points):
            self._pending.append(np.asarray(points, dtype=float).reshape(-1, 2))

    def cycle(self, merged: np.ndarray, robot_maps, spec: GridSpec,
              map_stamp: int | None = None) -> np.ndarray:
        """One filter loop; returns the published centres (k, 2) [m].

        Args:
            merged: (rows, cols) int8 merged map (information test).
            robot_maps: each robot's published (rows, cols) int8 map (costmap test).
            spec: geometry of the maps.
            map_stamp: grows whenever a map changes; with no new point and the same stamp the
                validity of the store cannot change and is reused (None: always recompute).
        """
        order = self._cluster()
        self.n_centres = len(self.store)
        if order is not None and map_stamp is not None and map_stamp == self._stamp:
            valid = self._valid[order]
        else:
            valid = self.valid(self.store, merged, robot_maps, spec)
        self.published = self.store[valid]
        if not self.keep_invalid_in_store:
            self.store, valid = self.published, valid[valid]
        self._valid, self._stamp = valid, map_stamp
        return self.published

    def valid(self, centres: np.ndarray, merged: np.ndarray, robot_maps,
              spec: GridSpec) -> np.ndarray:
        """(k,) bool: passes the costmap test for every robot and the information test."""
        if len(centres) == 0:
            return np.zeros(0, dtype=bool)
        offsets = self._offsets.get(spec.resolution)
        if offsets is None:
            offsets = self._offsets[spec.resolution] = disc_offsets(spec.resolution, self.margin)
        bad = np.zeros(len(centres), dtype=bool)
        for grid in robot_maps:
            bad |= near_obstacle(grid, spec, centres, offsets)
        gain = information_gain(merged, spec, centres, 0.5 * self.info_radius,
                                self.float32_resolution)
        return ~bad & (gain >= MIN_GAIN)

    def _cluster(self) -> np.ndarray | None:
        """Store <- mean-shift centres of store + pending points (before any validity test).

        Returns:
            the permutation applied to the store when no point was pending, else None.
        """
        if not self._pending:
            # Stored centres are more than a bandwidth apart, so clustering them alone returns
            # each with intensity 1: only the order changes, to (x, y) descending.
            order = np.lexsort((self.store[:, 1], self.store[:, 0]))[::-1]
            self.store = self.store[order]
            return order
        points = np.concatenate([self.store, *self._pending])
        self._pending = []
        self.clusterings += 1
        self.store = points if len(points) == 1 else mean_shift(points)[0]
        return None
