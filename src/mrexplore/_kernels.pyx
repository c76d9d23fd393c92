# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
# distutils: language = c++
"""Compiled hot kernels: lidar ray casting, scan integration, grid Dijkstra, the global costmap.

Compiled ahead of time (Cython) rather than just in time, so a short run does not pay a JIT
start-up cost. Each kernel has a plain, slow reference twin in ``tests/reference.py`` that the tests
compare it with on seeded random scenes. Public wrappers with docstrings live in
:mod:`mrexplore.sim.raycast`, :mod:`mrexplore.robot.mapping` and :mod:`mrexplore.robot.planning`.

All positions are in *cell units* here: ``(px, py) = ((x - origin_x) / res, (y - origin_y) / res)``,
so cell ``(row, col) = (floor(py), floor(px))``.
"""

import numpy as np

cimport numpy as cnp
from libc.math cimport INFINITY, cos, fabs, floor, frexp, hypot, ldexp, sin, sqrt
from libcpp.algorithm cimport sort
from libcpp.pair cimport pair
from libcpp.queue cimport priority_queue
from libcpp.vector cimport vector

cnp.import_array()

# A jump of the distance-field march is only taken when the clearance exceeds this many cells;
# below it the exact cell walk takes over (the walk is cheaper than re-seeding the march).
cdef double MARCH_MIN = 2.5


cdef inline double first_boundary(double p, double d) noexcept nogil:
    """Ray parameter to the first cell boundary of coordinate ``p`` moving with speed ``d``."""
    if d > 0:
        return (floor(p) + 1.0 - p) / d
    if d < 0:
        return (floor(p) - p) / d
    return INFINITY


cdef double cast_one(const unsigned char* blocked, const float* clear, Py_ssize_t rows,
                     Py_ssize_t cols, double px, double py, double dx, double dy,
                     double t_max) noexcept nogil:
    """Ray parameter [cells] at which the ray first enters a blocked cell, or INFINITY."""
    cdef double t = 0.0, t_x, t_y, dt_x, dt_y, x, y, jump
    cdef Py_ssize_t row, col, idx
    cdef int step_c = 1 if dx > 0 else -1
    cdef int step_r = 1 if dy > 0 else -1
    cdef Py_ssize_t step_i = step_r * cols
    dt_x = fabs(1.0 / dx) if dx != 0 else INFINITY
    dt_y = fabs(1.0 / dy) if dy != 0 else INFINITY
    row = <Py_ssize_t>floor(py)
    col = <Py_ssize_t>floor(px)
    if row < 0 or row >= rows or col < 0 or col >= cols:
        return INFINITY
    idx = row * cols + col
    if blocked[idx]:
        return 0.0
    while True:
        # 1. open space: jump by the clearance, which no blocked cell lies within
        jump = clear[idx]
        if jump > MARCH_MIN:
            t += jump - 1.5
            if t > t_max:
                return INFINITY
            x = px + t * dx
            y = py + t * dy
            if x < 0 or y < 0:
                return INFINITY
            row = <Py_ssize_t>y  # truncation = floor for y >= 0
            col = <Py_ssize_t>x
            if row >= rows or col >= cols:
                return INFINITY
            idx = row * cols + col
            continue
        # 2. near walls: the exact cell walk from the current point
        x = px + t * dx
        y = py + t * dy
        t_x = t + first_boundary(x, dx)
        t_y = t + first_boundary(y, dy)
        while True:
            if t_x < t_y:
                t = t_x
                col += step_c
                idx += step_c
                t_x += dt_x
                if col < 0 or col >= cols:
                    return INFINITY
            elif t_y < t_x:
                t = t_y
                row += step_r
                idx += step_i
                t_y += dt_y
                if row < 0 or row >= rows:
                    return INFINITY
            else:
                # 3. exact corner: both side cells close the diagonal gap
                t = t_x
                if t > t_max:
                    return INFINITY
                if 0 <= col + step_c < cols and blocked[idx + step_c]:
                    return t
                if 0 <= row + step_r < rows and blocked[idx + step_i]:
                    return t
                col += step_c
                row += step_r
                idx += step_c + step_i
                t_x += dt_x
                t_y += dt_y
                if row < 0 or row >= rows or col < 0 or col >= cols:
                    return INFINITY
            if blocked[idx]:
                return t if t <= t_max else INFINITY
            if t > t_max:
                return INFINITY
            if clear[idx] > MARCH_MIN + 1.0:
                break


def cast_rays(const unsigned char[:, ::1] blocked, const float[:, ::1] clear, double px,
              double py, const double[::1] angles, double t_max):
    """Ray parameters [cells] to the first blocked cell for each beam (``inf``: none)."""
    cdef Py_ssize_t i, n = angles.shape[0]
    cdef Py_ssize_t rows = blocked.shape[0], cols = blocked.shape[1]
    if clear.shape[0] != rows or clear.shape[1] != cols:
        raise ValueError("blocked and clear grids differ in shape")
    out = np.empty(n, dtype=np.float64)
    cdef double[::1] res = out
    cdef const unsigned char* bp = &blocked[0, 0]
    cdef const float* cp = &clear[0, 0]
    with nogil:
        for i in range(n):
            res[i] = cast_one(bp, cp, rows, cols, px, py, cos(angles[i]), sin(angles[i]), t_max)
    return out


# Entry parameters within this many cells before the measured range count as "at" the range.
cdef double AT_RANGE = 1e-9


cdef void integrate_beam(float* lp, Py_ssize_t rows, Py_ssize_t cols, double px, double py,
                         double dx, double dy, double r, bint hit, double extension, double l_hit,
                         double l_miss, double l_clamp) noexcept nogil:
    """One beam of :func:`integrate_scan` (``r`` finite, [cells]; direction ``(dx, dy)``)."""
    cdef Py_ssize_t row = <Py_ssize_t>floor(py), col = <Py_ssize_t>floor(px), idx, step_i
    cdef Py_ssize_t left_c, left_r
    cdef int step_c, step_r
    cdef double t_x, t_y, dt_x, dt_y, value, t_cur, t_next, r_lo, r_hi
    cdef float old
    step_c = 1 if dx > 0 else -1
    step_r = 1 if dy > 0 else -1
    step_i = step_r * cols
    idx = row * cols + col
    t_x = first_boundary(px, dx)
    t_y = first_boundary(py, dy)
    dt_x = fabs(1.0 / dx) if dx != 0 else INFINITY
    dt_y = fabs(1.0 / dy) if dy != 0 else INFINITY
    t_cur = 0.0
    r_lo = r - AT_RANGE if hit else INFINITY
    r_hi = r + extension if hit else r
    if not (0 <= row < rows and 0 <= col < cols):
        return
    # cells left before the walk would leave the grid, per axis: one integer test per
    # step instead of four bounds checks
    left_c = cols - 1 - col if step_c > 0 else col
    left_r = rows - 1 - row if step_r > 0 else row
    while True:
        old = lp[idx]
        if old != old:  # never observed
            old = 0.0
        t_next = t_x if t_x < t_y else t_y
        if (t_cur >= r_lo and t_cur > 0.0) or t_next > r_hi:
            if hit:
                value = old + l_hit
                lp[idx] = value if value < l_clamp else l_clamp
            return
        value = old - l_miss
        lp[idx] = value if value > -l_clamp else -l_clamp
        t_cur = t_next
        if t_x < t_y:
            if left_c == 0:
                return
            left_c -= 1
            idx += step_c
            t_x += dt_x
        elif t_y < t_x:
            if left_r == 0:
                return
            left_r -= 1
            idx += step_i
            t_y += dt_y
        else:
            if left_c == 0 or left_r == 0:
                return
            left_c -= 1
            left_r -= 1
            idx += step_c + step_i
            t_x += dt_x
            t_y += dt_y


def integrate_scan(float[:, ::1] logodds, double px, double py, const double[::1] angles,
                   const double[::1] ranges, const unsigned char[::1] marks, double extension,
                   double l_hit, double l_miss, double l_clamp):
    """Add one scan to a log-odds grid in place; ``nan`` marks a cell never observed.

    ``ranges[i]`` is beam i's measured range [cells] (``inf`` or ``nan``: skip the beam). A beam
    with ``marks[i]`` set has a hit: it goes to the first cell the beam enters within ``[range,
    range + extension]`` (so range noise does not put it in the free cell before a wall), else to
    the cell holding the end point; every cell the beam passes through before that cell gets
    ``-l_miss``, that cell ``+l_hit``. A beam without a mark only frees the cells before the one
    holding its end point (gmapping's truncated reading). Values are clamped to ``[-l_clamp,
    l_clamp]``; a ``nan`` cell starts from 0.
    """
    cdef Py_ssize_t rows = logodds.shape[0], cols = logodds.shape[1], i
    cdef float* lp = &logodds[0, 0]
    with nogil:
        for i in range(angles.shape[0]):
            if ranges[i] < INFINITY:
                integrate_beam(lp, rows, cols, px, py, cos(angles[i]), sin(angles[i]), ranges[i],
                               marks[i] != 0, extension, l_hit, l_miss, l_clamp)


def integrate_readings(float[:, ::1] logodds, double px, double py, const double[::1] angles,
                       const double[::1] ranges, double resolution, double sensor_max,
                       double max_range, double used_range, double extension, double l_hit,
                       double l_miss, double l_clamp, double[::1] length):
    """:func:`mrexplore.robot.mapping.gmapping_readings` and :func:`integrate_scan` in one pass.

    ``ranges`` are the measured ranges [m] (``inf``: no return); ``length`` (float64, same size)
    receives each beam's integrated length [m] (``inf``: skipped), the same floats as
    ``gmapping_readings``; the walk gets ``length / resolution`` [cells] and the mark
    ``reported < used_range``.
    """
    cdef Py_ssize_t rows = logodds.shape[0], cols = logodds.shape[1], i
    cdef float* lp = &logodds[0, 0]
    cdef double reported, r
    cdef bint skipped
    if ranges.shape[0] != angles.shape[0] or length.shape[0] != angles.shape[0]:
        raise ValueError("angles, ranges and length differ in size")
    with nogil:
        for i in range(angles.shape[0]):
            reported = ranges[i]
            if reported == INFINITY or reported == -INFINITY:
                reported = sensor_max
            skipped = not (reported <= max_range) or reported == 0.0
            if skipped:
                length[i] = INFINITY
                continue
            r = reported if reported <= used_range else used_range
            length[i] = r
            r = r / resolution
            if r < INFINITY:
                integrate_beam(lp, rows, cols, px, py, cos(angles[i]), sin(angles[i]), r,
                               reported < used_range, extension, l_hit, l_miss, l_clamp)


def end_box(double sx, double sy, const double[::1] length, const double[::1] dx,
            const double[::1] dy):
    """``(xmin, ymin, xmax, ymax)`` [m] of the sensor ``(sx, sy)`` and the end points
    ``sx + length * dx``, ``sy + length * dy`` of the beams of finite ``length``."""
    cdef Py_ssize_t i
    cdef double x, y, x0 = sx, y0 = sy, x1 = sx, y1 = sy
    if dx.shape[0] != length.shape[0] or dy.shape[0] != length.shape[0]:
        raise ValueError("length and directions differ in size")
    with nogil:
        for i in range(length.shape[0]):
            if not (fabs(length[i]) < INFINITY):
                continue
            x = sx + length[i] * dx[i]
            y = sy + length[i] * dy[i]
            if x < x0:
                x0 = x
            if x > x1:
                x1 = x
            if y < y0:
                y0 = y
            if y > y1:
                y1 = y
    return x0, y0, x1, y1


ctypedef pair[double, Py_ssize_t] Entry

# the 8-connected searches' neighbours (row, col offsets) and step lengths [cells], in the order
# they are relaxed (dijkstra, plan_cells and nearest_in_labels share them)
cdef int _DR[8]
cdef int _DC[8]
cdef double _STEP[8]
_DR[:] = [-1, -1, -1, 0, 0, 1, 1, 1]
_DC[:] = [-1, 0, 1, -1, 1, -1, 0, 1]
_STEP[:] = [sqrt(2.0), 1.0, sqrt(2.0), 1.0, 1.0, sqrt(2.0), 1.0, sqrt(2.0)]


def dijkstra(const double[:, ::1] cost, Py_ssize_t start_r, Py_ssize_t start_c, Py_ssize_t goal_r,
             Py_ssize_t goal_c, const int[:, ::1] labels, int max_labels):
    """8-connected shortest paths; see :func:`mrexplore.robot.planning.dijkstra`."""
    cdef Py_ssize_t rows = cost.shape[0], cols = cost.shape[1]
    dist_arr = np.full((rows, cols), np.inf)
    parent_arr = np.full(rows * cols, -1, dtype=np.int64)
    done_arr = np.zeros((rows, cols), dtype=np.uint8)
    cdef int n_labels = max_labels > 0 and labels.shape[0] == rows and labels.shape[1] == cols
    seen_arr = np.zeros(int(np.max(labels)) + 1 if n_labels else 1, dtype=np.uint8)
    cdef double[:, ::1] dist = dist_arr
    cdef long long[::1] parent = parent_arr
    cdef unsigned char[:, ::1] done = done_arr
    cdef unsigned char[::1] seen = seen_arr
    cdef int k, lab, n_seen = 0
    cdef Py_ssize_t r, c, nr, nc, flat
    cdef double d, nd, w
    cdef priority_queue[Entry] queue
    dist[start_r, start_c] = 0.0
    queue.push(Entry(-0.0, start_r * cols + start_c))
    with nogil:
        while not queue.empty():
            d = -queue.top().first
            flat = queue.top().second
            queue.pop()
            r = flat // cols
            c = flat - r * cols
            if done[r, c]:
                continue
            done[r, c] = 1
            if r == goal_r and c == goal_c:
                break
            if n_labels:
                lab = labels[r, c]
                if lab > 0 and not seen[lab]:
                    seen[lab] = 1
                    n_seen += 1
                    if n_seen >= max_labels:
                        break
            for k in range(8):
                nr = r + _DR[k]
                nc = c + _DC[k]
                if nr < 0 or nr >= rows or nc < 0 or nc >= cols or done[nr, nc]:
                    continue
                w = cost[nr, nc]
                if not (w < INFINITY):
                    continue
                nd = d + w * _STEP[k]
                if nd < dist[nr, nc]:
                    dist[nr, nc] = nd
                    parent[nr * cols + nc] = flat
                    queue.push(Entry(-nd, nr * cols + nc))
    return dist_arr, parent_arr


# Stands for "no feature" in the distance transform: finite, so the parabola arithmetic stays
# defined, and far beyond any squared distance on a real grid (1e10 cells across).
cdef double FAR = 1e20


cdef void edt_1d(const double* f, Py_ssize_t n, double* d, Py_ssize_t* v, double* z) noexcept nogil:
    """Squared distance transform of one line (Felzenszwalb & Huttenlocher 2012).

    Cells at ``FAR`` (no feature) add no parabola: a line without features stays at ``FAR``.
    """
    cdef Py_ssize_t q, k = 0, first = 0
    cdef double s
    while first < n and f[first] >= FAR:
        first += 1
    if first == n:
        for q in range(n):
            d[q] = FAR
        return
    v[0] = first
    z[0] = -INFINITY
    z[1] = INFINITY
    for q in range(first + 1, n):
        if f[q] >= FAR:
            continue
        s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
        while s <= z[k]:
            k -= 1
            s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
        k += 1
        v[k] = q
        z[k] = s
        z[k + 1] = INFINITY
    k = 0
    for q in range(n):
        while z[k + 1] < q:
            k += 1
        d[q] = (q - v[k]) * (q - v[k]) + f[v[k]]


def distance_to(const unsigned char[:, ::1] feature):
    """float64 (rows, cols): Euclidean distance [cells] from each cell centre to the nearest
    feature cell centre (``inf`` where there is none)."""
    cdef Py_ssize_t rows = feature.shape[0], cols = feature.shape[1], r, c
    cdef Py_ssize_t n = rows if rows > cols else cols
    out = np.empty((rows, cols), dtype=np.float64)
    cdef double[:, ::1] g = out
    f_arr = np.empty(n, dtype=np.float64)
    d_arr = np.empty(n, dtype=np.float64)
    z_arr = np.empty(n + 2, dtype=np.float64)
    v_arr = np.empty(n, dtype=np.intp)
    cdef double[::1] f = f_arr
    cdef double[::1] d = d_arr
    cdef double[::1] z = z_arr
    cdef Py_ssize_t[::1] v = v_arr
    with nogil:
        for c in range(cols):  # 1. along columns
            for r in range(rows):
                f[r] = 0.0 if feature[r, c] else FAR
            edt_1d(&f[0], rows, &d[0], &v[0], &z[0])
            for r in range(rows):
                g[r, c] = d[r]
        for r in range(rows):  # 2. along rows, over the column results
            for c in range(cols):
                f[c] = g[r, c]
            edt_1d(&f[0], cols, &d[0], &v[0], &z[0])
            for c in range(cols):
                g[r, c] = sqrt(d[c]) if d[c] < FAR / 2 else INFINITY
    return out


def frontier_labels(const signed char[:, ::1] grid, int min_size):
    """:func:`mrexplore.robot.frontiers.frontier_clusters` in three passes: the frontier cells
    (free, 0, with a 4-neighbour on the grid that is unknown, -1), their :func:`label8` labels,
    and the clusters of fewer than ``min_size`` cells dropped and the rest numbered again in
    order (only when any is dropped). Returns ``(labels int32, n)``."""
    cdef Py_ssize_t rows = grid.shape[0], cols = grid.shape[1], r, c
    cdef int n, k, lab
    cdef vector[long long] sizes
    cdef vector[int] renumber
    mask_arr = np.zeros((rows, cols), dtype=np.uint8)
    cdef unsigned char[:, ::1] mask = mask_arr
    with nogil:
        for r in range(rows):
            for c in range(cols):
                if grid[r, c] == 0 and (
                        (r > 0 and grid[r - 1, c] == -1) or (r + 1 < rows and grid[r + 1, c] == -1)
                        or (c > 0 and grid[r, c - 1] == -1)
                        or (c + 1 < cols and grid[r, c + 1] == -1)):
                    mask[r, c] = 1
    labels_arr, n = label8(mask_arr)
    if n == 0:
        return labels_arr, 0
    cdef int[:, ::1] labels = labels_arr
    sizes.assign(n + 1, 0)
    renumber.assign(n + 1, 0)
    with nogil:
        for r in range(rows):
            for c in range(cols):
                sizes[labels[r, c]] += 1
        k = 0
        for lab in range(1, n + 1):
            if sizes[lab] >= min_size:
                k += 1
                renumber[lab] = k
        if k < n:
            for r in range(rows):
                for c in range(cols):
                    labels[r, c] = renumber[labels[r, c]]
    return labels_arr, k


def label8(const unsigned char[:, ::1] mask):
    """8-connected components of ``mask``: (int32 labels 1..n in raster order of first cell, n)."""
    cdef Py_ssize_t rows = mask.shape[0], cols = mask.shape[1], r, c, rr, cc, top, flat
    labels_arr = np.zeros((rows, cols), dtype=np.int32)
    stack_arr = np.empty(rows * cols + 1, dtype=np.intp)
    cdef int[:, ::1] labels = labels_arr
    cdef Py_ssize_t[::1] stack = stack_arr
    cdef int n = 0, a, b
    with nogil:
        for r in range(rows):
            for c in range(cols):
                if not mask[r, c] or labels[r, c]:
                    continue
                n += 1
                labels[r, c] = n
                top = 0
                stack[0] = r * cols + c
                while top >= 0:
                    flat = stack[top]
                    top -= 1
                    rr = flat // cols
                    cc = flat - rr * cols
                    for a in range(-1, 2):
                        for b in range(-1, 2):
                            if 0 <= rr + a < rows and 0 <= cc + b < cols:
                                if mask[rr + a, cc + b] and not labels[rr + a, cc + b]:
                                    labels[rr + a, cc + b] = n
                                    top += 1
                                    stack[top] = (rr + a) * cols + cc + b
    return labels_arr, n


def navfn_costmap(const signed char[:, ::1] grid, const double[::1] known_by_d2,
                  const double[::1] unknown_by_d2, int reach):
    """The global costmap (:func:`mrexplore.robot.planning.costmap`) from tables by squared
    distance: ``out[r, c]`` = ``known_by_d2[d2]`` (``unknown_by_d2`` for an unknown cell, -1),
    where ``d2`` [cells^2] is the squared distance from the cell centre to the nearest occupied
    (100) cell centre, exact up to ``reach * reach``; beyond it (or with no occupied cell) the
    tables' last entry, index ``reach * reach + 1``.

    Per row the distance to the nearest occupied cell of the row (capped past ``reach``), then per
    cell the least ``dr^2 + h^2`` over the rows within ``reach``: a nearest cell within ``reach``
    is always among them, and every candidate is a true distance.
    """
    cdef int ny = grid.shape[0], nx = grid.shape[1], r, c, dr, last, cap = reach + 1, lo, hi, q, q2
    cdef int far = reach * reach + 1
    cdef vector[int] hsq, best
    cdef const signed char* g = &grid[0, 0]
    out = np.empty((ny, nx), dtype=np.float64)
    cdef double[:, ::1] o = out
    cdef double* dst = &o[0, 0]
    cdef const int* hp
    cdef int* bp
    with nogil:
        hsq.resize(<size_t>nx * ny)
        best.resize(nx)
        for r in range(ny):  # 1. squared row distances, capped (cap^2 > reach^2)
            last = -cap - nx
            for c in range(nx):
                if g[r * nx + c] == 100:
                    last = c
                q = c - last
                hsq[r * nx + c] = q if q < cap else cap
            last = 2 * nx + cap
            for c in range(nx - 1, -1, -1):
                if g[r * nx + c] == 100:
                    last = c
                q = last - c
                if q < hsq[r * nx + c]:
                    hsq[r * nx + c] = q
            for c in range(nx):
                q = hsq[r * nx + c]
                hsq[r * nx + c] = q * q
        bp = &best[0]
        for r in range(ny):  # 2. least over the rows within reach, then the tables
            for c in range(nx):
                bp[c] = far
            lo = r - reach if r >= reach else 0
            hi = r + reach if r + reach < ny else ny - 1
            for q in range(lo, hi + 1):
                dr = (q - r) * (q - r)
                hp = &hsq[q * nx]
                for c in range(nx):  # a branch-free minimum: the compiler vectorises it
                    q2 = dr + hp[c]
                    bp[c] = q2 if q2 < bp[c] else bp[c]
            for c in range(nx):
                q = bp[c] if bp[c] < far else far
                dst[r * nx + c] = unknown_by_d2[q] if g[r * nx + c] == -1 else known_by_d2[q]
    return out


def min_disc_ranges(double[::1] ranges, const double[::1] dx, const double[::1] dy, double sx,
                    double sy, const double[:, ::1] discs):
    """``ranges[i]`` = min(``ranges[i]``, the range [m] along beam i (unit direction ``(dx[i],
    dy[i])``) from ``(sx, sy)`` to the nearest disc ``(x, y, radius)`` of ``discs`` (k, 3)), in
    place: :func:`mrexplore.sim.raycast.cast_discs`'s arithmetic, operation for operation."""
    cdef Py_ssize_t i, j, n = ranges.shape[0], k = discs.shape[0]
    cdef double fx, fy, b, c, disc, t, root
    with nogil:
        for j in range(k):
            fx = sx - discs[j, 0]
            fy = sy - discs[j, 1]
            c = fx * fx + fy * fy - discs[j, 2] * discs[j, 2]
            if not c > 0.0:  # the origin inside the disc: not seen
                continue
            for i in range(n):
                b = dx[i] * fx + dy[i] * fy
                disc = b * b - c
                if not disc >= 0.0:
                    continue
                root = sqrt(disc)
                t = -b - root
                if t >= 0.0 and t < ranges[i]:
                    ranges[i] = t


def threshold_into(const float[:, :] logodds, signed char[:, :] out):
    """``out`` = :func:`mrexplore.robot.mapping.threshold_map` of ``logodds`` (same shape, any
    strides): -1 where ``nan`` (never observed), 100 where > 0, else 0, in one pass."""
    cdef Py_ssize_t rows = logodds.shape[0], cols = logodds.shape[1], r, c
    cdef float v
    with nogil:
        for r in range(rows):
            for c in range(cols):
                v = logodds[r, c]
                out[r, c] = -1 if v != v else (100 if v > 0.0 else 0)


def cluster_cells(const unsigned char[:, ::1] frontier, int rad):
    """:func:`mrexplore.strategies.cfe.detect.cluster_frontier_cells`, compiled: the same seeds
    (column-major), windows, visiting and stack order (the top popped after each expansion).

    Returns:
        ``(cells, starts)``: int64 (n, 2) ``(row, col)`` of every cluster in turn, and int64
        (k + 1,) where cluster i is ``cells[starts[i]:starts[i + 1]]``.
    """
    cdef int rows = frontier.shape[0], cols = frontier.shape[1], r, c, rr, cc, r0, r1, c0, c1, sr, sc
    cdef vector[unsigned char] remaining, visited
    cdef vector[int] stack, members
    cdef vector[cnp.int64_t] starts, seeds
    cdef size_t first_new, i, seed
    with nogil:
        remaining.resize(rows * cols)
        visited.assign(rows * cols, 0)
        for r in range(rows):
            for c in range(cols):
                remaining[r * cols + c] = frontier[r, c]
                if frontier[r, c]:
                    seeds.push_back(<cnp.int64_t>c * rows + r)
        # the frontier cells in column-major order: the scan's seeds without a strided pass
        sort(seeds.begin(), seeds.end())
        starts.push_back(0)
        for seed in range(seeds.size()):
            sc = <int>(seeds[seed] // rows)
            sr = <int>(seeds[seed] - <cnp.int64_t>sc * rows)
            if not remaining[sr * cols + sc]:
                continue
            remaining[sr * cols + sc] = 0
            stack.clear()
            stack.push_back(sr * cols + sc)
            while stack.size():
                r = stack.back() // cols
                c = stack.back() - r * cols
                r0 = r - rad if r - rad > 1 else 1
                r1 = r + rad if r + rad < rows - 2 else rows - 2
                c0 = c - rad if c - rad > 1 else 1
                c1 = c + rad if c + rad < cols - 2 else cols - 2
                if r1 > r0 and c1 > c0:
                    first_new = stack.size()
                    for cc in range(c0, c1):
                        for rr in range(r0, r1):
                            if frontier[rr, cc] and not visited[rr * cols + cc]:
                                stack.push_back(rr * cols + cc)
                                members.push_back(rr * cols + cc)
                                remaining[rr * cols + cc] = 0
                    for rr in range(r0, r1):
                        for cc in range(c0, c1):
                            visited[rr * cols + cc] = 1
                stack.pop_back()
            starts.push_back(members.size())
    cells = np.empty((members.size(), 2), dtype=np.int64)
    starts_arr = np.empty(starts.size(), dtype=np.int64)
    cdef cnp.int64_t[:, ::1] out = cells
    cdef cnp.int64_t[::1] so = starts_arr
    for i in range(members.size()):
        out[i, 0] = members[i] // cols
        out[i, 1] = members[i] % cols
    for i in range(starts.size()):
        so[i] = starts[i]
    return cells, starts_arr


# the searches' state (plan_cells, nearest_in_labels), kept between calls so that a search
# touches only the cells it reaches: a cell's entry is valid when its stamp is the current
# search's (no whole-grid fill). Not shared between threads: the searches hold the GIL.
cdef vector[double] _plan_dist
cdef vector[cnp.int64_t] _plan_parent
cdef vector[unsigned int] _plan_seen  # stamp: dist and parent hold this search's values
cdef vector[unsigned int] _plan_done  # stamp: settled in this search
cdef vector[unsigned char] _flags  # nearest_in_labels' per-call cell flags, cleared after it
cdef unsigned int _plan_stamp = 0
cdef unsigned char COST_ONE = 1
cdef unsigned char EXCLUDED = 2


cdef unsigned int _search_stamp(Py_ssize_t n):
    """The kept state sized for ``n`` cells, and a new search's stamp."""
    global _plan_stamp
    cdef Py_ssize_t i
    if <Py_ssize_t>_plan_seen.size() < n:
        _plan_dist.resize(n)
        _plan_parent.resize(n)
        _plan_seen.assign(n, 0)
        _plan_done.assign(n, 0)
        _flags.assign(n, 0)
    _plan_stamp += 1
    if _plan_stamp == 0:  # the stamps wrapped round: start them afresh
        for i in range(<Py_ssize_t>_plan_seen.size()):
            _plan_seen[i] = 0
            _plan_done[i] = 0
        _plan_stamp = 1
    return _plan_stamp


def nearest_in_labels(const double[:, ::1] cost, Py_ssize_t start_r, Py_ssize_t start_c,
                      const int[:, ::1] labels, int max_labels, int top=-1,
                      const cnp.int64_t[::1] cost_one=None, const cnp.int64_t[::1] excluded=None):
    """:func:`dijkstra` from the start, stopped once ``max_labels`` labels are settled, then for
    each label the reached cell (finite cost, settled or not) of least cost, ties to the lower
    flat index: what ``nearest`` reads from the whole-grid result, from the cells the search
    touched only (the search state is :func:`plan_cells`', kept between calls and stamped, so
    no whole-grid array is filled; runs with the GIL held).

    A cell's label counts as 0 where its cost is not finite and at the flat indices
    ``excluded``; the cells ``cost_one`` (flat indices) cost 1.0 whatever ``cost`` says (the
    copy of ``cost`` and ``labels`` that nearest would otherwise modify). ``top``: the largest
    label (-1: read from ``labels``).

    Returns:
        ``(cost, label, flat)``: float64, int64, int64 (k,), one entry per reached label, by label.
    """
    cdef Py_ssize_t rows = cost.shape[0], cols = cost.shape[1], i, m
    cdef vector[unsigned char] seen
    cdef vector[Py_ssize_t] touched, best
    cdef int k, lab, n_seen = 0, n_out = 0
    cdef Py_ssize_t r, c, nr, nc, flat, nflat
    cdef double d, nd, w
    cdef unsigned int stamp
    cdef priority_queue[Entry] queue
    if top < 0:
        top = int(np.max(labels)) if labels.size else 0
    stamp = _search_stamp(rows * cols)
    if cost_one is not None:
        for i in range(cost_one.shape[0]):
            _flags[cost_one[i]] |= COST_ONE
    if excluded is not None:
        for i in range(excluded.shape[0]):
            _flags[excluded[i]] |= EXCLUDED
    seen.assign(top + 1, 0)
    flat = start_r * cols + start_c
    _plan_dist[flat] = 0.0
    _plan_seen[flat] = stamp
    touched.push_back(flat)
    queue.push(Entry(-0.0, flat))
    while not queue.empty():  # dijkstra's loop, recording each cell first reached
        d = -queue.top().first
        flat = queue.top().second
        queue.pop()
        if _plan_done[flat] == stamp:
            continue
        _plan_done[flat] = stamp
        r = flat // cols
        c = flat - r * cols
        if max_labels > 0:
            lab = _usable_label(cost, labels, flat, r, c)
            if lab > 0 and not seen[lab]:
                seen[lab] = 1
                n_seen += 1
                if n_seen >= max_labels:
                    break
        for k in range(8):
            nr = r + _DR[k]
            nc = c + _DC[k]
            nflat = nr * cols + nc
            if nr < 0 or nr >= rows or nc < 0 or nc >= cols or _plan_done[nflat] == stamp:
                continue
            w = 1.0 if _flags[nflat] & COST_ONE else cost[nr, nc]
            if not (w < INFINITY):
                continue
            nd = d + w * _STEP[k]
            if _plan_seen[nflat] != stamp:
                touched.push_back(nflat)
                _plan_seen[nflat] = stamp
                _plan_dist[nflat] = nd
                queue.push(Entry(-nd, nflat))
            elif nd < _plan_dist[nflat]:
                _plan_dist[nflat] = nd
                queue.push(Entry(-nd, nflat))
    best.assign(top + 1, -1)
    for i in range(<Py_ssize_t>touched.size()):
        flat = touched[i]
        lab = _usable_label(cost, labels, flat, flat // cols, flat % cols)
        if lab <= 0:
            continue
        m = best[lab]
        if m < 0:
            n_out += 1
            best[lab] = flat
        elif _plan_dist[flat] < _plan_dist[m] or (_plan_dist[flat] == _plan_dist[m] and flat < m):
            best[lab] = flat
    if cost_one is not None:  # the flags are clear again for the next call
        for i in range(cost_one.shape[0]):
            _flags[cost_one[i]] = 0
    if excluded is not None:
        for i in range(excluded.shape[0]):
            _flags[excluded[i]] = 0
    out_d = np.empty(n_out, dtype=np.float64)
    out_l = np.empty(n_out, dtype=np.int64)
    out_f = np.empty(n_out, dtype=np.int64)
    k = 0
    for lab in range(1, top + 1):
        if best[lab] >= 0:
            out_d[k] = _plan_dist[best[lab]]
            out_l[k] = lab
            out_f[k] = best[lab]
            k += 1
    return out_d, out_l, out_f


cdef inline int _usable_label(const double[:, ::1] cost, const int[:, ::1] labels, Py_ssize_t flat,
                              Py_ssize_t r, Py_ssize_t c) noexcept:
    """nearest_in_labels' label of a cell: 0 where excluded or not of finite cost."""
    cdef double w
    if _flags[flat] & EXCLUDED:
        return 0
    w = 1.0 if _flags[flat] & COST_ONE else cost[r, c]
    if not (fabs(w) < INFINITY):
        return 0
    return labels[r, c]


cdef inline int _abs_at(const signed char[:, ::1] grid, Py_ssize_t r, Py_ssize_t c) noexcept nogil:
    """``|value|`` of a cell, 1 (unknown) off the grid: the detector's padded image."""
    cdef int v
    if r < 0 or r >= grid.shape[0] or c < 0 or c >= grid.shape[1]:
        return 1
    v = grid[r, c]
    return v if v >= 0 else -v


cdef inline double _magnitude_at(const signed char[:, ::1] grid, Py_ssize_t r,
                                 Py_ssize_t c) noexcept nogil:
    """``|gx| + |gy|`` (the detector's Sobel, as :func:`cfe_detect_maps`) at one cell inside the
    grid."""
    cdef int gx = (_abs_at(grid, r - 1, c + 1) + 2 * _abs_at(grid, r, c + 1) + _abs_at(grid, r + 1, c + 1)) - (
        _abs_at(grid, r - 1, c - 1) + 2 * _abs_at(grid, r, c - 1) + _abs_at(grid, r + 1, c - 1))
    cdef int gy = (_abs_at(grid, r + 1, c - 1) + 2 * _abs_at(grid, r + 1, c) + _abs_at(grid, r + 1, c + 1)) - (
        _abs_at(grid, r - 1, c - 1) + 2 * _abs_at(grid, r - 1, c) + _abs_at(grid, r - 1, c + 1))
    return <double>((gx if gx >= 0 else -gx) + (gy if gy >= 0 else -gy))


cdef inline int _unknown_at(const signed char[:, ::1] grid, Py_ssize_t r, Py_ssize_t c) noexcept nogil:
    """How many of a cell's 8 neighbours are unknown (off the grid: unknown)."""
    cdef int n = 0, dr, dc
    cdef Py_ssize_t rr, cc
    for dr in range(-1, 2):
        for dc in range(-1, 2):
            if dr == 0 and dc == 0:
                continue
            rr = r + dr
            cc = c + dc
            if rr < 0 or rr >= grid.shape[0] or cc < 0 or cc >= grid.shape[1] or grid[rr, cc] == -1:
                n += 1
    return n


cdef inline double _walk_value(const signed char[:, ::1] grid, Py_ssize_t r, Py_ssize_t c) noexcept nogil:
    # off the map the C++ reads past its array; 0 never counts as a rise
    if r < 0 or r >= grid.shape[0] or c < 0 or c >= grid.shape[1]:
        return 0.0
    return _magnitude_at(grid, r, c)


def cfe_check(const signed char[:, ::1] grid, const cnp.int64_t[:, ::1] cells,
              const double[::1] angles, int walk_steps, double frontier_thres, double upper_thres,
              int unknown_thres):
    """CFE's filter check of centroids against one robot map (``cfe.filter.check_against_maps``
    for one map): the gradient walk and ``exclude`` of each centroid cell, reading the Sobel
    magnitude and unknown counts of :func:`cfe_detect_maps` only at the cells they visit.

    Args:
        cells: int64 (n, 2) ``(row, col)`` of each centroid on this map (may lie outside it).
        angles: float64 (n,) each centroid's gradient angle [rad].

    Returns:
        int8 (n,): 0 kept (also a cell outside the map), 1 dropped by the walk, 2 by ``exclude``
        (the codes of :func:`mrexplore.strategies.cfe.filter.gradient_walk` and ``excluded``).
    """
    cdef Py_ssize_t n = cells.shape[0], rows = grid.shape[0], cols = grid.shape[1], i, row, col, r, c
    cdef int count, best, sign
    cdef bint flipped, done
    cdef double dx, dy, raw_x, raw_y, previous, current, g
    out_arr = np.zeros(n, dtype=np.int8)
    cdef signed char[::1] out = out_arr
    with nogil:
        for i in range(n):
            row = cells[i, 0]
            col = cells[i, 1]
            if not (0 <= row < rows and 0 <= col < cols):
                continue  # a centroid outside this map passes its check (inMap)
            # gradient_walk
            dx = cos(angles[i])
            dy = sin(angles[i])
            raw_x = <double>col
            raw_y = <double>row
            r = row
            c = col
            count = 0
            best = 0
            sign = 1
            flipped = False
            previous = 0.0
            done = False
            while 0 <= r < rows and 0 <= c < cols:
                if _walk_value(grid, r, c) > upper_thres:
                    out[i] = 1
                    done = True
                    break
                if flipped and count == walk_steps:
                    r = row + <Py_ssize_t>(<double>(sign * best) * dy)
                    c = col + <Py_ssize_t>(<double>(sign * best) * dx)
                    break
                if count == walk_steps:
                    flipped = True
                    count = 0
                    sign = -1
                    raw_x = <double>col
                    raw_y = <double>row
                raw_x += sign * dx
                raw_y += sign * dy
                c = <Py_ssize_t>raw_x
                r = <Py_ssize_t>raw_y
                count += 1
                current = _walk_value(grid, r, c)
                if current > previous:
                    best = count
                previous = current
            else:
                r = row
                c = col
            if done:
                continue
            # excluded: a map-border cell is kept
            if r <= 0 or r >= rows - 1 or c <= 0 or c >= cols - 1:
                continue
            g = _magnitude_at(grid, r, c)
            if g > upper_thres:
                out[i] = 2
            elif g >= frontier_thres:
                continue
            elif _unknown_at(grid, r, c) <= unknown_thres:
                out[i] = 2
    return out_arr


cdef double _pairwise_sum(const double* a, Py_ssize_t n) noexcept nogil:
    """numpy's pairwise summation of a contiguous float64 array (``np.add.reduce``: blocks of
    8 accumulators up to 128 values, halves rounded to multiples of 8 above), so that a sum
    here is bit-identical to ``ndarray.sum()`` of the same values."""
    cdef Py_ssize_t i, n2
    cdef double res, r0, r1, r2, r3, r4, r5, r6, r7
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[i]
        return res
    if n <= 128:
        r0, r1, r2, r3, r4, r5, r6, r7 = a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]
        i = 8
        while i < n - (n % 8):
            r0 += a[i]
            r1 += a[i + 1]
            r2 += a[i + 2]
            r3 += a[i + 3]
            r4 += a[i + 4]
            r5 += a[i + 5]
            r6 += a[i + 6]
            r7 += a[i + 7]
            i += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            res += a[i]
            i += 1
        return res
    n2 = n // 2
    n2 -= n2 % 8
    return _pairwise_sum(a, n2) + _pairwise_sum(a + n2, n - n2)


cdef double _DIAGONAL = hypot(1.0, 1.0)  # the length of a diagonal step, as numpy's np.hypot


cdef inline bint _carry(cnp.int64_t* rem, cnp.int64_t* pos, cnp.int64_t delta,
                        cnp.int64_t n) noexcept nogil:
    """One step of _line_lengths' carried division on one axis: the remainder grows by
    ``2 delta``; a carry past ``[0, 2n)`` moves ``pos`` by one. True if it moved."""
    rem[0] += 2 * delta
    if rem[0] >= 2 * n:
        rem[0] -= 2 * n
        pos[0] += 1
        return True
    if rem[0] < 0:
        rem[0] += 2 * n
        pos[0] -= 1
        return True
    return False


cdef void _line_lengths(const signed char[:, ::1] grid, cnp.int64_t r0, cnp.int64_t c0,
                        cnp.int64_t r1, cnp.int64_t c1, vector[double]& free,
                        vector[double]& nonfree, vector[double]& oob, double* out) noexcept nogil:
    """``out[0:3]`` = ``(free, nonfree, oob)`` of the straight line from ``(r0, c0)`` to
    ``(r1, c1)`` (one goal of :func:`cfe_path_lengths`; the vectors are scratch space)."""
    cdef Py_ssize_t rows = grid.shape[0], cols = grid.shape[1]
    cdef cnp.int64_t n, k, d_row, d_col, r, c, rem_r, rem_c
    cdef bint moved_r, moved_c
    cdef double step
    d_row = r1 - r0
    d_col = c1 - c0
    n = d_row if d_row >= 0 else -d_row
    if (d_col if d_col >= 0 else -d_col) > n:
        n = d_col if d_col >= 0 else -d_col
    free.clear()
    nonfree.clear()
    oob.clear()
    # cell k is r0 + floor((2 k d_row + n) / 2n) (line_cells): the quotient and remainder carried
    # from step to step (the numerator grows by 2 d_row, |2 d_row| <= 2n: one carry at most)
    r = r0
    c = c0
    rem_r = n
    rem_c = n
    for k in range(1, n + 1):
        moved_r = _carry(&rem_r, &r, d_row, n)
        moved_c = _carry(&rem_c, &c, d_col, n)
        step = _DIAGONAL if moved_r and moved_c else 1.0  # hypot(dr, dc) of a unit step
        if r < 0 or r >= rows or c < 0 or c >= cols:
            oob.push_back(step)
        elif grid[r, c] == 0:
            free.push_back(step)
        else:
            nonfree.push_back(step)
    out[0] = 0.0 + _pairwise_sum(free.data(), free.size())
    out[1] = 0.0 + _pairwise_sum(nonfree.data(), nonfree.size())
    out[2] = 0.0 + _pairwise_sum(oob.data(), oob.size())


def cfe_path_lengths(const signed char[:, ::1] grid, cnp.int64_t r0, cnp.int64_t c0,
                     const cnp.int64_t[:, ::1] goals):
    """:func:`mrexplore.strategies.cfe.allocate.path_lengths` from ``(r0, c0)`` to each of
    ``goals`` (int64 (n, 2) ``(row, col)``): the straight line's step lengths [cells] summed by
    the class of the cell each step enters (free, non-free, off the grid), with numpy's
    summation order.

    Returns:
        float64 (n, 3): ``(free, nonfree, oob)`` per goal.
    """
    cdef Py_ssize_t n_goals = goals.shape[0], g
    cdef vector[double] free, nonfree, oob
    out_arr = np.zeros((n_goals, 3), dtype=np.float64)
    cdef double[:, ::1] out = out_arr
    with nogil:
        for g in range(n_goals):
            _line_lengths(grid, r0, c0, goals[g, 0], goals[g, 1], free, nonfree, oob, &out[g, 0])
    return out_arr


def plan_cells(const double[:, ::1] cost, Py_ssize_t start_r, Py_ssize_t start_c,
               Py_ssize_t goal_r, Py_ssize_t goal_c):
    """:func:`dijkstra` from the start to the goal and the path back along its parents
    (:func:`mrexplore.robot.planning.plan`): the same pushes and pops in the same order, so the
    same path, without allocating or filling whole-grid arrays (the search state is kept between
    calls and stamped per search). Runs with the GIL held: the kept state is not shared between
    threads.

    Returns:
        int64 (n, 2) cells ``(row, col)`` from the start to the goal; (0, 2) when the goal is not
        reached.
    """
    cdef Py_ssize_t rows = cost.shape[0], cols = cost.shape[1], n = rows * cols, i
    cdef int k
    cdef Py_ssize_t r, c, nr, nc, flat, nflat, goal = goal_r * cols + goal_c
    cdef double d, nd, w
    cdef unsigned int stamp
    cdef priority_queue[Entry] queue
    cdef vector[cnp.int64_t] path
    cdef bint reached = False
    stamp = _search_stamp(n)
    flat = start_r * cols + start_c
    _plan_dist[flat] = 0.0
    _plan_parent[flat] = -1
    _plan_seen[flat] = stamp
    queue.push(Entry(-0.0, flat))
    while not queue.empty():
        d = -queue.top().first
        flat = queue.top().second
        queue.pop()
        if _plan_done[flat] == stamp:
            continue
        _plan_done[flat] = stamp
        r = flat // cols
        c = flat - r * cols
        if r == goal_r and c == goal_c:
            reached = True
            break
        for k in range(8):
            nr = r + _DR[k]
            nc = c + _DC[k]
            if nr < 0 or nr >= rows or nc < 0 or nc >= cols:
                continue
            nflat = nr * cols + nc
            if _plan_done[nflat] == stamp:
                continue
            w = cost[nr, nc]
            if not (w < INFINITY):
                continue
            nd = d + w * _STEP[k]
            # dijkstra's ``nd < dist`` with dist = inf where this search has not been
            if nd < (_plan_dist[nflat] if _plan_seen[nflat] == stamp else INFINITY):
                _plan_dist[nflat] = nd
                _plan_parent[nflat] = flat
                _plan_seen[nflat] = stamp
                queue.push(Entry(-nd, nflat))
    out = np.zeros((0, 2), dtype=np.int64)
    if not reached and not (_plan_seen[goal] == stamp and _plan_dist[goal] < INFINITY):
        return out
    flat = goal
    path.push_back(flat)
    while _plan_seen[flat] == stamp and _plan_parent[flat] >= 0:
        flat = _plan_parent[flat]
        path.push_back(flat)
    out = np.empty((path.size(), 2), dtype=np.int64)
    cdef cnp.int64_t[:, ::1] o = out
    for i in range(<Py_ssize_t>path.size()):
        o[i, 0] = path[path.size() - 1 - i] // cols
        o[i, 1] = path[path.size() - 1 - i] % cols
    return out


# --- CFE's allocator: every target of one robot's ranking in one call ---------------------------

cdef double _DBL_MIN = 2.2250738585072014e-308


cdef double _T27 = 134217729.0  # 2**27 + 1: Dekker's split of a double into two halves


cdef double _vector_norm2(double a, double b, double largest) noexcept nogil:
    """CPython 3.11's ``vector_norm`` (Modules/mathmodule.c) of ``(a, b)``, both >= 0,
    ``largest`` their maximum, operation for operation: lossless scaling by a power of two,
    squares split exactly (Dekker), compensated sums and a differential correction of the
    square root."""
    cdef double scale, x, t, hi, lo, h, old, csum = 1.0, frac1 = 0.0, frac2 = 0.0, frac3 = 0.0
    cdef int e, i
    if largest == 0.0:
        return largest
    frexp(largest, &e)
    if e < -1023:  # ldexp(1.0, -e) would overflow: make subnormals normal first
        return _DBL_MIN * _vector_norm2(a / _DBL_MIN, b / _DBL_MIN, largest / _DBL_MIN)
    scale = ldexp(1.0, -e)
    for i in range(2):
        x = (a if i == 0 else b) * scale
        t = x * _T27
        hi = t - (t - x)
        lo = x - hi
        x = hi * hi
        old = csum
        csum += x
        frac1 += (old - csum) + x
        x = 2.0 * hi * lo
        old = csum
        csum += x
        frac2 += (old - csum) + x
        frac3 += lo * lo
    h = sqrt(csum - 1.0 + (frac1 + frac2 + frac3))
    x = h
    t = x * _T27
    hi = t - (t - x)
    lo = x - hi
    x = -hi * hi
    old = csum
    csum += x
    frac1 += (old - csum) + x
    x = -2.0 * hi * lo
    old = csum
    csum += x
    frac2 += (old - csum) + x
    x = -lo * lo
    old = csum
    csum += x
    frac3 += (old - csum) + x
    x = csum - 1.0 + (frac1 + frac2 + frac3)
    h += x / (2.0 * h)
    return h / scale


cdef inline double _py_hypot(double x, double y) noexcept nogil:
    """``math.hypot(x, y)`` of finite x, y, to the last bit (not libm's ``hypot``)."""
    cdef double a = fabs(x), b = fabs(y)
    return _vector_norm2(a, b, b if b > a else a)


def cfe_hypot(const double[::1] x, const double[::1] y):
    """float64 (n,): ``math.hypot(x[i], y[i])`` of finite values (what the tests compare)."""
    out_arr = np.empty(x.shape[0], dtype=np.float64)
    cdef double[::1] out = out_arr
    cdef Py_ssize_t i
    for i in range(x.shape[0]):
        out[i] = _py_hypot(x[i], y[i])
    return out_arr


def cfe_evaluate(const signed char[:, ::1] grid, cnp.int64_t r0, cnp.int64_t c0,
                 const cnp.int64_t[:, ::1] cells, const double[:, ::1] points,
                 const double[::1] ig, double me_x, double me_y, const double[:, ::1] goals,
                 const double[:, ::1] poses, double obs_mult, double oob_mult, double c_weight,
                 double d_weight, double i_weight, double radius, double damping, double diag):
    """One robot's evaluation of its targets (``cfe.allocate.rank`` with the straight-line cost):
    :func:`cfe_path_lengths`, then ``path_cost``, ``discounts`` and ``utility`` of
    :mod:`mrexplore.strategies.cfe.allocate` with Python's float operations in Python's order
    (``tests/strategies/test_cfe_compiled.py`` holds the two equal).

    Args:
        grid: int8 (rows, cols) merged map; ``(r0, c0)`` the robot's cell.
        cells: int64 (n, 2) ``(row, col)`` of the targets; ``points``: float64 (n, 2) their
            centres ``(x, y)`` [m]; ``ig``: float64 (n,) their information gain.
        me_x, me_y: the robot's position [m].
        goals, poses: float64 (g, 2) / (p, 2) teammates' goals and positions ``(x, y)`` [m].

    Returns:
        float64 (n, 8): ``free, nonfree, oob, cost, goal_discount, pose_discount, discount,
        utility`` per target.
    """
    cdef Py_ssize_t n = cells.shape[0], k, j
    cdef vector[double] free, nonfree, oob, weight
    cdef double total, cost, dist, gd, pd, high, low, w, px, py
    out_arr = np.zeros((n, 8), dtype=np.float64)
    cdef double[:, ::1] out = out_arr
    with nogil:
        for j in range(poses.shape[0]):  # the pose damping, min(1, apart / damping)
            w = 1.0
            if damping > 0:
                w = _py_hypot(me_x - poses[j, 0], me_y - poses[j, 1]) / damping
                if not (w < 1.0):
                    w = 1.0
            weight.push_back(w)
        for k in range(n):
            _line_lengths(grid, r0, c0, cells[k, 0], cells[k, 1], free, nonfree, oob, &out[k, 0])
            total = out[k, 0] + obs_mult * out[k, 1] + oob_mult * out[k, 2]
            cost = total / diag
            if not (cost < 1.0):
                cost = 1.0
            px = points[k, 0]
            py = points[k, 1]
            gd = 0.0
            for j in range(goals.shape[0]):
                dist = _py_hypot(px - goals[j, 0], py - goals[j, 1])
                if dist < radius:
                    gd = gd + (1.0 - gd) * (1.0 - dist / radius)
            pd = 0.0
            for j in range(poses.shape[0]):
                dist = _py_hypot(px - poses[j, 0], py - poses[j, 1])
                if dist < radius:
                    pd = (pd + (1.0 - pd) * (1.0 - dist / radius)) * weight[j]
            high = pd if pd > gd else gd  # Python's max and min: the first on a tie
            low = pd if pd < gd else gd
            out[k, 3] = cost
            out[k, 4] = gd
            out[k, 5] = pd
            out[k, 6] = high + (1.0 - high) * low
            out[k, 7] = -c_weight * cost + i_weight * ig[k] - d_weight * out[k, 6]
    return out_arr


def cfe_detect_maps(const signed char[:, ::1] grid, double frontier_thres, double upper_thres):
    """The whole-grid part of CFE's detector in one pass: the Sobel gradients and unknown counts,
    the magnitude ``|gx| + |gy|`` and :func:`mrexplore.strategies.cfe.detect.frontier_cells` (unknown cells off
    the border ring with ``frontier_thres <= magnitude <= upper_thres``).

    Returns:
        ``(gx, gy, magnitude, unknown_count, frontier)``: int32, int32, float64, int32 and bool
        (rows, cols).
    """
    cdef Py_ssize_t rows = grid.shape[0], cols = grid.shape[1], r, c, w = cols + 2
    gx_arr = np.empty((rows, cols), dtype=np.int32)
    gy_arr = np.empty((rows, cols), dtype=np.int32)
    magnitude_arr = np.empty((rows, cols), dtype=np.float64)
    count_arr = np.empty((rows, cols), dtype=np.int32)
    frontier_arr = np.zeros((rows, cols), dtype=np.uint8)
    cdef int[:, ::1] gx = gx_arr
    cdef int[:, ::1] gy = gy_arr
    cdef double[:, ::1] magnitude = magnitude_arr
    cdef int[:, ::1] count = count_arr
    cdef unsigned char[:, ::1] frontier = frontier_arr
    cdef vector[int] p  # |value| on a padded copy, ring = 1
    cdef vector[unsigned char] u  # unknown on a padded copy, ring = unknown
    cdef int v, x, y
    cdef double g
    cdef const int* s
    cdef const int* m
    cdef const int* n
    cdef const unsigned char* us
    cdef const unsigned char* um
    cdef const unsigned char* un
    with nogil:
        p.assign(w * (rows + 2), 1)
        u.assign(w * (rows + 2), 1)
        for r in range(rows):
            for c in range(cols):
                v = grid[r, c]
                p[(r + 1) * w + c + 1] = v if v >= 0 else -v
                u[(r + 1) * w + c + 1] = v == -1
        for r in range(rows):
            s = &p[r * w + 1]  # south row, column c at s[c]
            m = &p[(r + 1) * w + 1]
            n = &p[(r + 2) * w + 1]
            us = &u[r * w + 1]
            um = &u[(r + 1) * w + 1]
            un = &u[(r + 2) * w + 1]
            for c in range(cols):
                x = (s[c + 1] + 2 * m[c + 1] + n[c + 1]) - (s[c - 1] + 2 * m[c - 1] + n[c - 1])
                y = (n[c - 1] + 2 * n[c] + n[c + 1]) - (s[c - 1] + 2 * s[c] + s[c + 1])
                gx[r, c] = x
                gy[r, c] = y
                g = <double>((x if x >= 0 else -x) + (y if y >= 0 else -y))
                magnitude[r, c] = g
                count[r, c] = (us[c - 1] + us[c] + us[c + 1] + um[c - 1] + um[c + 1]
                               + un[c - 1] + un[c] + un[c + 1])
                if (um[c] and g >= frontier_thres and g <= upper_thres and 0 < r < rows - 1
                        and 0 < c < cols - 1):
                    frontier[r, c] = 1
    return gx_arr, gy_arr, magnitude_arr, count_arr, frontier_arr.view(np.bool_)


def cfe_merge_members(const double[::1] x, const double[::1] y, const double[::1] grad,
                      double cluster_rad_m, double cluster_grad):
    """The linking of :func:`mrexplore.strategies.cfe.filter.merge_centroids` (centroids given
    in its sorted order): each cluster's members in the rule's order (the first remaining, then
    every batch found, in list order), with the same stack and pop-the-last-pushed quirk;
    distances as ``math.hypot``.

    Returns:
        ``(members, starts)``: int64 (n,) indices, cluster i is ``members[starts[i]:starts[i + 1]]``.
    """
    cdef Py_ssize_t n = x.shape[0], i, first_new, k
    cdef cnp.int64_t current
    cdef vector[unsigned char] taken
    cdef vector[cnp.int64_t] stack, members, starts
    with nogil:
        taken.assign(n, 0)
        starts.push_back(0)
        for i in range(n):
            if taken[i]:
                continue
            taken[i] = 1
            members.push_back(i)
            stack.clear()
            stack.push_back(i)
            while stack.size():
                current = stack.back()
                first_new = stack.size()
                for k in range(n):
                    if (not taken[k]
                            and _py_hypot(x[k] - x[current], y[k] - y[current]) <= cluster_rad_m
                            and fabs(grad[k] - grad[current]) <= cluster_grad):
                        stack.push_back(k)
                for k in range(first_new, <Py_ssize_t>stack.size()):
                    taken[stack[k]] = 1
                    members.push_back(stack[k])
                stack.pop_back()
            starts.push_back(members.size())
    members_arr = np.array(<cnp.int64_t[:members.size()]>members.data() if members.size() else [],
                           dtype=np.int64)
    starts_arr = np.array(<cnp.int64_t[:starts.size()]>starts.data(), dtype=np.int64)
    return members_arr, starts_arr
