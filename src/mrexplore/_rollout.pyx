# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
# distutils: language = c++
"""Compiled kernels of the local planner: trajectory rollout and scoring, map-grid distances,
the local costmap's obstacle update and inflation.

Each function restates one piece of ROS navigation (base_local_planner, costmap_2d) closely, in the
same arithmetic order, so that the same inputs give the same choices; the slow twins in
``tests/reference.py`` check them on seeded random scenes. The public wrapper with docstrings is
:mod:`mrexplore.local_planner`.

Grids are ``(rows, cols) = (my, mx)`` in costmap_2d terms; a world point maps to a cell like
``Costmap2D::worldToMap``: refused left of / below the origin, then truncated, then bounds-checked.
Cost values are costmap_2d's: 0 free ... 252 inflated, 253 inscribed, 254 lethal, 255 unknown.
"""

import numpy as np

cimport numpy as cnp
from libc.math cimport INFINITY, ceil, cos, fabs, sin, sqrt
from libcpp.vector cimport vector

cnp.import_array()

cdef unsigned char LETHAL = 254
cdef unsigned char NO_INFORMATION = 255
cdef unsigned char FREE = 0
# Trajectory::cost_ codes of base_local_planner: -1 footprint in collision, -2 a cell that the path
# or goal distance grid marks as obstacle or unreachable
cdef double COST_COLLISION = -1.0
cdef double COST_IMPOSSIBLE = -2.0
# the "no heading distance yet" value of createTrajectories (DBL_MAX)
cdef double DBL_MAX_ = 1.7976931348623157e308


cdef struct Grid:
    const unsigned char* cost
    const double* path
    const double* goal
    int nx  # columns (size_x)
    int ny  # rows (size_y)
    double ox
    double oy
    double res
    # optional (NULL): per cell, the largest cost within +-box cells (255 near the border), an
    # upper bound of the footprint outline's cost there (see generate)
    const unsigned char* box_max


cdef struct Footprint:
    const double* xy  # (k, 2) robot-frame points [m], padded
    int k


cdef struct Traj:
    double cost
    double xv
    double thv
    double end_x
    double end_y
    double end_th


cdef inline bint world_to_map(const Grid* g, double wx, double wy, int* mx, int* my) noexcept nogil:
    """Costmap2D::worldToMap."""
    if wx < g.ox or wy < g.oy:
        return False
    mx[0] = <int>((wx - g.ox) / g.res)
    my[0] = <int>((wy - g.oy) / g.res)
    return mx[0] < g.nx and my[0] < g.ny


cdef inline double point_cost(const Grid* g, int x, int y) noexcept nogil:
    """CostmapModel::pointCost."""
    cdef unsigned char c = g.cost[y * g.nx + x]
    if c == NO_INFORMATION:
        return -2.0
    if c == LETHAL:
        return -1.0
    return c


cdef double line_cost(const Grid* g, int x0, int x1, int y0, int y1) noexcept nogil:
    """CostmapModel::lineCost over base_local_planner::LineIterator (Bresenham, both ends)."""
    cdef int deltax = abs(x1 - x0), deltay = abs(y1 - y0)
    cdef int x = x0, y = y0, xinc1, xinc2, yinc1, yinc2, den, num, numadd, numpixels, cur
    cdef double lc = 0.0, pc
    if x1 >= x0:
        xinc1 = 1
        xinc2 = 1
    else:
        xinc1 = -1
        xinc2 = -1
    if y1 >= y0:
        yinc1 = 1
        yinc2 = 1
    else:
        yinc1 = -1
        yinc2 = -1
    if deltax >= deltay:
        xinc1 = 0
        yinc2 = 0
        den = deltax
        num = deltax // 2
        numadd = deltay
        numpixels = deltax
    else:
        xinc2 = 0
        yinc1 = 0
        den = deltay
        num = deltay // 2
        numadd = deltax
        numpixels = deltay
    for cur in range(numpixels + 1):
        pc = point_cost(g, x, y)
        if pc < 0:
            return pc
        if lc < pc:
            lc = pc
        num += numadd
        if num >= den:
            num -= den
            x += xinc1
            y += yinc1
        x += xinc2
        y += yinc2
    return lc


cdef double footprint_cost_c(const Grid* g, const Footprint* fp, double x, double y,
                             double th) noexcept nogil:
    """WorldModel::footprintCost + CostmapModel::footprintCost: the outline's worst cell.

    -1 lethal on the outline, -2 unknown on it, -3 centre or a corner off the grid.
    """
    cdef int cx, cy, x0, y0, x1, y1, i, j
    cdef double cos_th = cos(th), sin_th = sin(th), lc, fc = 0.0, px0, py0, px1, py1
    if not world_to_map(g, x, y, &cx, &cy):
        return -3.0
    for i in range(fp.k):
        j = i + 1 if i + 1 < fp.k else 0  # the last edge closes the polygon
        px0 = x + (fp.xy[2 * i] * cos_th - fp.xy[2 * i + 1] * sin_th)
        py0 = y + (fp.xy[2 * i] * sin_th + fp.xy[2 * i + 1] * cos_th)
        px1 = x + (fp.xy[2 * j] * cos_th - fp.xy[2 * j + 1] * sin_th)
        py1 = y + (fp.xy[2 * j] * sin_th + fp.xy[2 * j + 1] * cos_th)
        if not world_to_map(g, px0, py0, &x0, &y0):
            return -3.0
        if not world_to_map(g, px1, py1, &x1, &y1):
            return -3.0
        lc = line_cost(g, x0, x1, y0, y1)
        if lc > fc:
            fc = lc
        if lc < 0:
            return lc
    return fc


cdef inline double new_velocity(double vg, double vi, double a_max, double dt) noexcept nogil:
    """TrajectoryPlanner::computeNewVelocity."""
    if (vg - vi) >= 0:
        return vg if vg < vi + a_max * dt else vi + a_max * dt
    return vg if vg > vi - a_max * dt else vi - a_max * dt


cdef struct Rollout:
    double acc_x
    double acc_th
    double sim_time
    double sim_granularity
    double angular_sim_granularity
    double pdist
    double gdist
    double occdist
    double impossible


cdef void generate(const Grid* g, const Footprint* fp, const Rollout* r, double x, double y,
                   double th, double vx, double vth, double vx_samp, double vth_samp,
                   Traj* t) noexcept nogil:
    """TrajectoryPlanner::generateTrajectory for a non-holonomic robot (vy = 0), without heading
    scoring or the simple attractor."""
    cdef double vmag = fabs(vx_samp), a, b, dt
    cdef double x_i = x, y_i = y, th_i = th, vx_i = vx, vth_i = vth
    cdef double path_dist = 0.0, goal_dist = 0.0, occ = 0.0, fc, cell
    cdef int num_steps, i, cx, cy
    a = (vmag * r.sim_time) / r.sim_granularity
    b = fabs(vth_samp) / r.angular_sim_granularity
    num_steps = <int>((a if a > b else b) + 0.5)
    if num_steps == 0:
        num_steps = 1
    dt = r.sim_time / num_steps
    t.xv = vx_samp
    t.thv = vth_samp
    t.cost = COST_COLLISION
    t.end_x = x
    t.end_y = y
    t.end_th = th
    for i in range(num_steps):
        if not world_to_map(g, x_i, y_i, &cx, &cy):
            t.cost = COST_COLLISION
            return
        # Shortcut, same result: if no cell within the footprint's box is lethal or unknown and
        # none costs more than occ so far, the outline is legal and cannot raise occ: skip its walk.
        if g.box_max == NULL or g.box_max[cy * g.nx + cx] >= LETHAL or g.box_max[cy * g.nx + cx] > occ:
            fc = footprint_cost_c(g, fp, x_i, y_i, th_i)
            if fc < 0:
                t.cost = COST_COLLISION
                return
        else:
            fc = 0.0
        cell = g.cost[cy * g.nx + cx]
        if fc > occ:
            occ = fc
        if cell > occ:
            occ = cell
        path_dist = g.path[cy * g.nx + cx]
        goal_dist = g.goal[cy * g.nx + cx]
        if r.impossible <= goal_dist or r.impossible <= path_dist:
            t.cost = COST_IMPOSSIBLE
            return
        t.end_x = x_i
        t.end_y = y_i
        t.end_th = th_i
        vx_i = new_velocity(vx_samp, vx_i, r.acc_x, dt)
        vth_i = new_velocity(vth_samp, vth_i, r.acc_th, dt)
        x_i = x_i + (vx_i * cos(th_i)) * dt
        y_i = y_i + (vx_i * sin(th_i)) * dt
        th_i = th_i + vth_i * dt
    t.cost = r.pdist * path_dist + goal_dist * r.gdist + r.occdist * occ


cdef void setup(Grid* g, Footprint* fp, Rollout* r, const unsigned char[:, ::1] cost,
                const double[:, ::1] path_dist, const double[:, ::1] goal_dist, double origin_x,
                double origin_y, double resolution, const double[:, ::1] footprint,
                tuple scoring):
    g.cost = &cost[0, 0]
    g.path = &path_dist[0, 0]
    g.goal = &goal_dist[0, 0]
    g.ny = cost.shape[0]
    g.nx = cost.shape[1]
    g.ox = origin_x
    g.oy = origin_y
    g.res = resolution
    g.box_max = NULL
    fp.xy = &footprint[0, 0]
    fp.k = footprint.shape[0]
    r.acc_x = scoring[0]
    r.acc_th = scoring[1]
    r.sim_time = scoring[2]
    r.sim_granularity = scoring[3]
    r.angular_sim_granularity = scoring[4]
    r.pdist = scoring[5]
    r.gdist = scoring[6]
    r.occdist = scoring[7]
    r.impossible = scoring[8]


def footprint_cost(const unsigned char[:, ::1] cost, double origin_x, double origin_y,
                   double resolution, const double[:, ::1] footprint, double x, double y,
                   double th):
    """Cost of the footprint outline at a pose (see ``footprint_cost_c``)."""
    cdef Grid g
    cdef Footprint fp
    g.cost = &cost[0, 0]
    g.ny = cost.shape[0]
    g.nx = cost.shape[1]
    g.ox = origin_x
    g.oy = origin_y
    g.res = resolution
    g.box_max = NULL
    fp.xy = &footprint[0, 0]
    fp.k = footprint.shape[0]
    return footprint_cost_c(&g, &fp, x, y, th)


def score_trajectory(const unsigned char[:, ::1] cost, const double[:, ::1] path_dist,
                     const double[:, ::1] goal_dist, double origin_x, double origin_y,
                     double resolution, const double[:, ::1] footprint, tuple scoring, double x,
                     double y, double th, double vx, double vth, double vx_samp,
                     double vth_samp):
    """One trajectory's cost code and end pose: ``(cost, end_x, end_y, end_th)``."""
    cdef Grid g
    cdef Footprint fp
    cdef Rollout r
    cdef Traj t
    setup(&g, &fp, &r, cost, path_dist, goal_dist, origin_x, origin_y, resolution, footprint,
          scoring)
    generate(&g, &fp, &r, x, y, th, vx, vth, vx_samp, vth_samp, &t)
    return t.cost, t.end_x, t.end_y, t.end_th


def create_trajectories(const unsigned char[:, ::1] cost, const double[:, ::1] path_dist,
                        const double[:, ::1] goal_dist, double origin_x, double origin_y,
                        double resolution, const double[:, ::1] footprint, tuple scoring,
                        double x, double y, double th, double vx, double vth, double min_vel_x,
                        double max_vel_x, double min_vel_theta, double max_vel_theta,
                        int vx_samples, int vtheta_samples, double min_in_place_vel_theta,
                        double heading_lookahead, bint escaping, bint stuck_left,
                        bint stuck_right, const unsigned char[:, ::1] box_max=None):
    """The sampling part of TrajectoryPlanner::createTrajectories (non-holonomic): the forward
    samples (unless escaping), then the in-place rotations with the heading rule.

    ``box_max`` (optional, from :func:`box_max` with a box that holds the footprint): lets a
    rollout point skip the outline walk where it cannot change the result.

    Returns:
        ``(xv, thv, cost)`` of the best trajectory; ``cost < 0`` when none is legal.
    """
    cdef Grid g
    cdef Footprint fp
    cdef Rollout r
    cdef Traj best, comp
    cdef double dvx, dvth, vx_samp, vth_samp, lim, heading_dist, x_r, y_r, ahead
    cdef int i, j, cx, cy
    setup(&g, &fp, &r, cost, path_dist, goal_dist, origin_x, origin_y, resolution, footprint,
          scoring)
    if box_max is not None:
        g.box_max = &box_max[0, 0]
    with nogil:
        dvx = (max_vel_x - min_vel_x) / (vx_samples - 1)
        dvth = (max_vel_theta - min_vel_theta) / (vtheta_samples - 1)
        vx_samp = min_vel_x
        best.cost = -1.0
        best.xv = 0.0
        best.thv = 0.0
        if not escaping:
            for i in range(vx_samples):
                generate(&g, &fp, &r, x, y, th, vx, vth, vx_samp, 0.0, &comp)
                if comp.cost >= 0 and (comp.cost < best.cost or best.cost < 0):
                    best = comp
                vth_samp = min_vel_theta
                for j in range(vtheta_samples - 1):
                    generate(&g, &fp, &r, x, y, th, vx, vth, vx_samp, vth_samp, &comp)
                    if comp.cost >= 0 and (comp.cost < best.cost or best.cost < 0):
                        best = comp
                    vth_samp += dvth
                vx_samp += dvx
        vth_samp = min_vel_theta
        heading_dist = DBL_MAX_
        for i in range(vtheta_samples):
            if vth_samp > 0:
                lim = vth_samp if vth_samp > min_in_place_vel_theta else min_in_place_vel_theta
            else:
                lim = vth_samp if vth_samp < -min_in_place_vel_theta else -min_in_place_vel_theta
            generate(&g, &fp, &r, x, y, th, vx, vth, 0.0, lim, &comp)
            # best.yv != 0 never holds for a non-holonomic robot
            if (comp.cost >= 0 and (comp.cost <= best.cost or best.cost < 0)
                    and (vth_samp > dvth or vth_samp < -1 * dvth)):
                x_r = comp.end_x + heading_lookahead * cos(comp.end_th)
                y_r = comp.end_y + heading_lookahead * sin(comp.end_th)
                if world_to_map(&g, x_r, y_r, &cx, &cy):
                    ahead = g.goal[cy * g.nx + cx]
                    if ahead < heading_dist:
                        if vth_samp < 0 and not stuck_left:
                            best = comp
                            heading_dist = ahead
                        elif vth_samp > 0 and not stuck_right:
                            best = comp
                            heading_dist = ahead
            vth_samp += dvth
    return best.xv, best.thv, best.cost


def target_distance(const unsigned char[:, ::1] cost, const unsigned char[:, ::1] within_robot,
                    const cnp.int64_t[:, ::1] seeds, double[:, ::1] out):
    """MapGrid::computeTargetDistance from ``seeds`` (k, 2) cells ``(row, col)``: 4-connected
    breadth-first distance [cells]; lethal, inscribed and unknown cells outside the robot get
    ``rows * cols`` (obstacleCosts), cells never reached ``rows * cols + 1`` (unreachable)."""
    cdef int ny = cost.shape[0], nx = cost.shape[1], k = seeds.shape[0], i, cxy, cx, cy, n, nb
    cdef double obstacle = <double>(nx * ny), unreachable = <double>(nx * ny + 1)
    cdef vector[int] queue
    cdef vector[unsigned char] mark
    cdef size_t head = 0
    cdef unsigned char c
    cdef int offs[4]
    with nogil:
        mark.assign(nx * ny, 0)
        for i in range(nx * ny):
            (&out[0, 0])[i] = unreachable
        queue.reserve(nx * ny + k)
        for i in range(k):
            n = <int>(seeds[i, 0] * nx + seeds[i, 1])
            (&out[0, 0])[n] = 0.0
            mark[n] = 1
            queue.push_back(n)
        while head < queue.size():
            cxy = queue[head]
            head += 1
            cx = cxy % nx
            cy = cxy // nx
            # neighbour order of the original: left, right, down, up
            offs[0] = -1 if cx > 0 else 0
            offs[1] = 1 if cx < nx - 1 else 0
            offs[2] = -nx if cy > 0 else 0
            offs[3] = nx if cy < ny - 1 else 0
            for i in range(4):
                if offs[i] == 0:
                    continue
                nb = cxy + offs[i]
                if mark[nb]:
                    continue
                mark[nb] = 1
                c = (&cost[0, 0])[nb]
                if not (&within_robot[0, 0])[nb] and (c == LETHAL or c == LETHAL - 1
                                                     or c == NO_INFORMATION):
                    (&out[0, 0])[nb] = obstacle
                    continue
                if (&out[0, 0])[cxy] + 1 < (&out[0, 0])[nb]:
                    (&out[0, 0])[nb] = (&out[0, 0])[cxy] + 1
                queue.push_back(nb)


cdef void _edt_1d(const double* f, double* d, int n, int* v, double* z) noexcept nogil:
    """Squared distance transform of one line (Felzenszwalb & Huttenlocher 2012)."""
    cdef int k = 0, q
    cdef double s
    v[0] = 0
    z[0] = -INFINITY
    z[1] = INFINITY
    for q in range(1, n):
        while True:
            s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k])
            if s <= z[k]:
                k -= 1
                continue
            break
        k += 1
        v[k] = q
        z[k] = s
        z[k + 1] = INFINITY
    k = 0
    for q in range(n):
        while z[k + 1] < q:
            k += 1
        d[q] = (q - v[k]) * (q - v[k]) + f[v[k]]


def inflate(const unsigned char[:, ::1] obstacles, const unsigned char[::1] cost_by_d2,
            unsigned char[:, ::1] out):
    """InflationLayer::updateCosts over a whole grid: ``out`` = max(obstacles, inflation), the
    inflation cost read from ``cost_by_d2`` by the squared cell distance [cells^2] to the nearest
    lethal cell (0 beyond the table)."""
    cdef int ny = obstacles.shape[0], nx = obstacles.shape[1], r, c, n = nx if nx > ny else ny
    cdef int top = cost_by_d2.shape[0]
    cdef double big = 1e20, d2
    cdef vector[double] grid, f, d, z
    cdef vector[int] v
    cdef unsigned char o, inf_cost
    with nogil:
        grid.resize(nx * ny)
        f.resize(n)
        d.resize(n)
        z.resize(n + 1)
        v.resize(n)
        for r in range(ny):
            for c in range(nx):
                f[c] = 0.0 if obstacles[r, c] == LETHAL else big
            _edt_1d(&f[0], &d[0], nx, &v[0], &z[0])
            for c in range(nx):
                grid[r * nx + c] = d[c]
        for c in range(nx):
            for r in range(ny):
                f[r] = grid[r * nx + c]
            _edt_1d(&f[0], &d[0], ny, &v[0], &z[0])
            for r in range(ny):
                grid[r * nx + c] = d[r]
        for r in range(ny):
            for c in range(nx):
                d2 = grid[r * nx + c]
                inf_cost = cost_by_d2[<int>d2] if d2 < top else 0
                o = obstacles[r, c]
                out[r, c] = o if o > inf_cost else inf_cost


cdef inline void clear_line(unsigned char* grid, int nx, int x0, int y0, int x1, int y1,
                            unsigned int max_length) noexcept nogil:
    """Costmap2D::raytraceLine with a FREE_SPACE marker: ``min(max_length, dominant length)``
    Bresenham steps from the start cell, clearing each cell and the one the walk ends in."""
    cdef int dx = x1 - x0, dy = y1 - y0
    cdef unsigned int abs_dx = abs(dx), abs_dy = abs(dy), end, i
    # Costmap2D::sign is -1 for 0; harmless (the minor axis then never steps), kept as is
    cdef int offset_dx = 1 if dx > 0 else -1, offset_dy = (1 if dy > 0 else -1) * nx
    cdef unsigned int offset = y0 * nx + x0
    cdef double dist = sqrt(<double>dx * dx + <double>dy * dy), scale
    cdef int error_b, offset_a, offset_b
    cdef unsigned int abs_da, abs_db
    scale = 1.0 if dist == 0.0 else min(1.0, max_length / dist)
    if abs_dx >= abs_dy:
        abs_da, abs_db, offset_a, offset_b = abs_dx, abs_dy, offset_dx, offset_dy
    else:
        abs_da, abs_db, offset_a, offset_b = abs_dy, abs_dx, offset_dy, offset_dx
    error_b = abs_da // 2
    end = <unsigned int>(scale * abs_da)
    if abs_da < end:
        end = abs_da
    for i in range(end):
        grid[offset] = FREE
        offset += offset_a
        error_b += abs_db
        if <unsigned int>error_b >= abs_da:
            offset += offset_b
            error_b -= abs_da
    grid[offset] = FREE


def update_obstacles(unsigned char[:, ::1] obstacles, double origin_x, double origin_y,
                     double resolution, double sensor_x, double sensor_y,
                     const double[:, ::1] points, double obstacle_range, double raytrace_range):
    """ObstacleLayer::updateBounds for one laser observation: clear along every ray (to the
    grid's edge, at most ``raytrace_range``), then mark end points nearer than
    ``obstacle_range`` [m] to the sensor."""
    cdef Grid g
    cdef int n = points.shape[0], i, x0, y0, x1, y1, mx, my
    cdef double end_x, end_y, wx, wy, a, b, t, sq_range = obstacle_range * obstacle_range
    cdef unsigned int cells_range = <unsigned int>max(0.0, ceil(raytrace_range / resolution))
    g.ny = obstacles.shape[0]
    g.nx = obstacles.shape[1]
    g.ox = origin_x
    g.oy = origin_y
    g.res = resolution
    end_x = origin_x + g.nx * resolution
    end_y = origin_y + g.ny * resolution
    with nogil:
        if world_to_map(&g, sensor_x, sensor_y, &x0, &y0):
            for i in range(n):
                wx = points[i, 0]
                wy = points[i, 1]
                a = wx - sensor_x
                b = wy - sensor_y
                if wx < origin_x:
                    t = (origin_x - sensor_x) / a
                    wx = origin_x
                    wy = sensor_y + b * t
                if wy < origin_y:
                    t = (origin_y - sensor_y) / b
                    wx = sensor_x + a * t
                    wy = origin_y
                if wx > end_x:
                    t = (end_x - sensor_x) / a
                    wx = end_x - .001
                    wy = sensor_y + b * t
                if wy > end_y:
                    t = (end_y - sensor_y) / b
                    wx = sensor_x + a * t
                    wy = end_y - .001
                if not world_to_map(&g, wx, wy, &x1, &y1):
                    continue
                clear_line(&obstacles[0, 0], g.nx, x0, y0, x1, y1, cells_range)
        for i in range(n):
            wx = points[i, 0]
            wy = points[i, 1]
            if (wx - sensor_x) * (wx - sensor_x) + (wy - sensor_y) * (wy - sensor_y) >= sq_range:
                continue
            if not world_to_map(&g, wx, wy, &mx, &my):
                continue
            obstacles[my, mx] = LETHAL


def polygon_cells(int rows, int cols, const cnp.int64_t[:, ::1] corners):
    """Costmap2D::convexFillCells: the outline of the polygon with ``corners`` (k, 2) cells
    ``(mx, my)`` and, per column, every cell between its lowest and highest outline cell.

    Returns:
        bool (rows, cols) mask.
    """
    mask = np.zeros((rows, cols), dtype=np.bool_)
    cdef cnp.uint8_t[:, ::1] m = mask.view(np.uint8)
    cdef int k = corners.shape[0], i, j, x, y, x0, y0, x1, y1, deltax, deltay
    cdef int xinc1, xinc2, yinc1, yinc2, den, num, numadd, numpixels, cur
    cdef vector[int] lo, hi
    lo.assign(cols, rows)
    hi.assign(cols, -1)
    for i in range(k):
        j = i + 1 if i + 1 < k else 0
        x0, y0, x1, y1 = corners[i, 0], corners[i, 1], corners[j, 0], corners[j, 1]
        deltax = abs(x1 - x0)
        deltay = abs(y1 - y0)
        x, y = x0, y0
        xinc1 = xinc2 = 1 if x1 >= x0 else -1
        yinc1 = yinc2 = 1 if y1 >= y0 else -1
        if deltax >= deltay:
            xinc1, yinc2, den, num, numadd, numpixels = 0, 0, deltax, deltax // 2, deltay, deltax
        else:
            xinc2, yinc1, den, num, numadd, numpixels = 0, 0, deltay, deltay // 2, deltax, deltay
        for cur in range(numpixels + 1):
            if 0 <= x < cols and 0 <= y < rows:
                if y < lo[x]:
                    lo[x] = y
                if y > hi[x]:
                    hi[x] = y
            num += numadd
            if num >= den:
                num -= den
                x += xinc1
                y += yinc1
            x += xinc2
            y += yinc2
    for x in range(cols):
        for y in range(lo[x], hi[x] + 1):
            m[y, x] = 1
    return mask


cdef void _max_1d(const unsigned char* src, int n, int stride, int h, unsigned char* out,
                  unsigned char* pre, unsigned char* suf) noexcept nogil:
    """out[i * stride] = max of src over [i - h, i + h] (255 outside): van Herk / Gil-Werman,
    prefix and suffix maxima over blocks of the window's width, O(n)."""
    cdef int w = 2 * h + 1, m = n + 2 * h, j
    cdef unsigned char p
    for j in range(m):
        p = src[(j - h) * stride] if 0 <= j - h < n else 255
        pre[j] = p if j % w == 0 or p > pre[j - 1] else pre[j - 1]
    for j in range(m - 1, -1, -1):
        p = src[(j - h) * stride] if 0 <= j - h < n else 255
        suf[j] = p if j == m - 1 or (j + 1) % w == 0 or p > suf[j + 1] else suf[j + 1]
    for j in range(n):
        out[j * stride] = suf[j] if suf[j] > pre[j + 2 * h] else pre[j + 2 * h]


def box_max(const unsigned char[:, ::1] cost, int h, unsigned char[:, ::1] out):
    """out[r, c] = the largest ``cost`` within rows r-h..r+h and cols c-h..c+h, 255 where that box
    leaves the grid. ``out`` has ``cost``'s shape."""
    cdef int ny = cost.shape[0], nx = cost.shape[1], r, c
    cdef vector[unsigned char] tmp, pre, suf
    with nogil:
        tmp.assign(nx * ny, 0)
        pre.assign((nx if nx > ny else ny) + 2 * h, 0)
        suf.assign((nx if nx > ny else ny) + 2 * h, 0)
        for r in range(ny):
            _max_1d(&cost[r, 0], nx, 1, h, &tmp[r * nx], &pre[0], &suf[0])
        for c in range(nx):
            _max_1d(&tmp[c], ny, nx, h, &out[0, c], &pre[0], &suf[0])
