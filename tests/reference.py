"""Slow, obviously-correct twins of the compiled kernels, for differential tests.

Each twin restates what its kernel promises, in plain Python loops over cells and beams, with no
grid walk, no distance-field march and no cleverness; the tests check the fast kernels against them
on seeded random scenes. Positions are in metres and cells follow the project's rule
``row = floor((y - origin_y) / res)``, ``col = floor((x - origin_x) / res)``.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph

from mrexplore.grid import FREE, UNKNOWN, GridSpec


def _slab(sx: float, sy: float, dx: float, dy: float, x0: float, x1: float, y0: float,
          y1: float) -> tuple[float, float]:
    """Parameters ``(t_in, t_out)`` of the line ``s + t d`` inside the closed square
    ``[x0, x1] x [y0, y1]`` (slab method); ``t_in > t_out`` when the line misses it."""
    t_in, t_out = -math.inf, math.inf
    for s, d, lo, hi in ((sx, dx, x0, x1), (sy, dy, y0, y1)):
        if d == 0.0:
            if s < lo or s > hi:
                return math.inf, -math.inf
            continue
        a = (lo - s) / d
        b = (hi - s) / d
        t_in = max(t_in, min(a, b))
        t_out = min(t_out, max(a, b))
    return t_in, t_out


def _square(spec: GridSpec, row: int, col: int) -> tuple[float, float, float, float]:
    """``(x0, x1, y0, y1)`` [m] of a cell's square."""
    x0 = spec.origin_x + col * spec.resolution
    y0 = spec.origin_y + row * spec.resolution
    return x0, x0 + spec.resolution, y0, y0 + spec.resolution


def _cell(spec: GridSpec, x: float, y: float) -> tuple[int, int]:
    return (math.floor((y - spec.origin_y) / spec.resolution),
            math.floor((x - spec.origin_x) / spec.resolution))


def ray_hit_reference(blocked: np.ndarray, spec: GridSpec, sx: float, sy: float, angle: float,
                      max_range: float) -> float:
    """Range [m] from ``(sx, sy)`` along ``angle`` to the first blocked cell, or ``inf``.

    Every blocked cell's closed square is intersected with the ray (touching an edge or a corner
    counts as a hit); the answer is the smallest entry parameter ``t >= 0`` if it is at most
    ``max_range``. A ray that starts in a blocked cell returns 0; a ray that starts off the grid
    returns ``inf`` (like the kernel, which only walks the grid).
    """
    sx, sy = float(sx), float(sy)  # Python floats: a tiny direction divides to inf, silently
    rows, cols = blocked.shape
    r0, c0 = _cell(spec, sx, sy)
    if not (0 <= r0 < rows and 0 <= c0 < cols):
        return math.inf
    if blocked[r0, c0]:
        return 0.0
    dx, dy = math.cos(angle), math.sin(angle)
    best = math.inf
    for row, col in zip(*np.nonzero(blocked), strict=True):
        t_in, t_out = _slab(sx, sy, dx, dy, *_square(spec, int(row), int(col)))
        if t_in <= t_out and t_out >= 0.0:
            best = min(best, max(t_in, 0.0))
    return best if best <= max_range else math.inf


def ray_cells(spec: GridSpec, sx: float, sy: float, angle: float, length: float
              ) -> list[tuple[float, float, int, int]]:
    """``(t_in, t_out, row, col)`` of every grid cell the ray from ``(sx, sy)`` along ``angle``
    crosses with positive length and enters at ``t_in <= length`` [m], in the order it enters
    them (each cell's square clipped by the slab method; ``t_in`` is 0 for the start cell)."""
    sx, sy = float(sx), float(sy)
    dx, dy = math.cos(angle), math.sin(angle)
    reach = length + 2.0 * spec.resolution
    r_a, c_a = _cell(spec, sx, sy)
    r_b, c_b = _cell(spec, sx + reach * dx, sy + reach * dy)
    cells = []
    # only cells of the bounding box of the ray's first `reach` metres can be entered by `length`
    for row in range(max(min(r_a, r_b) - 1, 0), min(max(r_a, r_b) + 1, spec.rows - 1) + 1):
        for col in range(max(min(c_a, c_b) - 1, 0), min(max(c_a, c_b) + 1, spec.cols - 1) + 1):
            t_in, t_out = _slab(sx, sy, dx, dy, *_square(spec, row, col))
            t_in = max(t_in, 0.0)
            if t_out > t_in and t_in <= length:
                cells.append((t_in, t_out, row, col))
    cells.sort()
    return cells


# The kernel's tolerance [cells] for an entry parameter to count as "at" the measured range.
AT_RANGE_CELLS = 1e-9


def integrate_reference(logodds: np.ndarray, spec: GridSpec, sx: float, sy: float,
                        angles: np.ndarray, ranges: np.ndarray, config,
                        sensor_max: float = math.inf) -> None:
    """Twin of :func:`mrexplore.robot.mapping.integrate_scan` (in place, float32 like the kernel).

    Per beam, with the sensor on the grid: no return (``inf``) counts as ``sensor_max``; skipped
    when beyond ``max_range``; beyond ``used_range`` it is cut to ``used_range`` and frees the
    cells before the one holding its end, without a hit. Otherwise, going along
    the cells the beam crosses, in order, the *hit cell* is the first one that the beam enters at
    or after the measured range (but not the start cell), or else the one holding the end point
    ``range + hit_extension``; every cell before it gets ``-l_miss``, it gets ``+l_hit``; a beam
    that leaves the grid first has no hit. Values are clamped to ``[-l_clamp, l_clamp]``; a
    ``nan`` cell starts from 0.
    """

    def add(row: int, col: int, delta: float) -> None:
        old = float(logodds[row, col])
        if math.isnan(old):
            old = 0.0
        logodds[row, col] = min(max(old + delta, -config.l_clamp), config.l_clamp)

    at_range = AT_RANGE_CELLS * spec.resolution
    for angle, measured in zip(angles.tolist(), ranges.tolist(), strict=True):
        if math.isinf(measured):
            measured = sensor_max
        if not 0.0 < measured <= config.max_range:
            continue
        if measured >= config.used_range:  # truncated: free cells only
            for _, t_out, row, col in ray_cells(spec, sx, sy, angle, config.used_range):
                if t_out > config.used_range:
                    break
                add(row, col, -config.l_miss)
            continue
        end = measured + config.hit_extension
        for t_in, t_out, row, col in ray_cells(spec, sx, sy, angle, end):
            if (t_in >= measured - at_range and t_in > 0.0) or t_out > end:
                add(row, col, config.l_hit)
                break
            add(row, col, -config.l_miss)


def dijkstra_reference(cost: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Path costs from ``start`` over the 8-connected grid: scipy's Dijkstra on an explicit graph.

    Edge ``u -> v`` for each of the 8 neighbours ``v`` of ``u`` with finite ``cost[v]``, weight
    ``cost[v]`` times the step length (1 or sqrt 2). Costs must be > 0 (scipy drops zero edges).
    """
    rows, cols = cost.shape
    src, dst, weight = [], [], []
    for r in range(rows):
        for c in range(cols):
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    nr, nc = r + dr, c + dc
                    if (dr, dc) == (0, 0) or not (0 <= nr < rows and 0 <= nc < cols):
                        continue
                    if not math.isfinite(cost[nr, nc]):
                        continue
                    src.append(r * cols + c)
                    dst.append(nr * cols + nc)
                    weight.append(cost[nr, nc] * math.hypot(dr, dc))
    graph = scipy.sparse.csr_matrix((weight, (src, dst)), shape=(rows * cols, rows * cols))
    dist = scipy.sparse.csgraph.dijkstra(graph, directed=True, indices=start[0] * cols + start[1])
    return dist.reshape(rows, cols)


def frontier_reference(grid: np.ndarray) -> np.ndarray:
    """bool: free cells with at least one unknown 4-neighbour on the grid (nested loops)."""
    rows, cols = grid.shape
    out = np.zeros((rows, cols), dtype=bool)
    for r in range(rows):
        for c in range(cols):
            if grid[r, c] != FREE:
                continue
            for nr, nc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
                if 0 <= nr < rows and 0 <= nc < cols and grid[nr, nc] == UNKNOWN:
                    out[r, c] = True
    return out


def frontier_clusters_reference(grid: np.ndarray, min_size: int = 1) -> tuple[np.ndarray, int]:
    """frontiers.frontier_clusters as it was first written, with numpy: the mask by shifted
    comparisons, label8, sizes by bincount, the kept clusters numbered again by a lookup."""
    from mrexplore.imaging import label8
    from mrexplore.robot.frontiers import frontier_mask  # numpy, shifted comparisons

    labels, n = label8(frontier_mask(grid))
    if n == 0:
        return labels.astype(np.int32), 0
    sizes = np.bincount(labels.ravel())
    keep = sizes >= min_size
    keep[0] = False
    relabel = np.zeros(n + 1, dtype=np.int32)
    relabel[keep] = np.arange(1, int(keep.sum()) + 1, dtype=np.int32)
    return relabel[labels], int(keep.sum())


# -- local planner (base_local_planner / costmap_2d), twins of mrexplore._rollout ----------------
# Grids here are (rows, cols) uint8 costmap_2d values; ``g`` is (origin_x, origin_y, resolution).

def _w2m(g: tuple[float, float, float], shape: tuple[int, int], wx: float,
         wy: float) -> tuple[int, int] | None:
    """Costmap2D::worldToMap: ``(mx, my)`` or None."""
    ox, oy, res = g
    if wx < ox or wy < oy:
        return None
    mx, my = int((wx - ox) / res), int((wy - oy) / res)
    return (mx, my) if mx < shape[1] and my < shape[0] else None


def bresenham_cells(x0: int, y0: int, x1: int, y1: int) -> list[tuple[int, int]]:
    """Cells ``(x, y)`` of base_local_planner::LineIterator, both ends included."""
    dx, dy = abs(x1 - x0), abs(y1 - y0)
    sx, sy = (1 if x1 >= x0 else -1), (1 if y1 >= y0 else -1)
    cells, x, y = [], x0, y0
    if dx >= dy:
        err = dx // 2
        for _ in range(dx + 1):
            cells.append((x, y))
            err += dy
            if err >= dx:
                err -= dx
                y += sy
            x += sx
    else:
        err = dy // 2
        for _ in range(dy + 1):
            cells.append((x, y))
            err += dx
            if err >= dy:
                err -= dy
                x += sx
            y += sy
    return cells


def footprint_cost_reference(cost: np.ndarray, g, footprint: np.ndarray, x: float, y: float,
                             th: float) -> float:
    """Worst outline cost of the footprint at a pose: -1 lethal, -2 unknown, -3 off the grid."""
    if _w2m(g, cost.shape, x, y) is None:
        return -3.0
    c, s = math.cos(th), math.sin(th)
    corners = [(x + (fx * c - fy * s), y + (fx * s + fy * c)) for fx, fy in footprint]
    worst = 0.0
    for i in range(len(corners)):
        a = _w2m(g, cost.shape, *corners[i])
        b = _w2m(g, cost.shape, *corners[(i + 1) % len(corners)])
        if a is None or b is None:
            return -3.0
        for mx, my in bresenham_cells(a[0], a[1], b[0], b[1]):
            value = int(cost[my, mx])
            if value == 255:
                return -2.0
            if value == 254:
                return -1.0
            worst = max(worst, float(value))
    return worst


def trajectory_reference(cost, path_dist, goal_dist, g, footprint, scoring, x, y, th, vx, vth,
                         vx_samp, vth_samp) -> tuple[float, float, float, float]:
    """generateTrajectory: ``(cost, end_x, end_y, end_th)``, cost -1 collision, -2 impossible."""
    acc_x, acc_th, sim_time, gran, ang_gran, pdist, gdist, occdist, impossible = scoring
    steps = int(max(abs(vx_samp) * sim_time / gran, abs(vth_samp) / ang_gran) + 0.5) or 1
    dt = sim_time / steps

    def toward(goal: float, now: float, acc: float) -> float:
        return min(goal, now + acc * dt) if goal >= now else max(goal, now - acc * dt)

    end = (x, y, th)
    occ = pd = gd = 0.0
    for _ in range(steps):
        cell = _w2m(g, cost.shape, x, y)
        fc = footprint_cost_reference(cost, g, footprint, x, y, th)
        if cell is None or fc < 0:
            return -1.0, *end
        mx, my = cell
        occ = max(occ, fc, float(cost[my, mx]))
        pd, gd = float(path_dist[my, mx]), float(goal_dist[my, mx])
        if pd >= impossible or gd >= impossible:
            return -2.0, *end
        end = (x, y, th)
        vx, vth = toward(vx_samp, vx, acc_x), toward(vth_samp, vth, acc_th)
        x, y, th = x + vx * math.cos(th) * dt, y + vx * math.sin(th) * dt, th + vth * dt
    return pdist * pd + gdist * gd + occdist * occ, *end


def create_trajectories_reference(cost, path_dist, goal_dist, g, footprint, scoring, x, y, th, vx,
                                  vth, min_vx, max_vx, min_vth, max_vth, n_vx, n_vth, min_in_place,
                                  lookahead, escaping, stuck_left, stuck_right):
    """createTrajectories' sampling: ``(xv, thv, cost)`` of the best, cost < 0 if none."""
    dvx = (max_vx - min_vx) / (n_vx - 1) if n_vx > 1 else math.inf
    dvth = (max_vth - min_vth) / (n_vth - 1) if n_vth > 1 else math.inf
    best = (0.0, 0.0, -1.0)

    def run(vx_samp, vth_samp):
        return trajectory_reference(cost, path_dist, goal_dist, g, footprint, scoring, x, y, th,
                                    vx, vth, vx_samp, vth_samp)

    if not escaping:
        for i in range(n_vx):
            vx_samp = min_vx + 0.0
            for _ in range(i):
                vx_samp += dvx  # accumulated like the original, not min + i * d
            thetas = [0.0]
            t = min_vth
            for _ in range(n_vth - 1):
                thetas.append(t)
                t += dvth
            for vth_samp in thetas:
                c = run(vx_samp, vth_samp)[0]
                if c >= 0 and (c < best[2] or best[2] < 0):
                    best = (vx_samp, vth_samp, c)
    heading = math.inf
    t = min_vth
    for _ in range(n_vth):
        limited = max(t, min_in_place) if t > 0 else min(t, -min_in_place)
        c, ex, ey, eth = run(0.0, limited)
        if c >= 0 and (c <= best[2] or best[2] < 0) and abs(t) > dvth:
            cell = _w2m(g, cost.shape, ex + lookahead * math.cos(eth), ey + lookahead * math.sin(eth))
            turn_allowed = (t < 0 and not stuck_left) or (t > 0 and not stuck_right)
            if cell is not None and goal_dist[cell[1], cell[0]] < heading and turn_allowed:
                best = (0.0, limited, c)
                heading = goal_dist[cell[1], cell[0]]
        t += dvth
    return best


def target_distance_reference(cost: np.ndarray, within_robot: np.ndarray,
                              seeds: np.ndarray) -> np.ndarray:
    """MapGrid distances: 4-connected BFS from ``seeds`` (k, 2) ``(row, col)`` through cells that
    are not lethal / inscribed / unknown (unless under the robot); such cells get rows*cols, the
    unreached rows*cols + 1."""
    from collections import deque

    rows, cols = cost.shape
    out = np.full(cost.shape, float(rows * cols + 1))
    seen = np.zeros(cost.shape, dtype=bool)
    queue: deque[tuple[int, int]] = deque()
    for r, c in seeds:
        out[r, c], seen[r, c] = 0.0, True
        queue.append((int(r), int(c)))
    while queue:
        r, c = queue.popleft()
        for nr, nc in ((r, c - 1), (r, c + 1), (r - 1, c), (r + 1, c)):
            if not (0 <= nr < rows and 0 <= nc < cols) or seen[nr, nc]:
                continue
            seen[nr, nc] = True
            if not within_robot[nr, nc] and cost[nr, nc] >= 253:
                out[nr, nc] = float(rows * cols)
                continue
            out[nr, nc] = out[r, c] + 1
            queue.append((nr, nc))
    return out


def inflate_reference(obstacles: np.ndarray, resolution: float, inscribed: float,
                      inflation_radius: float, scaling: float) -> np.ndarray:
    """InflationLayer: each cell gets max(own value, cost of its distance to the nearest lethal)."""
    lethal = np.argwhere(obstacles == 254)
    out = obstacles.copy()
    reach = math.ceil(inflation_radius / resolution)
    for r in range(obstacles.shape[0]):
        for c in range(obstacles.shape[1]):
            if len(lethal) == 0:
                continue
            d = float(np.min(np.hypot(lethal[:, 0] - r, lethal[:, 1] - c)))
            if d > reach:
                continue
            if d == 0:
                value = 254
            elif d * resolution <= inscribed:
                value = 253
            else:
                value = int(252 * math.exp(-scaling * (d * resolution - inscribed)))
            out[r, c] = max(out[r, c], value)
    return out


def costmap_reference(grid: np.ndarray, resolution: float, radius: float, nav) -> np.ndarray:
    """mrexplore.robot.planning.costmap as first written: clearance from a whole-grid distance
    transform (scipy's), then the inflation and navfn formula cell by cell in numpy."""
    import scipy.ndimage

    occupied = grid == 100
    if not occupied.any():
        dist = np.full(grid.shape, np.inf, dtype=np.float32)
    else:
        centre = scipy.ndimage.distance_transform_edt(~occupied) * resolution
        dist = np.maximum(centre - resolution / 2.0, 0.0).astype(np.float32)
    inflated = 252.0 * np.exp(-nav.cost_scaling * np.maximum(dist - radius, 0.0))
    inflated[dist > nav.inflation_radius] = 0.0
    cost = nav.neutral_cost + 0.8 * inflated.astype(np.float64)
    unknown = grid == UNKNOWN
    cost[unknown] = np.maximum(cost[unknown], nav.unknown_cost)
    cost[dist < radius] = np.inf
    return cost


def cluster_frontier_cells_reference(frontier: np.ndarray, cluster_rad: int) -> list[np.ndarray]:
    """mrexplore.strategies.cfe.detect.cluster_frontier_cells as first written, in numpy and
    Python lists: seeds column-major, each window's fresh cells pushed column-major, the top of
    the stack popped after each expansion."""
    rows, cols = frontier.shape
    seed_cols, seed_rows = np.nonzero(frontier.T)
    remaining = frontier.copy()
    visited = np.zeros_like(frontier)
    clusters: list[np.ndarray] = []
    for seed in zip(seed_rows.tolist(), seed_cols.tolist(), strict=True):
        if not remaining[seed]:
            continue
        remaining[seed] = False
        members: list[tuple[int, int]] = []
        stack = [seed]
        while stack:
            r, c = stack[-1]
            r0, r1 = max(1, r - cluster_rad), min(rows - 2, r + cluster_rad)
            c0, c1 = max(1, c - cluster_rad), min(cols - 2, c + cluster_rad)
            if r1 > r0 and c1 > c0:
                fresh = frontier[r0:r1, c0:c1] & ~visited[r0:r1, c0:c1]
                new_cols, new_rows = np.nonzero(fresh.T)
                found = list(zip((new_rows + r0).tolist(), (new_cols + c0).tolist(), strict=True))
                visited[r0:r1, c0:c1] = True
                if found:
                    remaining[new_rows + r0, new_cols + c0] = False
                    members.extend(found)
                    stack.extend(found)
            stack.pop()
        clusters.append(np.array(members, dtype=np.int64).reshape(-1, 2))
    return clusters
