"""The compiled rrt kernels (``mrexplore._rrt``) give exactly what their plain twins give.

The twins below are the kernels' former numba code run as plain Python (``x ** 2`` written
``x * x``, as numba computes it); seeded random inputs, compared with ``==``, never a tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrexplore import _rrt
from mrexplore.grid import GridSpec
from mrexplore.strategies.rrt import assign, tree
from mrexplore.strategies.rrt.tree import FREE, FRONTIER, OBSTACLE, edge_check

# --------------------------------------------------------------------------------------------
# plain twins


def value_py(grid, ox, oy, res, oob, x, y):
    row = math.floor((y - oy) / res)
    col = math.floor((x - ox) / res)
    if row < 0 or row >= grid.shape[0] or col < 0 or col >= grid.shape[1]:
        return oob
    return int(grid[row, col])


def edge_check_py(grid, ox, oy, res, oob, ax, ay, bx, by):
    step = 0.2 * res
    dx = bx - ax
    dy = by - ay
    d = math.sqrt(dx * dx + dy * dy)
    n = math.ceil(d / step)
    for k in range(1, n + 1):
        t = 1.0 if k == n else min(k * step / d, 1.0)
        x = ax + t * dx
        y = ay + t * dy
        v = value_py(grid, ox, oy, res, oob, x, y)
        if v == 100:
            return OBSTACLE, x, y
        if v == -1:
            return FRONTIER, x, y
    return FREE, bx, by


def select_py(xy, perm, axis, start, end, k):
    lo, hi = start, end - 1
    while lo < hi:
        pivot = xy[(lo + hi) // 2][axis]
        i, j = lo, hi
        while i <= j:
            while xy[i][axis] < pivot:
                i += 1
            while xy[j][axis] > pivot:
                j -= 1
            if i <= j:
                xy[i], xy[j] = xy[j], xy[i]
                perm[i], perm[j] = perm[j], perm[i]
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            return


def kd_build_py(points, leaf):
    n = len(points)
    perm = list(range(n))
    xy = [[float(p[0]), float(p[1])] for p in points]
    cap = 4 * (n // leaf + 1) + 1
    nodes = np.full((cap, 5), -1, dtype=np.int64)
    split = np.zeros(cap)
    stack = [(0, 0, n)]
    count = 1
    while stack:
        node, start, end = stack.pop()
        nodes[node, 0], nodes[node, 1] = start, end
        if end - start <= leaf:
            continue
        xs = [p[0] for p in xy[start:end]]
        ys = [p[1] for p in xy[start:end]]
        axis = 0 if max(xs) - min(xs) >= max(ys) - min(ys) else 1
        mid = (start + end) // 2
        select_py(xy, perm, axis, start, end, mid)
        nodes[node, 2], split[node] = axis, xy[mid][axis]
        nodes[node, 3], nodes[node, 4] = count, count + 1
        stack.append((count, start, mid))
        stack.append((count + 1, mid, end))
        count += 2
    return np.array(perm, dtype=np.int64), nodes, split


def kd_nearest_py(points, perm, nodes, split, x, y, best, best_d2):
    stack = [(0, 0.0)]
    while stack:
        node, lb = stack.pop()
        if lb > best_d2:
            continue
        axis = nodes[node, 2]
        if axis < 0:
            for k in range(nodes[node, 0], nodes[node, 1]):
                j = int(perm[k])
                ex, ey = points[j][0] - x, points[j][1] - y
                d2 = ex * ex + ey * ey
                if d2 < best_d2 or (d2 == best_d2 and j > best):
                    best, best_d2 = j, d2
            continue
        diff = (x if axis == 0 else y) - split[node]
        near, far = (nodes[node, 3], nodes[node, 4]) if diff < 0 else (nodes[node, 4],
                                                                        nodes[node, 3])
        stack.append((far, max(lb, diff * diff)))
        stack.append((near, lb))
    return best, best_d2


def nearest_py(vertices, n_static, n, index, x, y):
    best, best_d2 = -1, math.inf
    if n_static > 0:
        best, best_d2 = kd_nearest_py(vertices, index[0], index[1], index[2], x, y, best, best_d2)
    for j in range(n_static, n):
        ex, ey = vertices[j][0] - x, vertices[j][1] - y
        d2 = ex * ex + ey * ey
        if d2 <= best_d2:
            best, best_d2 = j, d2
    return best, math.sqrt(best_d2)


def grow_py(vertices, parents, n, n_static, index, samples, grid, geo, oob, eta, local, home,
            detections, detected_at):
    ox, oy, res = (float(v) for v in geo)
    verts = vertices.tolist()
    n_det = 0
    for s, (xr, yr) in enumerate(samples.tolist()):
        near, d = nearest_py(verts, n_static, n, index, xr, yr)
        nx, ny = verts[near]
        if d <= eta:
            wx, wy = xr, yr
        else:
            wx = nx + (eta / d) * (xr - nx)
            wy = ny + (eta / d) * (yr - ny)
        code, px, py = edge_check_py(grid, ox, oy, res, oob, nx, ny, wx, wy)
        if code == FRONTIER:
            detections[n_det] = px, py
            detected_at[n_det] = s
            n_det += 1
            if local:
                verts[0] = [float(home[0]), float(home[1])]
                parents[0] = -1
                n, n_static = 1, 0
        elif code == FREE:
            verts[n] = [px, py]
            parents[n] = near
            n += 1
    vertices[:] = verts
    return n, n_static, n_det


def gain_counts_py(grid, ox, oy, res, points, radius, half):
    counts = np.zeros(len(points), dtype=np.int64)
    rows, cols = grid.shape
    for k, (px, py) in enumerate(points.tolist()):
        r0 = math.floor((py - oy) / res)
        c0 = math.floor((px - ox) / res)
        for r in range(max(r0 - half, 0), min(r0 + half, rows - 1) + 1):
            cy = oy + r * res
            for c in range(max(c0 - half, 0), min(c0 + half, cols - 1) + 1):
                if grid[r, c] != -1:
                    continue
                cx = ox + c * res
                if math.sqrt((px - cx) * (px - cx) + (py - cy) * (py - cy)) <= radius:
                    counts[k] += 1
    return counts


def discount_counts_py(grid, ox, oy, res, anchor, points, radius, half):
    counts = np.zeros(len(points), dtype=np.int64)
    rows, cols = grid.shape
    ax, ay = float(anchor[0]), float(anchor[1])
    pts = points.tolist()
    r0 = math.floor((ay - oy) / res)
    c0 = math.floor((ax - ox) / res)
    for r in range(max(r0 - half, 0), min(r0 + half, rows - 1) + 1):
        cy = oy + r * res
        for c in range(max(c0 - half, 0), min(c0 + half, cols - 1) + 1):
            if grid[r, c] != -1:
                continue
            cx = ox + c * res
            if math.sqrt((cx - ax) * (cx - ax) + (cy - ay) * (cy - ay)) > radius:
                continue
            for k, (qx, qy) in enumerate(pts):
                if math.sqrt((cx - qx) * (cx - qx) + (cy - qy) * (cy - qy)) <= radius:
                    counts[k] += 1
    return counts


# --------------------------------------------------------------------------------------------
# random scenes


def random_scene(rng):
    """A random int8 grid and its geometry ``(grid, origin_x [m], origin_y [m], resolution [m])``."""
    res = float(rng.choice([0.05, 0.1, 0.1, 0.25]))
    rows, cols = (int(v) for v in rng.integers(1, 40, 2))
    ox, oy = (float(v) for v in rng.uniform(-3, 3, 2))
    weights = rng.dirichlet(np.ones(3))
    grid = rng.choice(np.array([0, -1, 100], dtype=np.int8), size=(rows, cols), p=weights)
    if rng.random() < 0.3:  # large free areas make long edges and real trees
        grid[:] = 0
        grid[rng.random((rows, cols)) < 0.02] = int(rng.choice([-1, 100]))
    return np.ascontiguousarray(grid), ox, oy, res


def test_edge_check_matches_its_twin():
    rng = np.random.default_rng(11)
    for _ in range(600):
        grid, ox, oy, res = random_scene(rng)
        extent = max(grid.shape) * res
        ax, ay = rng.uniform(-0.2, 1.2, 2) * extent + (ox, oy)
        if rng.random() < 0.1:
            bx, by = ax, ay  # zero-length edge
        else:
            bx, by = (ax, ay) + rng.normal(0, 0.5, 2) * extent
        oob = int(rng.choice([100, -1, 0]))
        args = (grid, ox, oy, res, oob, float(ax), float(ay), float(bx), float(by))
        got = _rrt.edge_check(*args)
        assert got == edge_check_py(*args)
        code, point = edge_check(grid, GridSpec(grid.shape[0], grid.shape[1], res, ox, oy),
                                 (ax, ay), (bx, by), oob)
        assert got == (code, point[0], point[1])


def test_kd_build_and_nearest_match_their_twin():
    rng = np.random.default_rng(12)
    for _ in range(40):
        n = int(rng.integers(1, 400))
        vertices = rng.uniform(-5, 5, (n, 2))
        if rng.random() < 0.5:
            vertices = np.round(vertices, 1)  # exact ties, in distance and in split values
        leaf = int(rng.choice([1, 2, 8]))
        n_static = int(rng.integers(0, n + 1))
        index = _rrt.kd_build(vertices[:n_static], leaf)
        expected = kd_build_py(vertices[:n_static], leaf)
        for got, want in zip(index, expected, strict=True):
            assert got.dtype == want.dtype and np.array_equal(got, want)
        queries = rng.uniform(-6, 6, (20, 2))
        if rng.random() < 0.5:
            queries = np.round(queries, 1)
        for x, y in queries.tolist():
            got = _rrt.nearest(vertices, n_static, n, index, x, y)
            assert got == nearest_py(vertices, n_static, n, index, x, y)


def run_grow(fn, rng_seed, local, n_iter, eta, scene_rng):
    grid, ox, oy, res = random_scene(scene_rng)
    rows, cols = grid.shape
    rng = np.random.default_rng(rng_seed)
    cap = 1 + n_iter
    vertices = np.zeros((cap, 2))
    vertices[0] = (ox + rng.uniform(0, cols * res), oy + rng.uniform(0, rows * res))
    parents = np.full(cap, -1, dtype=np.int64)
    samples = rng.uniform(-0.1, 1.1, (n_iter, 2)) * (cols * res, rows * res) + (ox, oy)
    # a KD index over a first part of the tree, as after a rebuild
    n_pre = int(rng.integers(1, 30))
    vertices[1:n_pre] = samples[: n_pre - 1]
    vertices = np.ascontiguousarray(np.concatenate([vertices, np.zeros((n_pre, 2))]))
    parents = np.concatenate([parents, np.full(n_pre, -1, dtype=np.int64)])
    n_static = int(rng.integers(0, n_pre + 1))
    index = _rrt.kd_build(vertices[:n_static], 8) if n_static else tree._NO_INDEX
    geo = np.array([ox, oy, res])
    home = rng.uniform(-1, 1, 2) + (ox, oy)
    oob = int(rng.choice([100, -1]))
    detections = np.zeros((n_iter, 2))
    detected_at = np.zeros(n_iter, dtype=np.int64)
    counts = fn(vertices, parents, n_pre, n_static, index, samples, grid, geo, oob, eta, local,
                home, detections, detected_at)
    return tuple(int(v) for v in counts), vertices, parents, detections, detected_at


@pytest.mark.parametrize("local", [False, True])
def test_grow_matches_its_twin(local):
    for case in range(40):
        eta = float(np.random.default_rng(case).choice([0.05, 0.3, 1.0, 5.0]))
        got = run_grow(_rrt.grow, case, local, 60, eta, np.random.default_rng(1000 + case))
        want = run_grow(grow_py, case, local, 60, eta, np.random.default_rng(1000 + case))
        assert got[0] == want[0]
        for a, b in zip(got[1:], want[1:], strict=True):
            assert np.array_equal(a, b)


def test_gain_and_discount_counts_match_their_twin():
    rng = np.random.default_rng(13)
    for _ in range(80):
        grid, ox, oy, res = random_scene(rng)
        extent = max(grid.shape) * res
        points = np.ascontiguousarray(rng.uniform(-0.3, 1.3, (int(rng.integers(0, 12)), 2))
                                      * extent + (ox, oy))
        radius = float(rng.uniform(0.0, 0.5) * extent)
        half = assign.window_half_width(radius, res, bool(rng.random() < 0.5))
        got = _rrt.gain_counts(grid, ox, oy, res, points, radius, half)
        want = gain_counts_py(grid, ox, oy, res, points, radius, half)
        assert got.dtype == np.int64 and np.array_equal(got, want)
        anchor = rng.uniform(-0.3, 1.3, 2) * extent + (ox, oy)
        got = _rrt.discount_counts(grid, ox, oy, res, anchor, points, radius, half)
        want = discount_counts_py(grid, ox, oy, res, anchor, points, radius, half)
        assert got.dtype == np.int64 and np.array_equal(got, want)
