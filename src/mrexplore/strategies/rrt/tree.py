"""RRT frontier detectors of rrt_exploration (Umari & Mukhopadhyay, IROS 2017).

A detector grows a plain RRT through known-free space of an occupancy grid. An edge that reaches
unknown space before any obstacle publishes its first unknown sample as a frontier point, and the
point is *not* added to the tree (``global_rrt_detector.cpp``, ``local_rrt_detector.cpp``). A global
detector is never reset; a local detector clears its tree after every detection and restarts at its
robot's current position.

Grid lookups follow the original ``gridValue``: ``row = floor((y - oy) / res)``,
``col = floor((x - ox) / res)``; a point outside the array reads ``oob_value`` (the C++ code has no
bounds check at all, which is undefined behaviour; see the reference notes, section 3).

The per-iteration loop is compiled with numba. The nearest vertex comes from a KD-tree over the
older vertices (rebuilt every ``rebuild_every`` inserts) plus a brute-force scan over the newer
ones, so an iteration costs O(log N + rebuild_every) instead of the original O(N) copy-and-scan,
with the same answer, ties included. (The KD-tree is compiled too: ``scipy.spatial.cKDTree.query``
costs about 70 us per call here, more than the ten iterations it would serve.)
"""

from __future__ import annotations

import math

import numba
import numpy as np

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


@numba.njit(cache=True)
def _value_nb(grid, ox, oy, res, oob, x, y):
    row = math.floor((y - oy) / res)
    col = math.floor((x - ox) / res)
    if row < 0 or row >= grid.shape[0] or col < 0 or col >= grid.shape[1]:
        return oob
    return grid[int(row), int(col)]


@numba.njit(cache=True)
def _edge_check_nb(grid, ox, oy, res, oob, ax, ay, bx, by):
    """Compiled twin of :func:`edge_check`: same samples, same order of float operations."""
    step = EDGE_STEP_PER_CELL * res
    dx = bx - ax
    dy = by - ay
    d = math.sqrt(dx * dx + dy * dy)
    n = math.ceil(d / step)
    for k in range(1, n + 1):
        t = 1.0 if k == n else min(k * step / d, 1.0)
        x = ax + t * dx
        y = ay + t * dy
        v = _value_nb(grid, ox, oy, res, oob, x, y)
        if v == _OCCUPIED:
            return OBSTACLE, x, y
        if v == _UNKNOWN:
            return FRONTIER, x, y
    return FREE, bx, by


_LEAF = 8  # points per KD leaf
_NO_INDEX = (np.zeros(1, dtype=np.int64), np.zeros((1, 5), dtype=np.int64), np.zeros(1))


@numba.njit(cache=True)
def _select(xy, perm, axis, start, end, k):
    """Quickselect on rows ``start:end`` of ``xy`` (swapping ``perm`` alike): afterwards row
    ``k`` holds the k-th smallest ``xy[:, axis]``, no larger value before it, no smaller after."""
    lo, hi = start, end - 1
    while lo < hi:
        pivot = xy[(lo + hi) // 2, axis]
        i, j = lo, hi
        while i <= j:
            while xy[i, axis] < pivot:
                i += 1
            while xy[j, axis] > pivot:
                j -= 1
            if i <= j:
                xy[i, 0], xy[j, 0] = xy[j, 0], xy[i, 0]
                xy[i, 1], xy[j, 1] = xy[j, 1], xy[i, 1]
                perm[i], perm[j] = perm[j], perm[i]
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            return


@numba.njit(cache=True)
def _kd_build(points, leaf):
    """A static 2-D KD-tree over ``points`` (median splits on the wider axis).

    Returns:
        ``(perm, nodes, split)``: ``perm`` orders the points by leaf; node ``k`` covers
        ``perm[nodes[k, 0]:nodes[k, 1]]``, splits on axis ``nodes[k, 2]`` (-1: leaf) at
        ``split[k]`` into children ``nodes[k, 3]`` (<= split) and ``nodes[k, 4]`` (>= split).
    """
    n = len(points)
    perm = np.arange(n)
    xy = points.copy()  # kept in perm order, so partitions read memory sequentially
    cap = 4 * (n // leaf + 1) + 1
    nodes = np.full((cap, 5), -1, dtype=np.int64)
    split = np.zeros(cap)
    stack = np.empty((cap, 3), dtype=np.int64)
    stack[0] = (0, 0, n)
    top, count = 1, 1
    while top > 0:
        top -= 1
        node, start, end = stack[top, 0], stack[top, 1], stack[top, 2]
        nodes[node, 0], nodes[node, 1] = start, end
        if end - start <= leaf:
            continue
        x_lo, x_hi = xy[start:end, 0].min(), xy[start:end, 0].max()
        y_lo, y_hi = xy[start:end, 1].min(), xy[start:end, 1].max()
        axis = 0 if x_hi - x_lo >= y_hi - y_lo else 1
        mid = (start + end) // 2
        _select(xy, perm, axis, start, end, mid)
        nodes[node, 2], split[node] = axis, xy[mid, axis]
        nodes[node, 3], nodes[node, 4] = count, count + 1
        stack[top] = (count, start, mid)
        stack[top + 1] = (count + 1, mid, end)
        top, count = top + 2, count + 2
    return perm, nodes, split


@numba.njit(cache=True)
def _kd_nearest(points, perm, nodes, split, x, y, best, best_d2):
    """Improve ``(best, best_d2)`` with the KD-tree; on equal distance the larger index wins."""
    stack = np.empty(128, dtype=np.int64)
    bound = np.empty(128)
    stack[0], bound[0], top = 0, 0.0, 1
    while top > 0:
        top -= 1
        node, lb = stack[top], bound[top]
        if lb > best_d2:
            continue
        axis = nodes[node, 2]
        if axis < 0:
            for k in range(nodes[node, 0], nodes[node, 1]):
                j = perm[k]
                d2 = (points[j, 0] - x) ** 2 + (points[j, 1] - y) ** 2
                if d2 < best_d2 or (d2 == best_d2 and j > best):
                    best, best_d2 = j, d2
            continue
        diff = (x if axis == 0 else y) - split[node]
        near, far = (nodes[node, 3], nodes[node, 4]) if diff < 0 else (nodes[node, 4],
                                                                        nodes[node, 3])
        stack[top], bound[top] = far, max(lb, diff * diff)
        stack[top + 1], bound[top + 1] = near, lb
        top += 2
    return best, best_d2


@numba.njit(cache=True)
def _nearest_nb(vertices, n_static, n, index, x, y):
    """Nearest vertex: KD-tree over ``[0, n_static)``, then a scan of ``[n_static, n)``.

    Ties go to the later vertex, as in the original's linear scan (``<=``).
    """
    best, best_d2 = -1, np.inf
    if n_static > 0:
        best, best_d2 = _kd_nearest(vertices, index[0], index[1], index[2], x, y, best,
                                    best_d2)
    for j in range(n_static, n):
        d2 = (vertices[j, 0] - x) ** 2 + (vertices[j, 1] - y) ** 2
        if d2 <= best_d2:
            best, best_d2 = j, d2
    return best, math.sqrt(best_d2)


@numba.njit(cache=True)
def _grow_nb(vertices, parents, n, n_static, index, samples, grid, geo, oob, eta, local, home,
             detections, detected_at):
    """Run one RRT iteration per sample; see :meth:`RRTDetector.run` for the meaning.

    ``detected_at[k]`` receives the iteration (sample index) of detection ``k``.

    Returns:
        ``(n, n_static, n_detections)`` after the iterations.
    """
    ox, oy, res = geo[0], geo[1], geo[2]
    n_det = 0
    for s in range(samples.shape[0]):
        xr = samples[s, 0]
        yr = samples[s, 1]
        near, d = _nearest_nb(vertices, n_static, n, index, xr, yr)
        nx = vertices[near, 0]
        ny = vertices[near, 1]
        if d <= eta:
            wx, wy = xr, yr
        else:
            wx = nx + (eta / d) * (xr - nx)
            wy = ny + (eta / d) * (yr - ny)
        code, px, py = _edge_check_nb(grid, ox, oy, res, oob, nx, ny, wx, wy)
        if code == FRONTIER:
            detections[n_det, 0] = px
            detections[n_det, 1] = py
            detected_at[n_det] = s
            n_det += 1
            if local:  # clear the tree and restart at the robot
                vertices[0, 0] = home[0]
                vertices[0, 1] = home[1]
                parents[0] = -1
                n = 1
                n_static = 0
        elif code == FREE:
            vertices[n, 0] = px
            vertices[n, 1] = py
            parents[n] = near
            n += 1
    return n, n_static, n_det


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
        n, n_static, n_det = _grow_nb(
            self._vertices, self._parents, self._n, self._n_static, self._index, samples,
            np.ascontiguousarray(grid), self._geo, int(oob_value), self.eta, self.local,
            np.array(home, dtype=float), detections, detected_at,
        )
        self.detected_at = detected_at[:n_det]
        if self.local:
            self.resets += int(n_det)
        self._n, self._n_static = int(n), int(n_static)
        self.iterations += n_iter
        if self._n - self._n_static >= self.rebuild_every:
            self._index = _kd_build(self._vertices[: self._n], _LEAF)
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
