# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
# distutils: language = c++
"""Compiled kernels of the rrt strategy: the RRT detectors' growth loop with its KD-tree, and the
assigner's information gain and discount counts.

Compiled ahead of time (Cython) rather than just in time, so a run does not pay a JIT start-up
cost. Each function keeps the float operations of its earlier numba version in the same order
(``x ** 2`` written ``x * x``; no contraction into FMA, as the build has no ``-ffast-math``), so
the same inputs give the same bits; ``tests/strategies/test_rrt_compiled.py`` holds them against
plain-Python twins on seeded random inputs. The public wrappers with docstrings are
:mod:`mrexplore.strategies.rrt.tree` and :mod:`mrexplore.strategies.rrt.assign`.

Grid look-ups follow rrt_exploration's ``gridValue``: ``row = floor((y - oy) / res)``,
``col = floor((x - ox) / res)``; a point outside the array reads ``oob`` (a NaN coordinate too).
Grids are int8 nav_msgs/OccupancyGrid values: -1 unknown, 0 free, 100 occupied.
"""

import numpy as np

cimport numpy as cnp
from libc.math cimport INFINITY, ceil, floor, sqrt

cnp.import_array()

# ObstacleFree's results, with the original's codes (the same values as tree.FRONTIER etc.)
cdef int FRONTIER = -1
cdef int OBSTACLE = 0
cdef int FREE = 1
cdef double EDGE_STEP_PER_CELL = 0.2  # ObstacleFree walks in steps of 0.2 * map resolution
cdef long long UNKNOWN = -1
cdef long long OCCUPIED = 100
# Depth bound of the KD search stack: a median-split tree over n points is about log2(n / 8) deep,
# and the search holds at most one pending sibling per level plus the node in hand.
cdef enum:
    KD_STACK = 128


cdef struct Map:
    const signed char* cells
    Py_ssize_t rows
    Py_ssize_t cols
    double ox
    double oy
    double res
    long long oob


cdef struct Index:
    const cnp.int64_t* perm
    const cnp.int64_t* nodes  # (cap, 5) row-major: start, end, axis (-1 leaf), low child, high child
    const double* split


cdef inline long long value(const Map* m, double x, double y) noexcept nogil:
    """gridValue at a point.

    ``0 <= floor(q) < rows`` holds exactly when ``0 <= q < rows``, and there truncation is the
    floor: so the test runs on the quotients themselves (a point far outside, or NaN, reads
    ``oob`` before any integer conversion), and no ``floor`` call is made, which the baseline
    x86-64 build would not inline (the edge walk makes two per sample).
    """
    cdef double row = (y - m.oy) / m.res
    cdef double col = (x - m.ox) / m.res
    if not (row >= 0 and row < m.rows and col >= 0 and col < m.cols):
        return m.oob
    return m.cells[<Py_ssize_t>row * m.cols + <Py_ssize_t>col]


cdef int edge_check_c(const Map* m, double ax, double ay, double bx, double by, double* px,
                      double* py) noexcept nogil:
    """ObstacleFree from ``a`` to ``b``: the first non-free class met; ``(px, py)`` its sample
    (``b`` when FREE)."""
    cdef double step = EDGE_STEP_PER_CELL * m.res
    cdef double dx = bx - ax, dy = by - ay
    cdef double d = sqrt(dx * dx + dy * dy)
    cdef long long n = <long long>ceil(d / step), k
    cdef double t, x, y
    cdef long long v
    for k in range(1, n + 1):
        if k == n:
            t = 1.0
        else:
            t = k * step / d
            if t > 1.0:
                t = 1.0
        x = ax + t * dx
        y = ay + t * dy
        v = value(m, x, y)
        if v == OCCUPIED or v == UNKNOWN:
            px[0] = x
            py[0] = y
            return OBSTACLE if v == OCCUPIED else FRONTIER
    px[0] = bx
    py[0] = by
    return FREE


def edge_check(const signed char[:, ::1] grid, double ox, double oy, double res, long long oob,
               double ax, double ay, double bx, double by):
    """Compiled twin of :func:`mrexplore.strategies.rrt.tree.edge_check`: ``(code, x, y)``."""
    cdef Map m = make_map(grid, ox, oy, res, oob)
    cdef double px, py
    cdef int code = edge_check_c(&m, ax, ay, bx, by, &px, &py)
    return code, px, py


cdef Map make_map(const signed char[:, ::1] grid, double ox, double oy, double res, long long oob):
    cdef Map m
    m.cells = &grid[0, 0] if grid.shape[0] > 0 and grid.shape[1] > 0 else NULL
    m.rows = grid.shape[0]
    m.cols = grid.shape[1]
    m.ox = ox
    m.oy = oy
    m.res = res
    m.oob = oob
    return m


# ----------------------------------------------------------------------------------------------
# KD-tree over the older vertices


cdef void select(double[:, ::1] xy, cnp.int64_t[::1] perm, int axis, Py_ssize_t start,
                 Py_ssize_t end, Py_ssize_t k) noexcept nogil:
    """Quickselect on rows ``start:end`` of ``xy`` (swapping ``perm`` alike): afterwards row ``k``
    holds the k-th smallest ``xy[:, axis]``, no larger value before it, no smaller after."""
    cdef Py_ssize_t lo = start, hi = end - 1, i, j
    cdef double pivot, tmp
    cdef cnp.int64_t p
    while lo < hi:
        pivot = xy[(lo + hi) // 2, axis]
        i = lo
        j = hi
        while i <= j:
            while xy[i, axis] < pivot:
                i += 1
            while xy[j, axis] > pivot:
                j -= 1
            if i <= j:
                tmp = xy[i, 0]; xy[i, 0] = xy[j, 0]; xy[j, 0] = tmp
                tmp = xy[i, 1]; xy[i, 1] = xy[j, 1]; xy[j, 1] = tmp
                p = perm[i]; perm[i] = perm[j]; perm[j] = p
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            return


def kd_build(const double[:, ::1] points, Py_ssize_t leaf):
    """A static 2-D KD-tree over ``points`` (n, 2) (median splits on the wider axis).

    Returns:
        ``(perm, nodes, split)``: ``perm`` (n,) int64 orders the points by leaf; node ``k`` covers
        ``perm[nodes[k, 0]:nodes[k, 1]]``, splits on axis ``nodes[k, 2]`` (-1: leaf) at
        ``split[k]`` into children ``nodes[k, 3]`` (<= split) and ``nodes[k, 4]`` (>= split).
    """
    cdef Py_ssize_t n = points.shape[0]
    cdef Py_ssize_t cap = 4 * (n // leaf + 1) + 1
    perm_a = np.arange(n, dtype=np.int64)
    xy_a = np.array(points, dtype=np.float64, order="C")  # kept in perm order: sequential reads
    nodes_a = np.full((cap, 5), -1, dtype=np.int64)
    split_a = np.zeros(cap)
    stack_a = np.empty((cap, 3), dtype=np.int64)
    cdef cnp.int64_t[::1] perm = perm_a
    cdef double[:, ::1] xy = xy_a
    cdef cnp.int64_t[:, ::1] nodes = nodes_a
    cdef double[::1] split = split_a
    cdef cnp.int64_t[:, ::1] stack = stack_a
    cdef Py_ssize_t top = 1, count = 1, node, start, end, mid, i
    cdef double x_lo, x_hi, y_lo, y_hi
    cdef int axis
    with nogil:
        stack[0, 0] = 0
        stack[0, 1] = 0
        stack[0, 2] = n
        while top > 0:
            top -= 1
            node = stack[top, 0]
            start = stack[top, 1]
            end = stack[top, 2]
            nodes[node, 0] = start
            nodes[node, 1] = end
            if end - start <= leaf:
                continue
            x_lo = x_hi = xy[start, 0]
            y_lo = y_hi = xy[start, 1]
            for i in range(start + 1, end):
                if xy[i, 0] < x_lo:
                    x_lo = xy[i, 0]
                if xy[i, 0] > x_hi:
                    x_hi = xy[i, 0]
                if xy[i, 1] < y_lo:
                    y_lo = xy[i, 1]
                if xy[i, 1] > y_hi:
                    y_hi = xy[i, 1]
            axis = 0 if x_hi - x_lo >= y_hi - y_lo else 1
            mid = (start + end) // 2
            select(xy, perm, axis, start, end, mid)
            nodes[node, 2] = axis
            split[node] = xy[mid, axis]
            nodes[node, 3] = count
            nodes[node, 4] = count + 1
            stack[top, 0] = count
            stack[top, 1] = start
            stack[top, 2] = mid
            stack[top + 1, 0] = count + 1
            stack[top + 1, 1] = mid
            stack[top + 1, 2] = end
            top += 2
            count += 2
    return perm_a, nodes_a, split_a


cdef void kd_nearest(const double* vertices, const Index* ix, double x, double y,
                     Py_ssize_t* best, double* best_d2) noexcept nogil:
    """Improve ``(best, best_d2)`` with the KD-tree; on equal distance the larger index wins."""
    cdef Py_ssize_t stack[KD_STACK]
    cdef double bound[KD_STACK]
    cdef Py_ssize_t top = 1, node, near, far, k, j
    cdef double lb, diff, d2, ex, ey, far_lb
    cdef cnp.int64_t axis
    stack[0] = 0
    bound[0] = 0.0
    while top > 0:
        top -= 1
        node = stack[top]
        lb = bound[top]
        if lb > best_d2[0]:
            continue
        axis = ix.nodes[5 * node + 2]
        if axis < 0:
            for k in range(ix.nodes[5 * node], ix.nodes[5 * node + 1]):
                j = ix.perm[k]
                ex = vertices[2 * j] - x
                ey = vertices[2 * j + 1] - y
                d2 = ex * ex + ey * ey
                if d2 < best_d2[0] or (d2 == best_d2[0] and j > best[0]):
                    best[0] = j
                    best_d2[0] = d2
            continue
        diff = (x if axis == 0 else y) - ix.split[node]
        if diff < 0:
            near = ix.nodes[5 * node + 3]
            far = ix.nodes[5 * node + 4]
        else:
            near = ix.nodes[5 * node + 4]
            far = ix.nodes[5 * node + 3]
        far_lb = diff * diff
        stack[top] = far
        bound[top] = lb if lb > far_lb else far_lb  # max(lb, diff^2)
        stack[top + 1] = near
        bound[top + 1] = lb
        top += 2


cdef void nearest_c(const double* vertices, Py_ssize_t n_static, Py_ssize_t n, const Index* ix,
                    double x, double y, Py_ssize_t* best, double* dist) noexcept nogil:
    """Nearest vertex: KD-tree over ``[0, n_static)``, then a scan of ``[n_static, n)``; ties go
    to the later vertex, as in the original's linear scan (``<=``)."""
    cdef double best_d2 = INFINITY, ex, ey, d2
    cdef Py_ssize_t j
    best[0] = -1
    if n_static > 0:
        kd_nearest(vertices, ix, x, y, best, &best_d2)
    for j in range(n_static, n):
        ex = vertices[2 * j] - x
        ey = vertices[2 * j + 1] - y
        d2 = ex * ex + ey * ey
        if d2 <= best_d2:
            best[0] = j
            best_d2 = d2
    dist[0] = sqrt(best_d2)


cdef Index make_index(tuple index):
    cdef const cnp.int64_t[::1] perm = index[0]
    cdef const cnp.int64_t[:, ::1] nodes = index[1]
    cdef const double[::1] split = index[2]
    cdef Index ix
    # the arrays stay alive in the caller's tuple for as long as the pointers are used
    ix.perm = &perm[0] if perm.shape[0] > 0 else NULL
    ix.nodes = &nodes[0, 0]
    ix.split = &split[0]
    return ix


def nearest(const double[:, ::1] vertices, Py_ssize_t n_static, Py_ssize_t n, tuple index,
            double x, double y):
    """``(index, distance [m])`` of the vertex nearest to ``(x, y)`` among ``vertices[:n]``, with
    ``index`` the :func:`kd_build` tree over ``vertices[:n_static]``."""
    cdef Index ix = make_index(index)
    cdef Py_ssize_t best
    cdef double dist
    nearest_c(&vertices[0, 0], n_static, n, &ix, x, y, &best, &dist)
    return best, dist


def grow(double[:, ::1] vertices, cnp.int64_t[::1] parents, Py_ssize_t n, Py_ssize_t n_static,
         tuple index, const double[:, ::1] samples, const signed char[:, ::1] grid,
         const double[::1] geo, long long oob, double eta, bint local, const double[::1] home,
         double[:, ::1] detections, cnp.int64_t[::1] detected_at):
    """Run one RRT iteration per sample; see :meth:`RRTDetector.run` for the meaning.

    ``detected_at[k]`` receives the iteration (sample index) of detection ``k``; ``vertices`` and
    ``parents`` must have room for ``n + len(samples)`` vertices.

    Returns:
        ``(n, n_static, n_detections)`` after the iterations.
    """
    cdef Map m = make_map(grid, geo[0], geo[1], geo[2], oob)
    cdef Index ix = make_index(index)
    cdef double* vxy = &vertices[0, 0]
    cdef Py_ssize_t s, near, n_det = 0
    cdef double xr, yr, d, nx, ny, wx, wy, px, py
    cdef int code
    with nogil:
        for s in range(samples.shape[0]):
            xr = samples[s, 0]
            yr = samples[s, 1]
            nearest_c(vxy, n_static, n, &ix, xr, yr, &near, &d)
            nx = vxy[2 * near]
            ny = vxy[2 * near + 1]
            if d <= eta:
                wx = xr
                wy = yr
            else:
                wx = nx + (eta / d) * (xr - nx)
                wy = ny + (eta / d) * (yr - ny)
            code = edge_check_c(&m, nx, ny, wx, wy, &px, &py)
            if code == FRONTIER:
                detections[n_det, 0] = px
                detections[n_det, 1] = py
                detected_at[n_det] = s
                n_det += 1
                if local:  # clear the tree and restart at the robot
                    vxy[0] = home[0]
                    vxy[1] = home[1]
                    parents[0] = -1
                    n = 1
                    n_static = 0
            elif code == FREE:
                vxy[2 * n] = px
                vxy[2 * n + 1] = py
                parents[n] = near
                n += 1
    return n, n_static, n_det


# ----------------------------------------------------------------------------------------------
# the assigner's counts


def gain_counts(const signed char[:, ::1] grid, double ox, double oy, double res,
                const double[:, ::1] points, double radius, Py_ssize_t half):
    """Per point (k, 2) [m]: unknown cells whose lower-left corner lies within ``radius`` [m],
    in the ``(2 half + 1)^2`` window around the point's cell clipped to the grid.

    Returns:
        (k,) int64 counts.
    """
    cdef Py_ssize_t k_n = points.shape[0], rows = grid.shape[0], cols = grid.shape[1]
    counts_a = np.zeros(k_n, dtype=np.int64)
    cdef cnp.int64_t[::1] counts = counts_a
    cdef Py_ssize_t k, r, c, r0, c0
    cdef double px, py, cx, cy, ex, ey
    cdef cnp.int64_t total
    with nogil:
        for k in range(k_n):
            px = points[k, 0]
            py = points[k, 1]
            r0 = <Py_ssize_t>floor((py - oy) / res)
            c0 = <Py_ssize_t>floor((px - ox) / res)
            total = 0
            for r in range(max(r0 - half, 0), min(r0 + half, rows - 1) + 1):
                cy = oy + r * res
                for c in range(max(c0 - half, 0), min(c0 + half, cols - 1) + 1):
                    if grid[r, c] != -1:
                        continue
                    cx = ox + c * res
                    ex = px - cx
                    ey = py - cy
                    if sqrt(ex * ex + ey * ey) <= radius:
                        total += 1
            counts[k] = total
    return counts_a


def discount_counts(const signed char[:, ::1] grid, double ox, double oy, double res,
                    const double[::1] anchor, const double[:, ::1] points, double radius,
                    Py_ssize_t half):
    """Per point (k, 2) [m]: unknown cells within ``radius`` [m] (by lower-left corner) of both
    ``anchor`` (2,) [m] and the point, over the window around the anchor's cell.

    Returns:
        (k,) int64 counts.
    """
    cdef Py_ssize_t k_n = points.shape[0], rows = grid.shape[0], cols = grid.shape[1]
    counts_a = np.zeros(k_n, dtype=np.int64)
    cdef cnp.int64_t[::1] counts = counts_a
    cdef double ax = anchor[0], ay = anchor[1], cx, cy, ex, ey
    cdef Py_ssize_t r0 = <Py_ssize_t>floor((ay - oy) / res)
    cdef Py_ssize_t c0 = <Py_ssize_t>floor((ax - ox) / res)
    cdef Py_ssize_t k, r, c
    with nogil:
        for r in range(max(r0 - half, 0), min(r0 + half, rows - 1) + 1):
            cy = oy + r * res
            for c in range(max(c0 - half, 0), min(c0 + half, cols - 1) + 1):
                if grid[r, c] != -1:
                    continue
                cx = ox + c * res
                ex = cx - ax
                ey = cy - ay
                if sqrt(ex * ex + ey * ey) > radius:
                    continue
                for k in range(k_n):
                    ex = cx - points[k, 0]
                    ey = cy - points[k, 1]
                    if sqrt(ex * ex + ey * ey) <= radius:
                        counts[k] += 1
    return counts_a
