# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
# distutils: language = c++
"""Compiled kernels of rrt_exploration's filter node: flat-kernel mean shift and the costmap test.

Compiled ahead of time (Cython), so the rrt strategy pays neither a JIT import nor a compile step
on first use. The public wrappers with docstrings are :func:`mrexplore.strategies.rrt.filter.mean_shift`
and :func:`mrexplore.strategies.rrt.filter.near_obstacle`; the tests hold these kernels against a
plain twin (``tests/strategies/test_rrt_filter_compiled.py``) on seeded random point sets, exactly.

Points are ``(x, y)`` [m] rows of a C-contiguous (M, 2) float64 array. "Within ``r``" is
``dx * dx + dy * dy <= r * r``, summed in that order; the means sum the neighbours one by one in
ascending index order (as ``np.mean(axis=0)`` does), so results match scikit-learn's MeanShift
semantics to the last bit.
"""

import numpy as np

cimport numpy as cnp
from libc.math cimport floor, sqrt
from libcpp.algorithm cimport sort
from libcpp.vector cimport vector

cnp.import_array()

cdef signed char OCCUPIED = 100  # nav_msgs/OccupancyGrid, as mrexplore.grid.OCCUPIED


cdef struct Buckets:
    # bucket (bx, by) = floor((p - (x0, y0)) / size), numbered by * nx + bx, holds the point
    # indices order[heads[b]:heads[b + 1]] (ascending)
    double x0
    double y0
    double size
    Py_ssize_t nx
    Py_ssize_t ny
    const Py_ssize_t* heads
    const Py_ssize_t* order


cdef Buckets bucket(const double* X, Py_ssize_t m, double radius, vector[Py_ssize_t]& heads,
                    vector[Py_ssize_t]& order) noexcept nogil:
    """Hash ``m >= 1`` points into a dense grid of square buckets at least ``radius`` wide.

    The bucket side doubles until there are at most ``4 * m + 4096`` buckets, so memory stays O(m)
    whatever the spread of the points. ``heads`` and ``order`` hold the returned grid's storage.
    """
    cdef Buckets g
    cdef double x_max = X[0], y_max = X[1]
    cdef Py_ssize_t i, c, bx, by
    cdef vector[Py_ssize_t] cell
    cdef vector[Py_ssize_t] fill
    g.x0 = X[0]
    g.y0 = X[1]
    for i in range(1, m):
        g.x0 = min(g.x0, X[2 * i])
        x_max = max(x_max, X[2 * i])
        g.y0 = min(g.y0, X[2 * i + 1])
        y_max = max(y_max, X[2 * i + 1])
    g.size = radius * (1.0 + 1e-9)  # 3x3 buckets cover every ball, rounding included
    g.nx = <Py_ssize_t>((x_max - g.x0) / g.size) + 1
    g.ny = <Py_ssize_t>((y_max - g.y0) / g.size) + 1
    while g.nx * g.ny > 4 * m + 4096:
        g.size *= 2.0
        g.nx = <Py_ssize_t>((x_max - g.x0) / g.size) + 1
        g.ny = <Py_ssize_t>((y_max - g.y0) / g.size) + 1
    cell.resize(m)
    heads.assign(g.nx * g.ny + 1, 0)
    for i in range(m):
        bx = min(<Py_ssize_t>((X[2 * i] - g.x0) / g.size), g.nx - 1)
        by = min(<Py_ssize_t>((X[2 * i + 1] - g.y0) / g.size), g.ny - 1)
        cell[i] = by * g.nx + bx
        heads[cell[i] + 1] += 1
    for c in range(g.nx * g.ny):
        heads[c + 1] += heads[c]
    fill.assign(heads.begin(), heads.end() - 1)
    order.resize(m)
    for i in range(m):  # in index order, so every bucket lists ascending indices
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    g.heads = heads.data()
    g.order = order.data()
    return g


cdef Py_ssize_t ball(const double* X, const Buckets* g, double radius, double qx, double qy,
                     Py_ssize_t* out) noexcept nogil:
    """Writes the indices of the points within ``radius`` of ``(qx, qy)`` to ``out``, ascending;
    returns how many there are."""
    cdef Py_ssize_t cx = <Py_ssize_t>floor((qx - g.x0) / g.size)
    cdef Py_ssize_t cy = <Py_ssize_t>floor((qy - g.y0) / g.size)
    cdef double r2 = radius * radius, dx, dy
    cdef Py_ssize_t n = 0, lo_x = max(cx - 1, 0), hi_x = min(cx + 1, g.nx - 1)
    cdef Py_ssize_t by, k, j, v, i
    if lo_x <= hi_x:
        for by in range(max(cy - 1, 0), min(cy + 1, g.ny - 1) + 1):
            # the buckets of one row are contiguous in ``order``
            for k in range(g.heads[by * g.nx + lo_x], g.heads[by * g.nx + hi_x + 1]):
                j = g.order[k]
                dx = X[2 * j] - qx
                dy = X[2 * j + 1] - qy
                if dx * dx + dy * dy <= r2:
                    out[n] = j
                    n += 1
    for i in range(1, n):  # insertion sort: balls hold few points
        v = out[i]
        k = i - 1
        while k >= 0 and out[k] > v:
            out[k + 1] = out[k]
            k -= 1
        out[k + 1] = v
    return n


cdef void converge(const double* X, Py_ssize_t m, double bandwidth, Py_ssize_t max_iter,
                   double stop, double* means, Py_ssize_t* counts) noexcept nogil:
    """Hill-climb every point as a seed (sklearn ``_mean_shift_single_seed``).

    Writes the final mean of each seed to ``means`` (m, 2) and to ``counts`` (m,) the number of
    points within ``bandwidth`` of its last-but-one position (sklearn's intensity; 0 drops it).
    """
    cdef vector[Py_ssize_t] heads, order, buf
    cdef Buckets g = bucket(X, m, bandwidth, heads, order)
    cdef Py_ssize_t s, k, n, completed
    cdef double mx, my, sx, sy, old_x, old_y
    buf.resize(m)
    for s in range(m):
        mx = X[2 * s]
        my = X[2 * s + 1]
        completed = 0
        while True:
            n = ball(X, &g, bandwidth, mx, my, buf.data())
            if n == 0:
                break
            sx = 0.0
            sy = 0.0
            for k in range(n):  # sequential sums in index order, as np.mean(axis=0) does
                sx += X[2 * buf[k]]
                sy += X[2 * buf[k] + 1]
            old_x = mx
            old_y = my
            mx = sx / n
            my = sy / n
            if sqrt((mx - old_x) * (mx - old_x) + (my - old_y) * (my - old_y)) < stop \
                    or completed == max_iter:
                break
            completed += 1
        means[2 * s] = mx
        means[2 * s + 1] = my
        counts[s] = n


cdef struct Key:
    double x
    double y
    Py_ssize_t seed


cdef bint key_less(const Key& a, const Key& b) noexcept nogil:
    """``(x, y, seed)`` ascending; seeds are unique, so the order is total."""
    if a.x != b.x:
        return a.x < b.x
    if a.y != b.y:
        return a.y < b.y
    return a.seed < b.seed


cdef vector[Py_ssize_t] rank(const double* means, const Py_ssize_t* counts, Py_ssize_t m) noexcept nogil:
    """sklearn's centre dictionary as seed indices, ranked by ``(intensity, centre)`` descending.

    Seeds with intensity 0 are dropped; equal centres collapse to one key whose intensity is the
    *last* seed's (dict assignment): order by ``(x, y, seed)``, keep the last of each run of equal
    centres, reverse (``x, y`` descending), then a stable counting sort by intensity, descending.
    """
    cdef vector[Key] keys
    cdef vector[Py_ssize_t] unique, slots, ranked
    cdef Key key
    cdef Py_ssize_t s, i, u, c, top = 0
    for s in range(m):
        if counts[s] > 0:
            key.x = means[2 * s]
            key.y = means[2 * s + 1]
            key.seed = s
            keys.push_back(key)
    sort(keys.begin(), keys.end(), key_less)
    for i in range(<Py_ssize_t>keys.size() - 1, -1, -1):
        if i == <Py_ssize_t>keys.size() - 1 or keys[i].x != keys[i + 1].x or keys[i].y != keys[i + 1].y:
            unique.push_back(keys[i].seed)
            top = max(top, counts[keys[i].seed])
    slots.assign(top + 2, 0)
    for u in unique:
        slots[top - counts[u] + 1] += 1
    for c in range(top + 1):
        slots[c + 1] += slots[c]
    ranked.resize(unique.size())
    for u in unique:
        ranked[slots[top - counts[u]]] = u
        slots[top - counts[u]] += 1
    return ranked


cdef void suppress(const double* centres, Py_ssize_t k, double bandwidth,
                   unsigned char* keep) noexcept nogil:
    """Walk the ranked centres; each kept one removes the later ones within ``bandwidth``."""
    cdef vector[Py_ssize_t] heads, order, buf
    cdef Buckets g = bucket(centres, k, bandwidth, heads, order)
    cdef Py_ssize_t i, j, n
    buf.resize(k)
    for i in range(k):
        keep[i] = 1
    for i in range(k):
        if keep[i]:
            n = ball(centres, &g, bandwidth, centres[2 * i], centres[2 * i + 1], buf.data())
            for j in range(n):
                keep[buf[j]] = 0
            keep[i] = 1


def mean_shift(const double[:, ::1] X, double bandwidth, Py_ssize_t max_iter, double stop):
    """Flat-kernel mean shift of ``X`` (M >= 1, 2) with every point a seed.

    Args:
        X: (M, 2) points [m].
        bandwidth: kernel radius [m].
        max_iter: iteration cap per seed.
        stop: a seed has converged when it moves less than this [m].

    Returns:
        ``(centres, intensities)``: (k, 2) float64 centres [m] strongest first, (k,) int64 counts.
    """
    cdef Py_ssize_t m = X.shape[0], k, i, j
    if m == 0 or X.shape[1] != 2:
        raise ValueError(f"mean_shift needs (M >= 1, 2) points, got shape ({m}, {X.shape[1]})")
    cdef vector[double] means, centres
    cdef vector[Py_ssize_t] counts, ranked
    cdef vector[unsigned char] keep
    means.resize(2 * m)
    counts.resize(m)
    with nogil:
        converge(&X[0, 0], m, bandwidth, max_iter, stop, means.data(), counts.data())
        ranked = rank(means.data(), counts.data(), m)
        k = ranked.size()
        centres.resize(2 * k)
        for i in range(k):
            centres[2 * i] = means[2 * ranked[i]]
            centres[2 * i + 1] = means[2 * ranked[i] + 1]
        keep.resize(k)
        if k > 0:
            suppress(centres.data(), k, bandwidth, keep.data())
    cdef Py_ssize_t n_kept = 0
    for i in range(k):
        n_kept += keep[i]
    out_arr = np.empty((n_kept, 2), dtype=np.float64)
    counts_arr = np.empty(n_kept, dtype=np.int64)
    cdef double[:, ::1] out = out_arr
    cdef cnp.int64_t[::1] out_counts = counts_arr
    j = 0
    for i in range(k):
        if keep[i]:
            out[j, 0] = centres[2 * i]
            out[j, 1] = centres[2 * i + 1]
            out_counts[j] = counts[ranked[i]]
            j += 1
    return out_arr, counts_arr


def near_obstacle(const signed char[:, ::1] grid, double ox, double oy, double res,
                  const double[:, ::1] points, const cnp.int64_t[:, ::1] offsets):
    """(k,) bool: an occupied cell of ``grid`` lies at one of ``offsets`` from the point's cell.

    Args:
        grid: (rows, cols) int8 map; cell ``(floor((y - oy) / res), floor((x - ox) / res))``.
        ox: origin x [m].
        oy: origin y [m].
        res: cell size [m].
        points: (k, 2) points [m].
        offsets: (n, 2) cell offsets ``(drow, dcol)``.

    Returns:
        (k,) bool; True also for points off the grid (the costmap reads 100 there).
    """
    cdef Py_ssize_t rows = grid.shape[0], cols = grid.shape[1], n = points.shape[0]
    cdef Py_ssize_t k, m, r0, c0, r, c
    if points.shape[1] != 2 or offsets.shape[1] != 2:
        raise ValueError("points and offsets must have two columns")
    out_arr = np.zeros(n, dtype=np.bool_)
    cdef unsigned char[::1] out = out_arr.view(np.uint8)
    with nogil:
        for k in range(n):
            r0 = <Py_ssize_t>floor((points[k, 1] - oy) / res)
            c0 = <Py_ssize_t>floor((points[k, 0] - ox) / res)
            if r0 < 0 or r0 >= rows or c0 < 0 or c0 >= cols:
                out[k] = 1  # outside the costmap array reads 100
                continue
            for m in range(offsets.shape[0]):
                r = r0 + offsets[m, 0]
                c = c0 + offsets[m, 1]
                if 0 <= r < rows and 0 <= c < cols and grid[r, c] == OCCUPIED:
                    out[k] = 1
                    break
    return out_arr
