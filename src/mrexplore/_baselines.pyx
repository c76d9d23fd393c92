# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
# distutils: language = c++
"""Compiled kernels of the baseline strategies: the 4-connected wavefront, the labelling of cells
that chain by short steps, and MMPF's potential-field descent.

Compiled ahead of time (Cython) rather than just in time, so a run does not pay a JIT start-up
cost. Each kernel keeps the arithmetic order of the numba code it replaced (same sums in the same
order, ints converted to float where numba converted them), so results are bit-identical; the
slow twins in ``tests/strategies/test_baselines_compiled.py`` check them on seeded random scenes.
The public wrappers with docstrings are :func:`mrexplore.strategies.baseline_common.bfs4`,
:func:`mrexplore.strategies.baseline_common.label_linked` and
:func:`mrexplore.strategies.mmpf.descend`.

Grids are ``(rows, cols)``; cells are passed as flat indices ``row * cols + col`` or as
``(row, col)`` pairs.
"""

import numpy as np

cimport numpy as cnp
from libc.limits cimport INT_MAX
from libc.math cimport INFINITY, cos, fabs, sin
from libcpp.vector cimport vector

cnp.import_array()

# mmpf_node.cpp: while(iteration < 3000 && ...)
cdef int MAX_ITERATIONS = 3000
# mmpf_node.cpp: attract += riverFlowPotentialGain*5 for a cell already on the path
cdef double PATH_PENALTY = 5.0
# the descent's starting "current potential" and "least distance" (mmpf_node.cpp's 10000)
cdef double START_POTENTIAL = 10000.0
cdef long long START_MIN_DIS = 10000
# above any potential a neighbour can have: the first free neighbour always wins over it
cdef double NO_NEIGHBOUR = 1e18

# 4-neighbour orders (drow, dcol). nav2d / Explore-Bench's wavefront: left, right, row-1, row+1
cdef long long BFS_DR[4]
cdef long long BFS_DC[4]
BFS_DR[:] = [0, 0, -1, 1]
BFS_DC[:] = [-1, 1, 0, 0]
# mmpf_node.cpp's descent: col+1, row-1, col-1, row+1; the first least one wins
cdef long long MMPF_DR[4]
cdef long long MMPF_DC[4]
MMPF_DR[:] = [0, -1, 0, 1]
MMPF_DC[:] = [1, 0, -1, 0]


def bfs4(const unsigned char[:, ::1] passable, const long long[::1] sources):
    """int32 (rows, cols): 4-connected steps from the nearest source over passable cells (-1: not
    reached). Sources (flat indices, all within the grid) are entered even when not passable."""
    cdef Py_ssize_t rows = passable.shape[0], cols = passable.shape[1]
    cdef Py_ssize_t k, head = 0, tail = 0
    cdef long long flat, r, c, nr, nc
    cdef int d
    for k in range(sources.shape[0]):
        if not 0 <= sources[k] < rows * cols:
            raise ValueError(f"source cell {sources[k]} is outside the {rows} x {cols} grid")
    steps_arr = np.full((rows, cols), -1, dtype=np.int32)
    cdef int[:, ::1] steps = steps_arr
    # scratch left uninitialised (np.empty): zero-filling it would cost more than a sparse search
    queue_arr = np.empty(rows * cols, dtype=np.int64)
    cdef long long[::1] queue = queue_arr
    with nogil:
        for k in range(sources.shape[0]):
            flat = sources[k]
            r = flat // cols
            c = flat % cols
            if steps[r, c] < 0:
                steps[r, c] = 0
                queue[tail] = flat
                tail += 1
        while head < tail:
            flat = queue[head]
            head += 1
            r = flat // cols
            c = flat % cols
            for d in range(4):
                nr = r + BFS_DR[d]
                nc = c + BFS_DC[d]
                if 0 <= nr < rows and 0 <= nc < cols and steps[nr, nc] < 0 and passable[nr, nc]:
                    steps[nr, nc] = steps[r, c] + 1
                    queue[tail] = nr * cols + nc
                    tail += 1
    return steps_arr


def label_linked(const unsigned char[:, ::1] mask, const long long[:, ::1] offsets):
    """Components of ``mask`` whose cells chain by the (row, col) ``offsets``: (int32 labels 1..n
    in raster order of first cell, n). Each component grows breadth-first in offset order."""
    cdef Py_ssize_t rows = mask.shape[0], cols = mask.shape[1], n_off = offsets.shape[0]
    cdef Py_ssize_t first, k, head, tail
    cdef long long flat, r, c, nr, nc
    cdef int n = 0
    labels_arr = np.zeros((rows, cols), dtype=np.int32)
    # scratch left uninitialised (np.empty): zero-filling it would cost more than a sparse search
    queue_arr = np.empty(rows * cols, dtype=np.int64)
    if rows * cols == 0:
        return labels_arr, 0
    cdef int* labels = <int*>cnp.PyArray_DATA(labels_arr)
    cdef long long* queue = <long long*>cnp.PyArray_DATA(queue_arr)
    cdef const unsigned char* m = &mask[0, 0]
    cdef vector[long long] off_r, off_c
    for k in range(n_off):
        off_r.push_back(offsets[k, 0])
        off_c.push_back(offsets[k, 1])
    with nogil:
        for first in range(rows * cols):  # raster order
            if not m[first] or labels[first] != 0:
                continue
            n += 1
            labels[first] = n
            queue[0] = first
            head = 0
            tail = 1
            while head < tail:
                flat = queue[head]
                head += 1
                r = flat // cols
                c = flat % cols
                for k in range(n_off):
                    nr = r + off_r[k]
                    nc = c + off_c[k]
                    if 0 <= nr < rows and 0 <= nc < cols:
                        flat = nr * cols + nc
                        if m[flat] and labels[flat] == 0:
                            labels[flat] = n
                            queue[tail] = flat
                            tail += 1
    return labels_arr, n


cdef struct Field:
    const int* dist  # (k, rows, cols) wavefront steps of each cluster centre
    const double* gains  # (k,) 0: a cluster left out
    const long long* others  # (m, 2) teammates' cells
    const long long* centres  # (k, 2)
    const unsigned char* free  # (rows, cols) cells the descent may enter
    Py_ssize_t k
    Py_ssize_t m
    Py_ssize_t rows
    Py_ssize_t cols
    double k_attract
    double radius_cells
    double scale


cdef double potential(const Field* f, const int* path, Py_ssize_t n_path, double river,
                      long long r, long long c) noexcept nogil:
    """The potential of cell (r, c): attraction, path penalty, teammates' repulsion, summed in
    this order (mmpf_node.cpp's). ``path`` holds the descent's flat cells so far."""
    cdef double attract = 0.0
    cdef Py_ssize_t j, q, hits = 0
    cdef long long d, dis
    cdef int cell = <int>(r * f.cols + c)
    cdef Py_ssize_t plane = f.rows * f.cols
    for j in range(f.k):
        d = f.dist[j * plane + cell]
        if d >= 1 and f.gains[j] != 0.0:
            attract -= f.k_attract * f.gains[j] / <double>d
    # counted first (a loop the compiler vectorises), then added one by one: the same float
    # additions in the same order as adding at each visit
    for q in range(n_path):
        hits += path[q] == cell
    for q in range(hits):
        attract += river * PATH_PENALTY
    for q in range(f.m):
        dis = abs(r - f.others[2 * q]) + abs(c - f.others[2 * q + 1])
        if <double>dis < f.radius_cells:
            attract += (f.radius_cells - <double>dis) * f.scale
    return attract


def descend(const int[:, :, ::1] dist, const double[::1] gains, double k_attract,
            long long start_r, long long start_c, const long long[:, ::1] others,
            double radius_cells, double scale, const long long[:, ::1] centres,
            const unsigned char[:, ::1] free, bint refill):
    """MMPF's descent from (start_r, start_c): the last cell (row, col) of the path (see
    :mod:`mrexplore.strategies.mmpf`, steps 3 and 4)."""
    cdef Field f
    cdef vector[int] path  # flat cells row * cols + col (the grid is checked to fit an int)
    cdef Py_ssize_t n_path = 1, j, plane
    cdef double current = START_POTENTIAL, river = 1.0, best, pot
    cdef long long min_dis = START_MIN_DIS, r, c, nr, nc, best_r, best_c, d
    cdef int iteration = 1, q
    f.k, f.m = dist.shape[0], others.shape[0]
    f.rows, f.cols = dist.shape[1], dist.shape[2]
    if not (0 <= start_r < f.rows and 0 <= start_c < f.cols):
        raise ValueError(f"start cell ({start_r}, {start_c}) is outside the {f.rows} x {f.cols} grid")
    if f.rows * f.cols > INT_MAX:
        raise ValueError(f"a {f.rows} x {f.cols} grid has more cells than the descent can count")
    if gains.shape[0] != f.k or centres.shape[0] != f.k or free.shape[0] != f.rows \
            or free.shape[1] != f.cols:
        raise ValueError("dist, gains, centres and free disagree in shape")
    # no cluster (k = 0) still descends: on the teammates' repulsion alone, for 3000 iterations
    f.dist = &dist[0, 0, 0] if f.k else NULL
    f.gains = &gains[0] if f.k else NULL
    f.centres = &centres[0, 0] if f.k else NULL
    f.others = &others[0, 0] if f.m else NULL
    f.free = &free[0, 0]
    f.k_attract, f.radius_cells, f.scale = k_attract, radius_cells, scale
    plane = f.rows * f.cols
    path.resize(MAX_ITERATIONS + 2)
    path[0] = <int>(start_r * f.cols + start_c)
    with nogil:
        while iteration < MAX_ITERATIONS and min_dis > 1:
            r = path[n_path - 1] // f.cols
            c = path[n_path - 1] % f.cols
            best, best_r, best_c = NO_NEIGHBOUR, -1, -1
            for q in range(4):
                nr = r + MMPF_DR[q]
                nc = c + MMPF_DC[q]
                if not (0 <= nr < f.rows and 0 <= nc < f.cols and f.free[nr * f.cols + nc]):
                    continue
                pot = potential(&f, &path[0], n_path, river, nr, nc)
                if pot < best:
                    best, best_r, best_c = pot, nr, nc
            if best_r >= 0 and current > best:
                path[n_path] = <int>(best_r * f.cols + best_c)
                n_path += 1
                current = best
            else:
                river += 1.0
                if refill:  # the raised penalty counts on the cell the descent stands on, too
                    current = potential(&f, &path[0], n_path, river, r, c)
            r = path[n_path - 1] // f.cols
            c = path[n_path - 1] % f.cols
            for j in range(f.k):
                if f.gains[j] == 0.0:
                    continue  # a cluster left out for this robot
                d = f.dist[j * plane + r * f.cols + c]
                if d == 0 and (abs(r - f.centres[2 * j]) + abs(c - f.centres[2 * j + 1])) > 0:
                    continue
                if min_dis > d:
                    min_dis = d
            iteration += 1
    return path[n_path - 1] // f.cols, path[n_path - 1] % f.cols


# visible_unknown's marks, kept between calls (a cell counts once per source cell): a mark is
# valid when it equals the current source's stamp. Runs with the GIL held (not shared).
cdef vector[unsigned int] _view_mark
cdef unsigned int _view_stamp = 0


cdef long long _view_rays(const signed char[:, ::1] grid, Py_ssize_t source, int n_rays,
                          double max_cells, const unsigned char* skip, unsigned char* seen):
    """The rays of :func:`visible_unknown` from the centre of the flat cell ``source``: the
    unknown cells they meet (once each under the current stamp), not counting those ``skip``
    marks (NULL: none); each is marked in ``seen`` too (NULL: not kept)."""
    cdef Py_ssize_t rows = grid.shape[0], cols = grid.shape[1], r, c, idx
    cdef int k, step_r, step_c
    cdef long long count = 0
    cdef double angle, dx, dy, t_x, t_y, dt_x, dt_y, t
    cdef signed char v
    for k in range(n_rays):
        angle = 2.0 * 3.141592653589793 * k / n_rays
        dx = cos(angle)
        dy = sin(angle)
        r = source // cols
        c = source - r * cols
        step_c = 1 if dx > 0 else -1
        step_r = 1 if dy > 0 else -1
        # from the cell's centre: half a cell to the first boundary on each axis
        dt_x = fabs(1.0 / dx) if dx != 0 else INFINITY
        dt_y = fabs(1.0 / dy) if dy != 0 else INFINITY
        t_x = 0.5 * dt_x
        t_y = 0.5 * dt_y
        t = 0.0
        while t <= max_cells:
            idx = r * cols + c
            v = grid[r, c]
            if v == 100:
                break
            if v == -1 and _view_mark[idx] != _view_stamp:
                _view_mark[idx] = _view_stamp
                if seen != NULL:
                    seen[idx] = 1
                if skip == NULL or not skip[idx]:
                    count += 1
            if t_x < t_y:
                t = t_x
                t_x += dt_x
                c += step_c
            else:
                t = t_y
                t_y += dt_y
                r += step_r
            if r < 0 or r >= rows or c < 0 or c >= cols:
                break
    return count


cdef void _next_view_stamp(Py_ssize_t n):
    global _view_stamp
    cdef Py_ssize_t k
    if <Py_ssize_t>_view_mark.size() < n:
        _view_mark.assign(n, 0)
        _view_stamp = 0
    _view_stamp += 1
    if _view_stamp == 0:
        for k in range(<Py_ssize_t>_view_mark.size()):
            _view_mark[k] = 0
        _view_stamp = 1


def visible_unknown(const signed char[:, ::1] grid, const long long[::1] cells, int n_rays,
                    double max_cells, const unsigned char[:, ::1] skip=None):
    """For each flat index of ``cells``: the unknown (-1) cells seen from its centre by
    ``n_rays`` rays evenly over the full turn, each walked cell by cell (Amanatides & Woo) up to
    ``max_cells`` [cells] and stopped by an occupied (100) cell or the grid's edge; unknown cells
    do not stop a ray (what a sensor there could see if the unknown space were open). Each cell
    counts once per source; cells that ``skip`` (uint8, the grid's shape) marks do not count;
    -1 entries give 0. See :func:`mrexplore.strategies.fplus.visible_unknown`.

    Returns:
        int64 (len(cells),) counts.
    """
    cdef Py_ssize_t rows = grid.shape[0], cols = grid.shape[1], n = cells.shape[0], i
    cdef const unsigned char* sp = NULL
    out = np.zeros(n, dtype=np.int64)
    cdef long long[::1] o = out
    if skip is not None:
        if skip.shape[0] != rows or skip.shape[1] != cols:
            raise ValueError("skip and grid differ in shape")
        sp = &skip[0, 0]
    for i in range(n):
        if cells[i] < 0 or cells[i] >= rows * cols:
            continue
        _next_view_stamp(rows * cols)
        o[i] = _view_rays(grid, cells[i], n_rays, max_cells, sp, NULL)
    return out


def visible_mask(const signed char[:, ::1] grid, const long long[::1] cells, int n_rays,
                 double max_cells):
    """uint8 (rows, cols): 1 on the unknown cells that :func:`visible_unknown`'s rays from any
    of ``cells`` (flat indices; -1 entries are left out) meet."""
    cdef Py_ssize_t rows = grid.shape[0], cols = grid.shape[1], n = cells.shape[0], i
    out = np.zeros((rows, cols), dtype=np.uint8)
    cdef unsigned char[:, ::1] o = out
    if rows * cols == 0:
        return out
    for i in range(n):
        if cells[i] < 0 or cells[i] >= rows * cols:
            continue
        _next_view_stamp(rows * cols)
        _view_rays(grid, cells[i], n_rays, max_cells, NULL, &o[0, 0])
    return out
