# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
# distutils: language = c++
"""Compiled kernels of the local planner: trajectory rollout and scoring, map-grid distances,
the local costmap's obstacle update and inflation.

Each function restates one piece of ROS navigation (base_local_planner, costmap_2d) closely, in the
same arithmetic order, so that the same inputs give the same choices; the slow twins in
``tests/reference.py`` check them on seeded random scenes. The public wrapper with docstrings is
:mod:`mrexplore.robot.local_planner`. The hot kernels have a fast path that skips work which cannot
change the result (``create_trajectories``, ``inflate``, ``target_distance``, ``plan_seeds``) and
an exact path (``exact=True``, ``inflate_exact``) that tests and benchmarks hold it against.

Grids are ``(rows, cols) = (my, mx)`` in costmap_2d terms; a world point maps to a cell like
``Costmap2D::worldToMap``: refused left of / below the origin, then truncated, then bounds-checked.
Cost values are costmap_2d's: 0 free ... 252 inflated, 253 inscribed, 254 lethal, 255 unknown.
"""

import numpy as np

cimport numpy as cnp
from libc.math cimport INFINITY, NAN, ceil, cos, fabs, hypot, sin, sqrt
from libc.string cimport memcpy
from libcpp.vector cimport vector

cnp.import_array()

cdef unsigned char LETHAL = 254
cdef unsigned char NO_INFORMATION = 255
cdef unsigned char FREE = 0
# Trajectory::cost_ codes of base_local_planner: -1 footprint in collision, -2 a cell that the path
# or goal distance grid marks as obstacle or unreachable
cdef double COST_COLLISION = -1.0
cdef double COST_IMPOSSIBLE = -2.0
# finish_points: the trajectory's cost cannot win against the best so far (it may be illegal too)
cdef double NOT_CHOSEN = -4.0
# the "no heading distance yet" value of createTrajectories (DBL_MAX)
cdef double DBL_MAX_ = 1.7976931348623157e308
# footprints with more corners go the original way (each edge maps both of its corners)
cdef enum:
    MAX_CORNERS = 64


cdef struct Grid:
    const unsigned char* cost
    const double* path
    const double* goal
    int nx  # columns (size_x)
    int ny  # rows (size_y)
    double ox
    double oy
    double res
    # optional (NULL): per cell, an upper bound of the footprint outline's cost with the robot's
    # centre in that cell, at any yaw; >= LETHAL where the outline may meet a lethal or unknown
    # cell or leave the grid (see finish_points)
    const unsigned char* bound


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


cdef inline double footprint_cost_c(const Grid* g, const Footprint* fp, double x, double y,
                                    double th) noexcept nogil:
    """WorldModel::footprintCost + CostmapModel::footprintCost: the outline's worst cell.

    -1 lethal on the outline, -2 unknown on it, -3 centre or a corner off the grid.
    """
    return footprint_cost_trig(g, fp, x, y, cos(th), sin(th))


cdef double footprint_cost_trig(const Grid* g, const Footprint* fp, double x, double y,
                                double cos_th, double sin_th) noexcept nogil:
    """footprint_cost_c with the heading's cos and sin given. Each corner is mapped once (the
    original maps it for both of its edges, with the same result), but an edge's corners are
    checked in the original's order, so the first failure is the same.
    """
    cdef int cx, cy, i, j, k = fp.k
    cdef int mx[MAX_CORNERS]
    cdef int my[MAX_CORNERS]
    cdef bint ok[MAX_CORNERS]
    cdef double lc, fc = 0.0, px, py
    if k > MAX_CORNERS:
        return footprint_cost_edges(g, fp, x, y, cos_th, sin_th)
    if not world_to_map(g, x, y, &cx, &cy):
        return -3.0
    for i in range(k):
        px = x + (fp.xy[2 * i] * cos_th - fp.xy[2 * i + 1] * sin_th)
        py = y + (fp.xy[2 * i] * sin_th + fp.xy[2 * i + 1] * cos_th)
        ok[i] = world_to_map(g, px, py, &mx[i], &my[i])
    for i in range(k):
        j = i + 1 if i + 1 < k else 0  # the last edge closes the polygon
        if not ok[i] or not ok[j]:
            return -3.0
        lc = line_cost(g, mx[i], mx[j], my[i], my[j])
        if lc > fc:
            fc = lc
        if lc < 0:
            return lc
    return fc


cdef double footprint_cost_edges(const Grid* g, const Footprint* fp, double x, double y,
                                 double cos_th, double sin_th) noexcept nogil:
    """footprint_cost_trig as the original loops, both corners of each edge mapped per edge."""
    cdef int cx, cy, x0, y0, x1, y1, i, j
    cdef double lc, fc = 0.0, px0, py0, px1, py1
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
        fc = footprint_cost_c(g, fp, x_i, y_i, th_i)
        if fc < 0:
            t.cost = COST_COLLISION
            return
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
    g.bound = NULL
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
    g.bound = NULL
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


cdef struct Point:
    double x
    double y
    double th
    double cos_th  # cos(th) and sin(th), as the integration used them
    double sin_th
    int cell  # my * nx + mx of the centre


cdef struct Centres:
    # pass 1 of a lazy rollout: what generate reads at the centre cells, no outline walked yet
    int n  # points (num_steps)
    double occ  # the largest centre cost: a lower bound of generate's occ
    double path_dist  # at the last point
    double goal_dist


cdef struct Headings:
    # a rollout's headings and their cos and sin: they depend on the start, vth_samp and the
    # step count only (not on vx_samp), so the forward samples of one vth_samp mostly share them
    double vth_samp
    int steps
    bint full  # th, cos_th, sin_th hold the steps values
    int cap
    double* th
    double* cos_th
    double* sin_th


cdef struct Ramps:
    # the speed ramps of a call: computeNewVelocity from the start speed by +-acc_x * dt per step
    # (dt by step count). A sample's speed after step i is its ramp's clamped at its vx_samp: the
    # ramp only moves towards vx_samp, and a reached vx_samp stays (acc_x * dt >= 0)
    int cap  # largest step count held (0: none)
    char* up_full  # per step count: up[s * cap ...] holds its s speeds
    char* down_full
    double* up
    double* down


cdef struct Prep:
    # one sample's rollout set-up: its step count and dt, and its cached sequences (NULL: none)
    double vx_samp
    double vth_samp
    int n
    double dt
    Headings* hc
    const double* ramp
    bint up
    double end_x  # its last pose, once last_poses ran (cached samples only)
    double end_y


cdef void prepare(const Rollout* r, double th, double vx, double vth, double vx_samp,
                  double vth_samp, Headings* hc, Ramps* sc, Prep* p) noexcept nogil:
    """generate's step count and dt for a sample, with its headings and speed ramp filled in
    the caches by generate's own recurrences (``p.hc`` / ``p.ramp`` NULL where there is none)."""
    cdef double vmag = fabs(vx_samp), a, b, dt, th_i = th, vth_i = vth, vx_i = vx
    cdef int num_steps, i
    cdef char* full
    cdef double* ramp
    a = (vmag * r.sim_time) / r.sim_granularity
    b = fabs(vth_samp) / r.angular_sim_granularity
    num_steps = <int>((a if a > b else b) + 0.5)
    if num_steps == 0:
        num_steps = 1
    dt = r.sim_time / num_steps
    p.vx_samp = vx_samp
    p.vth_samp = vth_samp
    p.n = num_steps
    p.dt = dt
    p.up = vx_samp - vx >= 0  # computeNewVelocity's first test, at the start speed
    p.hc = NULL
    p.ramp = NULL
    if hc == NULL or sc == NULL or num_steps > hc.cap or not (num_steps <= sc.cap
                                                              and r.acc_x * dt >= 0):
        return
    if hc.steps != num_steps or hc.vth_samp != vth_samp:
        hc.steps = num_steps
        hc.vth_samp = vth_samp
        hc.full = False
    if not hc.full:  # generate's heading recurrence
        for i in range(num_steps):
            hc.th[i] = th_i
            hc.cos_th[i] = cos(th_i)
            hc.sin_th[i] = sin(th_i)
            if vth_i != vth_samp or r.acc_th * dt < 0:  # (a reached target stays)
                vth_i = new_velocity(vth_samp, vth_i, r.acc_th, dt)
            th_i = th_i + vth_i * dt
        hc.full = True
    ramp = &(sc.up if p.up else sc.down)[num_steps * sc.cap]
    full = &(sc.up_full if p.up else sc.down_full)[num_steps]
    if not full[0]:  # and the speed ramp
        a = r.acc_x * dt
        for i in range(num_steps):
            vx_i = vx_i + a if p.up else vx_i - a
            ramp[i] = vx_i
        full[0] = True
    p.hc = hc
    p.ramp = ramp


cdef void last_poses(double x, double y, Prep* p, Prep* q) noexcept nogil:
    """The last poses of two prepared, cached samples (``q`` NULL: one), in generate's
    arithmetic; two at once so that their dependent additions overlap."""
    cdef double ax = x, ay = y, bx = x, by = y, va, vb
    cdef int i, k = p.n - 1
    if q != NULL and q.n - 1 < k:
        k = q.n - 1
    if q != NULL:
        for i in range(k):
            va = _clamp(p.ramp[i], p.vx_samp, p.up)
            vb = _clamp(q.ramp[i], q.vx_samp, q.up)
            ax = ax + (va * p.hc.cos_th[i]) * p.dt
            ay = ay + (va * p.hc.sin_th[i]) * p.dt
            bx = bx + (vb * q.hc.cos_th[i]) * q.dt
            by = by + (vb * q.hc.sin_th[i]) * q.dt
        for i in range(k, q.n - 1):
            vb = _clamp(q.ramp[i], q.vx_samp, q.up)
            bx = bx + (vb * q.hc.cos_th[i]) * q.dt
            by = by + (vb * q.hc.sin_th[i]) * q.dt
        q.end_x = bx
        q.end_y = by
    else:
        k = 0
    for i in range(k, p.n - 1):
        va = _clamp(p.ramp[i], p.vx_samp, p.up)
        ax = ax + (va * p.hc.cos_th[i]) * p.dt
        ay = ay + (va * p.hc.sin_th[i]) * p.dt
    p.end_x = ax
    p.end_y = ay


cdef bint rollout_centres(const Grid* g, const Rollout* r, double x, double y, double th,
                          double vx, double vth, const Prep* p, vector[Point]* pts, Centres* c,
                          double best, bint ties_win) noexcept nogil:
    """generate's points, centre cells and distances without the footprint walks, for a
    prepared sample (a cached one after :func:`last_poses`). False if the trajectory is illegal
    for a reason found at a centre (off the grid, impossible cell), or if it cannot win against
    ``best`` (< 0: none yet; ``ties_win`` as in finish_points): its cost is at least
    ``occdist * occ`` (the distance terms are >= 0 and rounding is monotone), and occ only grows
    along the rollout.

    Legality does not depend on the order in which points are checked, so finding an illegal
    centre before an illegal outline gives the same verdict (the cost *code* may differ, -2
    instead of -1: only :func:`create_trajectories` uses this, and it reads only ``cost >= 0``).
    """
    cdef double dt = p.dt, cs, sn, vx_samp = p.vx_samp, vth_samp = p.vth_samp
    cdef double x_i = x, y_i = y, th_i = th, vx_i = vx, vth_i = vth
    cdef int num_steps = p.n, i
    cdef const Headings* hc = p.hc
    if <int>pts.size() < num_steps:
        pts.resize(num_steps)
    c.n = num_steps
    c.occ = 0.0
    if hc == NULL:  # no caches: the poses first, then the centres
        for i in range(num_steps):
            vx_i = new_velocity(vx_samp, vx_i, r.acc_x, dt)
            vth_i = new_velocity(vth_samp, vth_i, r.acc_th, dt)
            cs = cos(th_i)
            sn = sin(th_i)
            _put(pts, i, x_i, y_i, th_i, cs, sn)
            x_i = x_i + (vx_i * cs) * dt
            y_i = y_i + (vx_i * sn) * dt
            th_i = th_i + vth_i * dt
        if not _end_may_win(g, r, c, pts[0][num_steps - 1].x, pts[0][num_steps - 1].y, best,
                            ties_win):
            return False
        for i in range(num_steps):
            if not _centre_passes(g, r, c, pts, i, best, ties_win):
                return False
        return True
    # the last pose alone decides most samples; the rest are integrated again, points kept
    if not _end_may_win(g, r, c, p.end_x, p.end_y, best, ties_win):
        return False
    for i in range(num_steps):
        _put(pts, i, x_i, y_i, hc.th[i], hc.cos_th[i], hc.sin_th[i])
        if not _centre_passes(g, r, c, pts, i, best, ties_win):
            return False
        vx_i = _clamp(p.ramp[i], vx_samp, p.up)
        x_i = x_i + (vx_i * hc.cos_th[i]) * dt
        y_i = y_i + (vx_i * hc.sin_th[i]) * dt
    return True


cdef inline double _clamp(double ramp, double vg, bint up) noexcept nogil:
    """computeNewVelocity's speed on a ramp towards ``vg`` (its comparisons, its values)."""
    if up:
        return vg if vg < ramp else ramp
    return vg if vg > ramp else ramp


cdef inline void _put(vector[Point]* pts, int i, double x, double y, double th, double cs,
                      double sn) noexcept nogil:
    cdef Point* p = &pts[0][i]
    p.x = x
    p.y = y
    p.th = th
    p.cos_th = cs
    p.sin_th = sn


cdef inline bint _end_may_win(const Grid* g, const Rollout* r, Centres* c, double x, double y,
                              double best, bint ties_win) noexcept nogil:
    """The cost's distance terms are the last point's, and its centre cost is part of occ: a
    lower bound of the cost before any other cell is read. False if the last point is off the
    grid or impossible, or if the bound loses against ``best``."""
    cdef int cx, cy, n
    if not world_to_map(g, x, y, &cx, &cy):
        return False
    n = cy * g.nx + cx
    c.path_dist = g.path[n]
    c.goal_dist = g.goal[n]
    if r.impossible <= c.goal_dist or r.impossible <= c.path_dist:
        return False
    return not (best >= 0 and _loses(centres_cost(r, c, g.cost[n]), best, ties_win))


cdef inline bint _centre_passes(const Grid* g, const Rollout* r, Centres* c, vector[Point]* pts,
                                int i, double best, bint ties_win) noexcept nogil:
    """Point ``i``'s centre cell: False if off the grid or impossible, or if occ with it loses."""
    cdef int cx, cy, n
    cdef double cell
    if not world_to_map(g, pts[0][i].x, pts[0][i].y, &cx, &cy):
        return False
    n = cy * g.nx + cx
    pts[0][i].cell = n
    cell = g.cost[n]
    if cell > c.occ:
        c.occ = cell
        if best >= 0 and _loses(r.occdist * c.occ, best, ties_win):
            return False
    return not (r.impossible <= g.goal[n] or r.impossible <= g.path[n])


cdef inline bint _loses(double lower_bound, double best, bint ties_win) noexcept nogil:
    """A cost of at least ``lower_bound`` cannot be chosen over ``best``."""
    return lower_bound > best or (lower_bound == best and not ties_win)


cdef inline double centres_cost(const Rollout* r, const Centres* c, double occ) noexcept nogil:
    """generate's cost with ``occ``, in its arithmetic order (monotone in ``occ``)."""
    return r.pdist * c.path_dist + c.goal_dist * r.gdist + r.occdist * occ


cdef double finish_points(const Grid* g, const Footprint* fp, const Rollout* r,
                          const vector[Point]* pts, const Centres* c, double* first_fc,
                          double best, bint ties_win) noexcept nogil:
    """Pass 2: generate's cost of a trajectory whose centres passed (-1 if an outline collides),
    or ``NOT_CHOSEN`` once its cost is known to lose against ``best`` (< 0: none yet) under the
    caller's rule (``ties_win``: a cost equal to ``best`` wins).

    An outline is walked only where it can matter: where ``g.bound`` (NULL: everywhere) says it
    may be illegal or exceed the occ found so far. occ is a maximum and legality holds for all
    points or not, so the order of points does not change the result: the first point (shared
    by every trajectory of one sampling, walked once: ``first_fc``, NaN until then), then from
    the last point back, where trajectories that close in on an obstacle cost most, so that occ
    rises early and the remaining bounds fall below it.
    """
    cdef double occ = c.occ, fc, lo
    cdef int i, k
    cdef unsigned char b
    for k in range(c.n):
        i = 0 if k == 0 else c.n - k
        if g.bound != NULL:
            b = g.bound[pts[0][i].cell]
            if b < LETHAL and b <= occ:
                continue
        if best >= 0 and not (i == 0 and first_fc[0] == first_fc[0]):
            # the corners are cells of the outline: their worst is a lower bound of its cost
            # (and an illegal corner makes the outline illegal), for 8 lookups instead of a walk
            fc = corners_cost(g, fp, &pts[0][i])
            if fc < 0:
                return COST_COLLISION
            if fc > occ and _loses(centres_cost(r, c, fc), best, ties_win):
                return NOT_CHOSEN
        fc = _outline(g, fp, pts, i, first_fc)
        if fc < 0:
            return COST_COLLISION
        if fc > occ:
            occ = fc
            if best >= 0:
                lo = centres_cost(r, c, occ)
                if _loses(lo, best, ties_win):
                    return NOT_CHOSEN
    return centres_cost(r, c, occ)


cdef double corners_cost(const Grid* g, const Footprint* fp, const Point* p) noexcept nogil:
    """The worst cell under the outline's corners at point ``p`` (< 0: a corner off the grid,
    lethal or unknown, which footprint_cost_trig also finds illegal)."""
    cdef int i, mx, my
    cdef double worst = 0.0, px, py, pc
    if not world_to_map(g, p.x, p.y, &mx, &my):
        return -3.0
    for i in range(fp.k):
        px = p.x + (fp.xy[2 * i] * p.cos_th - fp.xy[2 * i + 1] * p.sin_th)
        py = p.y + (fp.xy[2 * i] * p.sin_th + fp.xy[2 * i + 1] * p.cos_th)
        if not world_to_map(g, px, py, &mx, &my):
            return -3.0
        pc = point_cost(g, mx, my)
        if pc < 0:
            return pc
        if pc > worst:
            worst = pc
    return worst


cdef inline double _outline(const Grid* g, const Footprint* fp, const vector[Point]* pts, int i,
                            double* first_fc) noexcept nogil:
    cdef const Point* p = &pts[0][i]
    if i == 0:
        if first_fc[0] != first_fc[0]:
            first_fc[0] = footprint_cost_trig(g, fp, p.x, p.y, p.cos_th, p.sin_th)
        return first_fc[0]
    return footprint_cost_trig(g, fp, p.x, p.y, p.cos_th, p.sin_th)


def create_trajectories(const unsigned char[:, ::1] cost, const double[:, ::1] path_dist,
                        const double[:, ::1] goal_dist, double origin_x, double origin_y,
                        double resolution, const double[:, ::1] footprint, tuple scoring,
                        double x, double y, double th, double vx, double vth, double min_vel_x,
                        double max_vel_x, double min_vel_theta, double max_vel_theta,
                        int vx_samples, int vtheta_samples, double min_in_place_vel_theta,
                        double heading_lookahead, bint escaping, bint stuck_left,
                        bint stuck_right, const unsigned char[:, ::1] bound=None,
                        bint exact=False):
    """The sampling part of TrajectoryPlanner::createTrajectories (non-holonomic): the forward
    samples (unless escaping), then the in-place rotations with the heading rule.

    The fast path (default) gives the same choice as ``exact=True`` (every trajectory rolled out
    by ``generate``, every outline walked), with less work: a trajectory's poses are integrated
    first and its last cell read (the cost's distance terms), then its centre cells (pass 1,
    :func:`rollout_centres`); its outlines are walked (pass 2, :func:`finish_points`) only if,
    with the centre costs as a lower bound of occ, it could still beat the best so far, and only
    at points where ``bound`` (an upper bound of the outline cost per cell, e.g. :func:`box_max`
    with a box that holds the footprint, or :func:`inflate`'s) says the outline may be illegal
    or raise occ. Forward samples of one vtheta share their headings and their cos and sin,
    samples of one step count their speed ramps.

    Returns:
        ``(xv, thv, cost)`` of the best trajectory; ``cost < 0`` when none is legal.
    """
    cdef Grid g
    cdef Footprint fp
    cdef Rollout r
    cdef Traj best, comp
    cdef Centres cen
    cdef vector[Point] pts
    cdef double dvx, dvth, vx_samp, vth_samp, lim, heading_dist, x_r, y_r, ahead, c, first_fc
    cdef int i, j, cx, cy, cap
    cdef bint turn
    cdef vector[Headings] heads
    cdef vector[double] head_values, speed_values
    cdef vector[char] speeds_full
    cdef Ramps speeds
    cdef Prep now, then
    cdef bint paired
    cdef vector[double] vth_fwd
    setup(&g, &fp, &r, cost, path_dist, goal_dist, origin_x, origin_y, resolution, footprint,
          scoring)
    if bound is not None:
        g.bound = &bound[0, 0]
    with nogil:
        # the forward samples' step counts: |vth_samp| stays within the theta window (rounding
        # aside: a longer rollout goes without the caches)
        cap = <int>(max(fabs(min_vel_theta), fabs(max_vel_theta)) / r.angular_sim_granularity
                    + max(fabs(min_vel_x), fabs(max_vel_x)) * r.sim_time / r.sim_granularity) + 2
        if not 0 < cap <= 2000:  # absurd settings: no caches rather than huge ones
            cap = 0
        heads.resize(vtheta_samples if vtheta_samples > 0 else 0)
        head_values.resize(3 * cap * heads.size() + 1)
        for j in range(<int>heads.size()):
            heads[j].steps = -1
            heads[j].full = False
            heads[j].cap = cap
            heads[j].th = &head_values[3 * j * cap]
            heads[j].cos_th = &head_values[(3 * j + 1) * cap]
            heads[j].sin_th = &head_values[(3 * j + 2) * cap]
        speeds.cap = cap if cap <= 256 else 0  # 2 * (cap + 1) * cap values
        speed_values.resize(2 * (speeds.cap + 1) * speeds.cap + 1)
        speeds_full.resize(2 * (speeds.cap + 1))
        speeds.up = &speed_values[0]
        speeds.down = &speed_values[(speeds.cap + 1) * speeds.cap]
        speeds.up_full = &speeds_full[0]
        speeds.down_full = &speeds_full[speeds.cap + 1]
        first_fc = NAN
        dvx = (max_vel_x - min_vel_x) / (vx_samples - 1)
        dvth = (max_vel_theta - min_vel_theta) / (vtheta_samples - 1)
        vx_samp = min_vel_x
        best.cost = -1.0
        best.xv = 0.0
        best.thv = 0.0
        # the theta samples of the forward loop: 0 first, then min_vel_theta upwards
        # (accumulated like the original)
        vth_fwd.resize(vtheta_samples if vtheta_samples > 0 else 0)
        vth_samp = 0.0
        for j in range(vtheta_samples):
            vth_fwd[j] = vth_samp
            vth_samp = min_vel_theta if j == 0 else vth_samp + dvth
        if not escaping:
            for i in range(vx_samples):
                for j in range(vtheta_samples):
                    vth_samp = vth_fwd[j]
                    if exact:
                        generate(&g, &fp, &r, x, y, th, vx, vth, vx_samp, vth_samp, &comp)
                        c = comp.cost
                    else:
                        if j % 2 == 0:  # set up this sample and the next, last poses together
                            prepare(&r, th, vx, vth, vx_samp, vth_samp, &heads[j], &speeds, &now)
                            if j + 1 < vtheta_samples:
                                prepare(&r, th, vx, vth, vx_samp, vth_fwd[j + 1], &heads[j + 1],
                                        &speeds, &then)
                            paired = j + 1 < vtheta_samples and then.hc != NULL
                            if now.hc != NULL:
                                last_poses(x, y, &now, &then if paired else NULL)
                            elif paired:
                                last_poses(x, y, &then, NULL)
                        if not rollout_centres(&g, &r, x, y, th, vx, vth,
                                               &now if j % 2 == 0 else &then, &pts, &cen,
                                               best.cost, False):
                            c = COST_COLLISION
                        elif best.cost >= 0 and not centres_cost(&r, &cen, cen.occ) < best.cost:
                            c = NOT_CHOSEN  # its cost is at least this bound
                        else:
                            c = finish_points(&g, &fp, &r, &pts, &cen, &first_fc, best.cost, False)
                    if c >= 0 and (c < best.cost or best.cost < 0):
                        best.cost = c
                        best.xv = vx_samp
                        best.thv = vth_samp
                vx_samp += dvx
        vth_samp = min_vel_theta
        heading_dist = DBL_MAX_
        for i in range(vtheta_samples):
            if vth_samp > 0:
                lim = vth_samp if vth_samp > min_in_place_vel_theta else min_in_place_vel_theta
            else:
                lim = vth_samp if vth_samp < -min_in_place_vel_theta else -min_in_place_vel_theta
            if exact:
                generate(&g, &fp, &r, x, y, th, vx, vth, 0.0, lim, &comp)
                c = comp.cost
            else:
                # the forward sample of this vth_samp came first: its headings may serve
                prepare(&r, th, vx, vth, 0.0, lim, &heads[i + 1 if i + 1 < vtheta_samples else 0]
                        if heads.size() > 0 else NULL, &speeds, &now)
                if now.hc != NULL:
                    last_poses(x, y, &now, NULL)
                if not rollout_centres(&g, &r, x, y, th, vx, vth, &now, &pts, &cen, best.cost,
                                       True):
                    c = COST_COLLISION
                else:
                    comp.end_x = pts[cen.n - 1].x
                    comp.end_y = pts[cen.n - 1].y
                    comp.end_th = pts[cen.n - 1].th
                    c = 0.0  # decided below, after the rules that do not need the cost
            # best.yv != 0 never holds for a non-holonomic robot
            if c >= 0 and (vth_samp > dvth or vth_samp < -1 * dvth):
                x_r = comp.end_x + heading_lookahead * cos(comp.end_th)
                y_r = comp.end_y + heading_lookahead * sin(comp.end_th)
                turn = (vth_samp < 0 and not stuck_left) or (vth_samp > 0 and not stuck_right)
                if turn and world_to_map(&g, x_r, y_r, &cx, &cy):
                    ahead = g.goal[cy * g.nx + cx]
                    if ahead < heading_dist:
                        if not exact:
                            if best.cost >= 0 and centres_cost(&r, &cen, cen.occ) > best.cost:
                                c = NOT_CHOSEN
                            else:
                                c = finish_points(&g, &fp, &r, &pts, &cen, &first_fc, best.cost, True)
                        if c >= 0 and (c <= best.cost or best.cost < 0):
                            best.cost = c
                            best.xv = 0.0
                            best.thv = lim
                            heading_dist = ahead
            vth_samp += dvth
    return best.xv, best.thv, best.cost


def target_distance(const unsigned char[:, ::1] cost, const unsigned char[:, ::1] within_robot,
                    const cnp.int64_t[:, ::1] seeds, double[:, ::1] out):
    """MapGrid::computeTargetDistance from ``seeds`` (k, 2) cells ``(row, col)``: 4-connected
    breadth-first distance [cells]; lethal, inscribed and unknown cells outside the robot get
    ``rows * cols`` (obstacleCosts), cells never reached ``rows * cols + 1`` (unreachable).

    With unit steps the values do not depend on the order in which cells are expanded (a cell's
    distance is its shortest path's length, an obstacle is valued once a reached cell touches
    it), so the search runs on a padded copy whose border is never entered: no edge tests.
    """
    cdef int ny = cost.shape[0], nx = cost.shape[1], k = seeds.shape[0], r, c, w = nx + 2
    cdef vector[int] work
    cdef vector[int] queue
    cdef unsigned char v
    with nogil:
        # distances in int (exact, half the memory of doubles) until the end; the codes of
        # _grid_bfs: unseen free, blocked (lethal / inscribed / unknown, not under the robot),
        # obstacle (a blocked cell a reached cell touched), border (the padding)
        work.assign(w * (ny + 2), _BORDER)
        queue.resize(nx * ny + k + 1)
        for r in range(ny):
            for c in range(nx):
                v = cost[r, c]
                work[(r + 1) * w + c + 1] = _BLOCKED if (not within_robot[r, c] and (
                    v == LETHAL or v == LETHAL - 1 or v == NO_INFORMATION)) else _UNSEEN
        if k > 0:
            _grid_bfs(&work[0], w, &queue[0], seeds, 0, k)
        if nx * ny > 0:
            _write_distances(&work[0], w, ny, nx, &out[0, 0])


cdef int _UNSEEN = -1, _OBSTACLE = -2, _BORDER = -3, _BLOCKED = -4  # target_distances' codes


cdef void _grid_bfs(int* work, int w, int* queue, const cnp.int64_t[:, ::1] seeds, int first,
                    int last) noexcept nogil:
    """4-connected breadth-first distances on a padded code grid of width ``w`` (see
    :func:`target_distance`) from the seeds ``first .. last - 1``."""
    cdef int head = 0, tail = 0, i, n, cxy, nb, j, here
    cdef int offs[4]
    offs[0] = -1
    offs[1] = 1
    offs[2] = -w
    offs[3] = w
    for i in range(first, last):
        n = <int>((seeds[i, 0] + 1) * w + seeds[i, 1] + 1)
        work[n] = 0
        queue[tail] = n
        tail += 1
    while head < tail:
        cxy = queue[head]
        head += 1
        here = work[cxy] + 1
        for j in range(4):
            nb = cxy + offs[j]
            if work[nb] == _UNSEEN:
                work[nb] = here
                queue[tail] = nb
                tail += 1
            elif work[nb] == _BLOCKED:
                work[nb] = _OBSTACLE


cdef void _write_distances(const int* work, int w, int ny, int nx, double* out) noexcept nogil:
    cdef int r, c, n
    cdef const int* row
    cdef double* dst
    cdef double obstacle = <double>(nx * ny), unreachable = <double>(nx * ny + 1)
    for r in range(ny):
        row = work + (r + 1) * w + 1
        dst = out + r * nx
        for c in range(nx):
            n = row[c]
            dst[c] = <double>n if n >= 0 else (obstacle if n == _OBSTACLE else unreachable)


# target_distances' search state, kept between calls (the padding's codes never change; the
# queue only grows): it runs with the GIL held, so the state is not shared between threads
cdef vector[int] _td_work, _td_goal, _td_queue
cdef int _td_code[256]
for _v in range(256):
    _td_code[_v] = _BLOCKED if _v in (LETHAL, LETHAL - 1, NO_INFORMATION) else _UNSEEN


def target_distances(const unsigned char[:, ::1] cost, corners, const cnp.int64_t[:, ::1] seeds,
                     double[:, ::1] path_out, double[:, ::1] goal_out):
    """Both map grids of one planner call in one pass over the costmap: ``path_out`` =
    :func:`target_distance` from ``seeds`` with the cells of :func:`polygon_cells` for
    ``corners`` (k, 2) ``(mx, my)`` as ``within_robot`` (None: no cells), ``goal_out`` = the
    same from the last seed alone with no cells spared (both all unreachable without seeds).

    The same values as the two calls: the blocked cells are classified once (by a table of
    the 256 costs), copied for the goal search, and the footprint's cells opened for the path
    search; the padded grids and the queue are kept between calls.
    """
    cdef int ny = cost.shape[0], nx = cost.shape[1], k = seeds.shape[0], r, c, w = nx + 2, x, y
    cdef size_t size = <size_t>(w * (ny + 2))
    cdef vector[int] lo, hi
    cdef const cnp.int64_t[:, ::1] cv
    cdef int* row
    cdef const unsigned char* src
    if _td_work.size() != size:
        _td_work.assign(size, _BORDER)
        _td_goal.assign(size, _BORDER)
    if _td_queue.size() < <size_t>(nx * ny + k + 1):
        _td_queue.resize(nx * ny + k + 1)
    for r in range(ny):
        row = &_td_work[0] + (r + 1) * w + 1
        src = &cost[r, 0]
        for c in range(nx):
            row[c] = _td_code[src[c]]
    memcpy(&_td_goal[0], &_td_work[0], size * sizeof(int))
    if k > 0:
        _grid_bfs(&_td_goal[0], w, &_td_queue[0], seeds, k - 1, k)
    if nx * ny > 0:
        _write_distances(&_td_goal[0], w, ny, nx, &goal_out[0, 0])
    if corners is not None:
        cv = corners
        _polygon_columns(ny, nx, cv, &lo, &hi)
        for x in range(nx):
            for y in range(lo[x], hi[x] + 1):
                if _td_work[(y + 1) * w + x + 1] == _BLOCKED:
                    _td_work[(y + 1) * w + x + 1] = _UNSEEN
    if k > 0:
        _grid_bfs(&_td_work[0], w, &_td_queue[0], seeds, 0, k)
    if nx * ny > 0:
        _write_distances(&_td_work[0], w, ny, nx, &path_out[0, 0])


def plan_window(const double[:, ::1] plan, double x, double y, double threshold):
    """transformGlobalPlan's window of ``plan`` (n, 2) [m] around ``(x, y)``: ``(i, j)`` with
    ``plan[i]`` the first point within ``threshold`` [m] (squared distances, as
    ``local_planner``'s numpy: ``dx * dx + dy * dy <= threshold * threshold``) and ``plan[j - 1]``
    the first point after it beyond (``j = n``: none); ``(-1, -1)`` when no point is within."""
    cdef Py_ssize_t n = plan.shape[0], i = 0, j
    cdef double t2 = threshold * threshold, dx, dy
    while i < n:
        dx = x - plan[i, 0]
        dy = y - plan[i, 1]
        if dx * dx + dy * dy <= t2:
            break
        i += 1
    if i == n:
        return -1, -1
    for j in range(i, n):
        dx = x - plan[j, 0]
        dy = y - plan[j, 1]
        if dx * dx + dy * dy > t2:
            return i, j + 1
    return i, n


def plan_seeds(const double[:, ::1] points, double resolution, double origin_x, double origin_y,
               int rows, int cols):
    """The map-grid seeds of a plan window: MapGrid::adjustPlanResolution's points (``points``
    (n, 2) [m], with points added so that consecutive ones are at most ``resolution`` apart, in
    ``local_planner.densify``'s arithmetic), mapped to cells like worldToMap, and the first run of
    them that lies in the ``rows`` x ``cols`` window.

    Returns:
        int64 (k, 2) cells ``(row, col)``, in plan order (k = 0: no point in the window).
    """
    cdef int n = points.shape[0], i, j, steps, mx, my
    cdef bint dense = False, started = False, inside
    cdef double dx, dy, gap, px, py, ddx, ddy
    cdef vector[cnp.int64_t] cells
    with nogil:
        for i in range(n - 1):  # does any gap need points? (else the plan is used as it is)
            dx = points[i + 1, 0] - points[i, 0]
            dy = points[i + 1, 1] - points[i, 1]
            gap = hypot(dx, dy)
            if gap * gap > resolution * resolution and ceil(gap / resolution) != 1:
                dense = True
                break
        for i in range(n):
            if i < n - 1 and dense:
                dx = points[i + 1, 0] - points[i, 0]
                dy = points[i + 1, 1] - points[i, 1]
                gap = hypot(dx, dy)
                steps = <int>ceil(gap / resolution) if gap * gap > resolution * resolution else 1
            else:
                steps = 1
            ddx = dx / steps if dense and i < n - 1 else 0.0
            ddy = dy / steps if dense and i < n - 1 else 0.0
            for j in range(steps):
                if dense and i < n - 1:
                    px = points[i, 0] + j * ddx
                    py = points[i, 1] + j * ddy
                else:
                    px = points[i, 0]
                    py = points[i, 1]
                inside = px >= origin_x and py >= origin_y
                if inside:
                    mx = <int>((px - origin_x) / resolution)
                    my = <int>((py - origin_y) / resolution)
                    inside = mx < cols and my < rows
                if inside:
                    started = True
                    cells.push_back(my)
                    cells.push_back(mx)
                elif started:
                    break
            if started and not inside:
                break
    out = np.empty((cells.size() // 2, 2), dtype=np.int64)
    cdef cnp.int64_t[:, ::1] o = out
    for i in range(<int>(cells.size() // 2)):
        o[i, 0] = cells[2 * i]
        o[i, 1] = cells[2 * i + 1]
    return out


def fill_polygon(unsigned char[:, ::1] grid, const cnp.int64_t[:, ::1] corners, unsigned char value):
    """``grid[polygon_cells(...)] = value`` without the mask: the cells of
    :func:`polygon_cells` for ``corners`` (k, 2) cells ``(mx, my)`` set to ``value``."""
    cdef int rows = grid.shape[0], cols = grid.shape[1], x, y
    cdef vector[int] lo, hi
    _polygon_columns(rows, cols, corners, &lo, &hi)
    for x in range(cols):
        for y in range(lo[x], hi[x] + 1):
            grid[y, x] = value


cdef void _polygon_columns(int rows, int cols, const cnp.int64_t[:, ::1] corners, vector[int]* lo,
                           vector[int]* hi) noexcept:
    """Per column, the lowest and highest outline cell (lo > hi: none), as polygon_cells walks."""
    cdef int k = corners.shape[0], i, j, x, y, x0, y0, x1, y1, deltax, deltay
    cdef int xinc1, xinc2, yinc1, yinc2, den, num, numadd, numpixels, cur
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
                if y < lo[0][x]:
                    lo[0][x] = y
                if y > hi[0][x]:
                    hi[0][x] = y
            num += numadd
            if num >= den:
                num -= den
                x += xinc1
                y += yinc1
            x += xinc2
            y += yinc2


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
            unsigned char[:, ::1] out, const unsigned char[::1] bound_by_d2=None, int margin=0,
            unsigned char[:, ::1] bound=None):
    """InflationLayer::updateCosts over a whole grid: ``out`` = max(obstacles, inflation), the
    inflation cost read from ``cost_by_d2`` by the squared cell distance [cells^2] to the nearest
    lethal cell (0 beyond the table).

    With ``bound`` (same shape), also ``bound`` = ``bound_by_d2[d2]`` (0 beyond that table), and
    255 within ``margin`` cells of the grid's edge: the local costmap's outline bound.

    Exact squared Euclidean distances: per row the distance to the nearest lethal cell of the
    row, then per column the lower envelope of parabolas (Felzenszwalb & Huttenlocher 2012) over
    the rows whose row distance can still give a distance inside the tables; others cannot, so the
    distances that matter are exact and the rest are at least the tables' length.
    """
    cdef int ny = obstacles.shape[0], nx = obstacles.shape[1], r, c, k, q, last, dist
    cdef int top = cost_by_d2.shape[0], btop = 0, limit, n_sites, far
    cdef double s
    cdef vector[int] horiz, site, fsite
    cdef vector[double] z
    cdef const unsigned char* obs = &obstacles[0, 0]
    cdef unsigned char* dst = &out[0, 0]
    cdef unsigned char* bnd = NULL
    cdef const unsigned char* cost_tab = &cost_by_d2[0]
    cdef const unsigned char* bound_tab = NULL
    if bound is not None:
        bnd = &bound[0, 0]
        btop = bound_by_d2.shape[0]
        bound_tab = &bound_by_d2[0]
    limit = top if top > btop else btop  # d2 >= limit reads 0 from both tables
    far = nx + ny + 1  # "no lethal cell in this row": far * far > any grid distance
    with nogil:
        horiz.resize(nx * ny)
        site.resize(ny)
        fsite.resize(ny)
        z.resize(ny + 1)
        for r in range(ny):  # 1. row distances, two sweeps
            last = -far
            for c in range(nx):
                if obs[r * nx + c] == LETHAL:
                    last = c
                horiz[r * nx + c] = c - last
            last = nx + far
            for c in range(nx - 1, -1, -1):
                if obs[r * nx + c] == LETHAL:
                    last = c
                if last - c < horiz[r * nx + c]:
                    horiz[r * nx + c] = last - c
        for c in range(nx):  # 2. per column, the lower envelope of the useful rows' parabolas
            n_sites = 0
            for r in range(ny):
                dist = horiz[r * nx + c]
                if dist < far and dist * dist < limit:
                    site[n_sites] = r
                    fsite[n_sites] = dist * dist
                    n_sites += 1
            if n_sites == 0:
                for r in range(ny):
                    _inflated_cell(obs, cost_tab, top, bound_tab, btop, dst, bnd, margin, ny, nx,
                                   r, c, limit)
                continue
            k = 0
            z[0] = -INFINITY
            z[1] = INFINITY
            for q in range(1, n_sites):
                while True:
                    s = (<double>(fsite[q] + site[q] * site[q]) - <double>(fsite[k] + site[k] * site[k])) \
                        / (2.0 * site[q] - 2.0 * site[k])
                    if s <= z[k]:
                        k -= 1
                        continue
                    break
                k += 1
                site[k] = site[q]
                fsite[k] = fsite[q]
                z[k] = s
                z[k + 1] = INFINITY
            k = 0
            for r in range(ny):  # 3. each cell's cost (and bound) from its squared distance
                while z[k + 1] < r:
                    k += 1
                _inflated_cell(obs, cost_tab, top, bound_tab, btop, dst, bnd, margin, ny, nx,
                               r, c, (r - site[k]) * (r - site[k]) + fsite[k])


cdef inline void _inflated_cell(const unsigned char* obs, const unsigned char* cost_by_d2, int top,
                                const unsigned char* bound_by_d2, int btop, unsigned char* dst,
                                unsigned char* bnd, int margin, int ny, int nx, int r, int c,
                                int dist) noexcept nogil:
    """inflate's cell ``(r, c)`` at squared distance ``dist``: max(obstacle, inflation cost), and
    its bound (255 within ``margin`` of the edge)."""
    cdef int n = r * nx + c
    cdef unsigned char inf_cost = cost_by_d2[dist] if dist < top else 0, o = obs[n]
    dst[n] = o if o > inf_cost else inf_cost
    if bnd != NULL:
        if r < margin or c < margin or r >= ny - margin or c >= nx - margin:
            bnd[n] = 255
        else:
            bnd[n] = bound_by_d2[dist] if dist < btop else 0


def inflate_exact(const unsigned char[:, ::1] obstacles, const unsigned char[::1] cost_by_d2,
            unsigned char[:, ::1] out):
    """:func:`inflate` as it was first written (a plain two-pass distance transform of the whole
    grid in doubles): the exact path that tests and benchmarks hold the fast one against."""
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
                     const double[:, ::1] points, double obstacle_range, double raytrace_range,
                     bint exact=False):
    """ObstacleLayer::updateBounds for one laser observation: clear along every ray (to the
    grid's edge, at most ``raytrace_range``), then mark end points nearer than
    ``obstacle_range`` [m] to the sensor.

    A ray clears the cells of a line from the sensor's cell to its end cell, nothing else, and
    clearing twice clears nothing more: a ray whose end cell is the previous ray's is skipped
    (neighbouring beams often end in one cell), unless ``exact`` (every ray walked, as the
    original), which gives the same grid.
    """
    cdef Grid g
    cdef int n = points.shape[0], i, x0, y0, x1, y1, mx, my, last_x = -1, last_y = -1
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
                if x1 == last_x and y1 == last_y and not exact:
                    continue
                last_x = x1
                last_y = y1
                clear_line(&obstacles[0, 0], g.nx, x0, y0, x1, y1, cells_range)
        for i in range(n):
            wx = points[i, 0]
            wy = points[i, 1]
            if (wx - sensor_x) * (wx - sensor_x) + (wy - sensor_y) * (wy - sensor_y) >= sq_range:
                continue
            if not world_to_map(&g, wx, wy, &mx, &my):
                continue
            obstacles[my, mx] = LETHAL


def footprint_corners(const double[:, ::1] footprint, double x, double y, double yaw,
                      double origin_x, double origin_y, double resolution, int rows, int cols):
    """The footprint's corner cells at a pose, in ``LocalCostmap.footprint_corners``' numpy
    arithmetic (the same operations per corner; the build contracts no ``a * b + c``): int64
    (k, 2) cells ``(mx, my)``, or None if a corner lies off the ``rows`` x ``cols`` window.

    ``footprint`` (k, 2) robot-frame points [m]; ``x, y`` [m], ``yaw`` [rad] the pose; a corner
    left of / below the origin, or whose cell reaches ``cols`` / ``rows``, is off the window.
    """
    cdef int k = footprint.shape[0], i
    cdef double c = cos(yaw), s = sin(yaw), fx, fy
    cdef vector[double] wx, wy
    wx.resize(k)
    wy.resize(k)
    for i in range(k):  # 1. the corners in the world frame, all before any test (as numpy)
        fx = footprint[i, 0]
        fy = footprint[i, 1]
        wx[i] = x + (fx * c - fy * s)
        wy[i] = y + (fx * s + fy * c)
    for i in range(k):  # 2. left of / below the origin
        if wx[i] < origin_x or wy[i] < origin_y:
            return None
    out = np.empty((k, 2), dtype=np.int64)
    cdef cnp.int64_t[:, ::1] o = out
    for i in range(k):  # 3. cells (truncation, as astype), then past the far edges
        o[i, 0] = <cnp.int64_t>((wx[i] - origin_x) / resolution)
        o[i, 1] = <cnp.int64_t>((wy[i] - origin_y) / resolution)
    for i in range(k):
        if o[i, 0] >= cols or o[i, 1] >= rows:
            return None
    return out


def polygon_cells(int rows, int cols, const cnp.int64_t[:, ::1] corners):
    """Costmap2D::convexFillCells: the outline of the polygon with ``corners`` (k, 2) cells
    ``(mx, my)`` and, per column, every cell between its lowest and highest outline cell.

    Returns:
        bool (rows, cols) mask.
    """
    mask = np.zeros((rows, cols), dtype=np.bool_)
    fill_polygon(mask.view(np.uint8), corners, 1)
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
