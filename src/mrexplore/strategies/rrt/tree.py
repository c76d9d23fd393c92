"""RRT frontier detectors of rrt_exploration (Umari & Mukhopadhyay, IROS 2017).

A detector grows a plain RRT through known-free space of an occupancy grid. An edge that reaches
unknown space before any obstacle publishes its first unknown sample as a frontier point, and the
point is *not* added to the tree (``global_rrt_detector.cpp``, ``local_rrt_detector.cpp``). A global
detector is never reset; a local detector clears its tree after every detection and restarts at its
robot's current position.

Grid lookups follow the original ``gridValue``: ``row = floor((y - oy) / res)``,
``col = floor((x - ox) / res)``; a point outside the array reads ``oob_value`` (the C++ code has no
bounds check at all, which is undefined behaviour; see the reference notes, section 3).

The per-iteration loop is compiled ahead of time (Cython, :mod:`mrexplore._rrt`; its
``edge_check`` is the compiled twin of :func:`edge_check`). The nearest vertex comes from a
KD-tree over the older vertices (rebuilt every ``rebuild_every`` inserts) plus a brute-force scan
over the newer ones, so an iteration costs O(log N + rebuild_every) instead of the original O(N)
copy-and-scan, with the same answer, ties included. (The KD-tree is compiled too:
``scipy.spatial.cKDTree.query`` costs about 70 us per call here, more than the ten iterations it
would serve.)
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore import _rrt
from mrexplore.grid import GridSpec

# Results of ObstacleFree, with the original's codes.
FRONTIER = -1
OBSTACLE = 0
FREE = 1

EDGE_STEP_PER_CELL = 0.2  # ObstacleFree walks in steps of 0.2 * map resolution
_UNKNOWN = -1
_OCCUPIED = 100


def steer(a, b, eta: float) -> np.ndarray:
    """``b`` if it lies within ``eta`` of ``a``, else the point ``eta`` from ``a`` towards ``b``.

    The original computes the step through the slope and, for ``b.x == a.x`` exactly, always steps
    in +y; with float samples that case has probability zero, so the vector form is used.

    Args:
        a: (2,) start point [m].
        b: (2,) target point [m].
        eta: maximum step [m].

    Returns:
        (2,) float64 point [m].
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    d = math.sqrt((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2)
    if d <= eta:
        return b.copy()
    return a + (eta / d) * (b - a)


def edge_check(grid: np.ndarray, spec: GridSpec, a, b, oob_value: int = _OCCUPIED):
    """ObstacleFree: walk ``a -> b`` and report the first non-free class met (vectorised twin).

    Samples lie at ``a + min(k * step / d, 1) * (b - a)`` for ``k = 1 .. ceil(d / step)`` with
    ``step = 0.2 * res``; ``a`` itself is not tested and the last sample is ``b``. An occupied
    sample before the first unknown one gives OBSTACLE; an unknown sample before any obstacle gives
    FRONTIER with that sample as the frontier point; otherwise FREE with ``b``. A zero-length edge
    tests nothing and is FREE.

    Args:
        grid: (rows, cols) int8 occupancy grid (-1 unknown, 0 free, 100 occupied).
        spec: geometry of ``grid``.
        a: (2,) edge start [m].
        b: (2,) edge end [m].
        oob_value: value read for samples outside the grid.

    Returns:
        ``(code, point)``: code FREE / FRONTIER / OBSTACLE and the (2,) point [m] (``b`` when FREE,
        the first unknown sample when FRONTIER, the last sample walked when OBSTACLE).
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    step = EDGE_STEP_PER_CELL * spec.resolution
    dx, dy = b[0] - a[0], b[1] - a[1]
    d = math.sqrt(dx * dx + dy * dy)
    n = math.ceil(d / step)
    if n == 0:
        return FREE, b.copy()
    # 1. sample positions, the last one exactly on b
    t = np.minimum(np.arange(1, n + 1) * step / d, 1.0)
    t[-1] = 1.0
    xs = a[0] + t * dx
    ys = a[1] + t * dy
    # 2. look-ups, out of bounds reads oob_value
    rows = np.floor((ys - spec.origin_y) / spec.resolution).astype(np.int64)
    cols = np.floor((xs - spec.origin_x) / spec.resolution).astype(np.int64)
    inside = (rows >= 0) & (rows < grid.shape[0]) & (cols >= 0) & (cols < grid.shape[1])
    values = np.full(n, oob_value, dtype=np.int64)
    values[inside] = grid[rows[inside], cols[inside]]
    # 3. the first non-free class decides
    hits = np.flatnonzero((values == _OCCUPIED) | (values == _UNKNOWN))
    if hits.size == 0:
        return FREE, b.copy()
    k = hits[0]
    point = np.array([xs[k], ys[k]])
    return (OBSTACLE if values[k] == _OCCUPIED else FRONTIER), point


_LEAF = 8  # points per KD leaf
_NO_INDEX = (np.zeros(1, dtype=np.int64), np.zeros((1, 5), dtype=np.int64), np.zeros(1))


class RRTDetector:
    """One RRT frontier detector (global: never reset; local: reset at the robot on detection).

    Args:
        root: (2,) first vertex [m] ("click 5" of the original).
        eta: steering step [m].
        region: ``(x_min, x_max, y_min, y_max)`` [m] sampled uniformly ("clicks 1 and 3").
        rng: this detector's own generator.
        local: reset after every detection (local_rrt_detector) or never (global).
        rebuild_every: rebuild the KD index once this many vertices were added since the last one.
    """

    def __init__(self, root, eta: float, region, rng: np.random.Generator, local: bool,
                 rebuild_every: int = 1000) -> None:
        self.eta = float(eta)
        self.region = tuple(float(v) for v in region)
        x_min, x_max, y_min, y_max = self.region
        self._low = np.array([x_min, y_min])
        self._span = np.array([x_max - x_min, y_max - y_min])
        self.rng = rng
        self.local = bool(local)
        self.rebuild_every = int(rebuild_every)
        self._vertices = np.zeros((1024, 2))
        self._parents = np.full(1024, -1, dtype=np.int64)
        self._vertices[0] = np.asarray(root, dtype=float)
        self._n = 1
        self._n_static = 0
        self._index = _NO_INDEX  # KD-tree over vertices [0, n_static)
        self._geo_of: GridSpec | None = None
        self._geo = np.zeros(3)
        self.iterations = 0
        self.resets = 0
        self.detected_at = np.zeros(0, dtype=np.int64)  # iteration of each point of the last run

    @property
    def vertices(self) -> np.ndarray:
        """(N, 2) float64 vertices [m], in insertion order (a view; do not modify)."""
        return self._vertices[: self._n]

    @property
    def parents(self) -> np.ndarray:
        """(N,) int64 parent index of each vertex (-1 for the root)."""
        return self._parents[: self._n]

    def edges(self) -> np.ndarray:
        """(N-1, 2, 2) float64 segments ``[[parent_xy], [child_xy]]`` [m]."""
        child = np.arange(1, self._n)
        return np.stack([self._vertices[self._parents[child]], self._vertices[child]], axis=1)

    def run(self, grid: np.ndarray, spec: GridSpec, n_iter: int, home,
            oob_value: int) -> np.ndarray:
        """Run ``n_iter`` iterations on ``grid`` and return the frontier points they published.

        Args:
            grid: (rows, cols) int8 map this detector subscribes to.
            spec: geometry of ``grid``.
            n_iter: number of iterations (one sample each).
            home: (2,) robot position [m] used as the new root after a local reset.
            oob_value: value read outside the grid.

        Returns:
            (k, 2) float64 frontier points [m], in detection order; ``detected_at`` then holds
            the iteration (0 .. n_iter - 1) at which each was found.
        """
        if n_iter <= 0:
            self.detected_at = np.zeros(0, dtype=np.int64)
            return np.zeros((0, 2))
        samples = self._samples(n_iter)
        self._reserve(self._n + n_iter)
        detections = np.empty((n_iter, 2))
        detected_at = np.empty(n_iter, dtype=np.int64)
        if self._geo_of is not spec:
            self._geo = np.array([spec.origin_x, spec.origin_y, spec.resolution])
            self._geo_of = spec
        n, n_static, n_det = _rrt.grow(
            self._vertices, self._parents, self._n, self._n_static, self._index, samples,
            np.ascontiguousarray(grid, dtype=np.int8), self._geo, int(oob_value), self.eta,
            self.local, np.array(home, dtype=float), detections, detected_at,
        )
        self.detected_at = detected_at[:n_det]
        if self.local:
            self.resets += int(n_det)
        self._n, self._n_static = int(n), int(n_static)
        self.iterations += n_iter
        if self._n - self._n_static >= self.rebuild_every:
            self._index = _rrt.kd_build(self._vertices[: self._n], _LEAF)
            self._n_static = self._n
        return detections[:n_det]

    def _samples(self, k: int) -> np.ndarray:
        """(k, 2) uniform samples in the region, drawn from this detector's generator."""
        u = self.rng.random((k, 2))
        u *= self._span
        u += self._low
        return u

    def _reserve(self, capacity: int) -> None:
        if capacity <= len(self._vertices):
            return
        size = max(capacity, 2 * len(self._vertices))
        vertices = np.zeros((size, 2))
        parents = np.full(size, -1, dtype=np.int64)
        vertices[: self._n] = self._vertices[: self._n]
        parents[: self._n] = self._parents[: self._n]
        self._vertices, self._parents = vertices, parents
