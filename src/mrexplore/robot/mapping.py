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

**Extent** (``mapping.extent``). With ``gmapping`` (the default) each robot's published map has
gmapping's geometry: it starts as the box ``xmin..xmax`` x ``ymin..ymax`` around the robot's start
(navigation.launch: +-5 m) and grows as openslam_gmapping's ``ScanMatcher::computeActiveArea``
grows it (scanmatcher.cpp:116-158): when the bounding box of the laser's position and of every
reading's end point (readings up to maxRange, cut at maxUrange) leaves the map, each side it
leaves is moved to that box's edge plus ``enlarge_step`` (m_enlargeStep, 10 m), and ``Map::resize``
rounds the new box outward to whole patches of ``patch_cells`` cells (2^5 = 32, 3.2 m at 0.1 m;
map.h:138-153), patches counted from the first map's corner. It is checked at every integrated
scan (gmapping replays every accepted scan at each map update, map_update_interval, which gives
the same extents), and the published map shows the extent at its publication. Departures:
gmapping's first map is the box as given, in the robot's own map frame; here the box is snapped
outward to the world grid's cell boundaries, so that every robot map is a sub-grid of one lattice
and merging is slicing (gmapping's first map is also 3 patches, 9.6 m, wide for the +-5 m box:
``HierarchicalArray2D`` truncates 100 cells to whole patches; here it is the full 10 m, which the
first scan's resize rounds to whole patches anyway). The box is axis-aligned in the world: for
the thesis' starts the yaw is a multiple of 90 degrees, so a box aligned with the robot's map
frame is aligned with the world; for other yaws the extent is an approximation. The log-odds stay
on the world grid (the canvas): every cell a beam can reach lies in it, and extent cells beyond it
are unknown. With ``world`` every published map is the world grid (the earlier behaviour).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mrexplore import _kernels
from mrexplore.config import MappingConfig
from mrexplore.grid import UNKNOWN, GridSpec
from mrexplore.robot.merge import overlap, union_spec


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
                   sensor_max: float = math.inf) -> np.ndarray:
    """Add one scan to a log-odds grid, in place; returns the integrated length of each beam [m]
    (``inf``: skipped), as :func:`gmapping_readings`.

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
    length = np.empty(len(angles))
    # gmapping_readings and the walk in one compiled pass (the same floats; a twin test holds
    # the lengths equal to gmapping_readings')
    _kernels.integrate_readings(logodds, (sx - spec.origin_x) / spec.resolution,
                                (sy - spec.origin_y) / spec.resolution,
                                np.ascontiguousarray(angles, dtype=np.float64),
                                np.ascontiguousarray(ranges, dtype=np.float64), spec.resolution,
                                sensor_max, config.max_range, config.used_range,
                                config.hit_extension / spec.resolution,
                                config.l_hit, config.l_miss, config.l_clamp, length)
    return length


def threshold_map(logodds: np.ndarray) -> np.ndarray:
    """The published int8 map: unknown where never observed (nan), occupied where log-odds > 0."""
    out = np.empty(logodds.shape, dtype=np.int8)
    _kernels.threshold_into(np.asarray(logodds, dtype=np.float32), out)
    return out


def snapped_box(canvas: GridSpec, x0: float, y0: float, x1: float, y1: float) -> GridSpec:
    """The smallest grid on ``canvas``'s lattice that covers the box ``[x0, x1] x [y0, y1]`` [m]."""
    res = canvas.resolution
    c0 = math.floor((x0 - canvas.origin_x) / res + 1e-9)
    r0 = math.floor((y0 - canvas.origin_y) / res + 1e-9)
    c1 = math.ceil((x1 - canvas.origin_x) / res - 1e-9)
    r1 = math.ceil((y1 - canvas.origin_y) / res - 1e-9)
    return lattice_grid(canvas, r0, c0, max(r1 - r0, 1), max(c1 - c0, 1))


def lattice_grid(canvas: GridSpec, row0: int, col0: int, rows: int, cols: int) -> GridSpec:
    """The grid of ``rows x cols`` cells whose lower-left cell is ``canvas`` cell ``(row0, col0)``
    (which may lie outside the canvas)."""
    res = canvas.resolution
    return GridSpec(rows=rows, cols=cols, resolution=res, origin_x=canvas.origin_x + col0 * res,
                    origin_y=canvas.origin_y + row0 * res)


def enlarged_extent(extent: GridSpec, anchor: GridSpec, lo: tuple[float, float],
                    hi: tuple[float, float], config: MappingConfig) -> GridSpec:
    """gmapping's growth rule: ``extent`` enlarged to cover the box from ``lo`` to ``hi`` (x, y) [m].

    Unchanged when the box's corners lie in ``extent``; otherwise each side the box leaves moves
    to the box's edge plus ``config.enlarge_step``, and the result is rounded outward to whole
    patches of ``config.patch_cells`` cells counted from ``anchor``'s lower-left cell (the first
    map's corner), as ``ScanMatcher::computeActiveArea`` and ``Map::resize``.

    Args:
        extent: the current map's grid; ``anchor``: the first map's grid (same lattice).
        lo, hi: the box's lower-left and upper-right corners [m].
        config: ``enlarge_step`` [m] and ``patch_cells``.

    Examples:
        >>> from mrexplore.config import MappingConfig
        >>> first = GridSpec(rows=100, cols=100, resolution=0.1, origin_x=-5.0, origin_y=-5.0)
        >>> grown = enlarged_extent(first, first, (-4.0, -4.0), (6.0, 4.0), MappingConfig())
        >>> grown.origin_x, grown.cols   # east side: 6 + 10 m, rounded up to 7 patches of 3.2 m
        (-5.0, 224)
    """
    res = extent.resolution
    col_lo = math.floor((lo[0] - extent.origin_x) / res)
    row_lo = math.floor((lo[1] - extent.origin_y) / res)
    col_hi = math.floor((hi[0] - extent.origin_x) / res)
    row_hi = math.floor((hi[1] - extent.origin_y) / res)
    if col_lo >= 0 and row_lo >= 0 and col_hi < extent.cols and row_hi < extent.rows:
        return extent
    step = config.enlarge_step
    # cells relative to the current map's first cell; a side the box stays inside keeps its edge
    c0 = 0 if col_lo >= 0 else math.floor((lo[0] - step - extent.origin_x) / res)
    r0 = 0 if row_lo >= 0 else math.floor((lo[1] - step - extent.origin_y) / res)
    c1 = extent.cols - 1 if col_hi < extent.cols else math.floor((hi[0] + step - extent.origin_x) / res)
    r1 = extent.rows - 1 if row_hi < extent.rows else math.floor((hi[1] + step - extent.origin_y) / res)
    shift_c = int(round((extent.origin_x - anchor.origin_x) / res))
    shift_r = int(round((extent.origin_y - anchor.origin_y) / res))
    patch = config.patch_cells
    # Map::resize: pxmin = floor(imin / 32), pxmax = ceil(imax / 32), cells pxmin*32 .. pxmax*32 - 1
    p_c0, p_r0 = (c0 + shift_c) // patch, (r0 + shift_r) // patch
    p_c1, p_r1 = -(-(c1 + shift_c) // patch), -(-(r1 + shift_r) // patch)
    # Map::resize's size pxmax - pxmin drops cell imax when it lies on a patch boundary; the
    # union with the current map keeps a side the box did not leave from shrinking by that cell
    resized = lattice_grid(anchor, p_r0 * patch, p_c0 * patch, max(p_r1 - p_r0, 1) * patch,
                           max(p_c1 - p_c0, 1) * patch)
    return union_spec([resized, extent])


@dataclass
class RobotMap:
    """One robot's belief: log-odds on the canvas (``nan`` = never observed), the map's current
    extent and the last published map with its geometry.

    Attributes:
        spec: the canvas, the grid the log-odds are held in (the world grid).
        logodds: float32 of ``spec.shape``.
        published: int8 of ``published_spec.shape``, the last published map.
        extent: the map's current geometry (grows with ``mapping.extent`` = ``gmapping``).
        published_spec: the geometry of ``published``.
        anchor: the first extent (gmapping counts its patches from its corner).
        grows: whether the extent follows gmapping's growth rule.
    """

    spec: GridSpec
    logodds: np.ndarray
    published: np.ndarray
    extent: GridSpec
    published_spec: GridSpec
    anchor: GridSpec
    grows: bool = False

    @classmethod
    def empty(cls, spec: GridSpec, start: tuple[float, float] | None = None,
              config: MappingConfig | None = None) -> RobotMap:
        """A map that knows nothing, on the canvas ``spec``.

        Args:
            spec: the canvas (the world grid).
            start: the robot's start position (x, y) [m]; with a ``config`` whose ``extent`` is
                ``gmapping`` the first extent is ``xmin..xmax`` x ``ymin..ymax`` around it, else
                the extent is the canvas.
        """
        grows = start is not None and config is not None and config.extent == "gmapping"
        if grows:
            assert start is not None and config is not None
            extent = snapped_box(spec, start[0] + config.xmin, start[1] + config.ymin,
                                 start[0] + config.xmax, start[1] + config.ymax)
        else:
            extent = spec
        return cls(
            spec=spec,
            logodds=np.full(spec.shape, np.nan, dtype=np.float32),
            published=np.full(extent.shape, UNKNOWN, dtype=np.int8),
            extent=extent, published_spec=extent, anchor=extent, grows=grows,
        )

    def integrate(self, sx: float, sy: float, angles: np.ndarray, ranges: np.ndarray,
                  config: MappingConfig, sensor_max: float = math.inf,
                  directions: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Add a scan (:func:`integrate_scan`) and grow the extent to its end points.

        ``directions``: ``(np.cos(angles), np.sin(angles))`` when the caller has them (the
        lidar's scan does), else computed here.
        """
        length = integrate_scan(self.logodds, self.spec, sx, sy, angles, ranges, config, sensor_max)
        if self.grows:
            dx, dy = (np.cos(angles), np.sin(angles)) if directions is None else directions
            x0, y0, x1, y1 = _kernels.end_box(sx, sy, length, dx, dy)
            self.extent = enlarged_extent(self.extent, self.anchor, (x0, y0), (x1, y1), config)

    def publish(self) -> np.ndarray:
        """Refresh and return the published map (a new read-only array each time) on the current
        extent (:attr:`published_spec`)."""
        if self.extent == self.spec:
            published = threshold_map(self.logodds)
        else:  # only the cells the extent shares with the canvas: the rest is unknown
            published = np.full(self.extent.shape, UNKNOWN, dtype=np.int8)
            shared = overlap(self.spec, self.extent)
            if shared is not None:
                _kernels.threshold_into(self.logodds[shared[1]], published[shared[0]])
        published.flags.writeable = False
        self.published, self.published_spec = published, self.extent
        return published
