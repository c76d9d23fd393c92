"""CFE's compiled kernels against the plain functions they replace, exactly, on seeded random
grids: the filter's check of centroids against a robot map (``_kernels.cfe_check``) against
``gradient_walk`` and ``excluded`` on the whole-grid Sobel magnitude and unknown counts; the
allocator's straight-line lengths (``_kernels.cfe_path_lengths``) against ``path_lengths``; its
evaluation of a robot's targets (``_kernels.cfe_evaluate``, ``rank_table``) against
``path_lengths``, ``path_cost``, ``discounts`` and ``utility``; the shared target cells
(``centroid_cells`` + ``targets_of``) against ``target_cells``; and the detector's one-pass maps
(``_kernels.cfe_detect_maps``) against ``sobel``, ``unknown_neighbours`` and ``frontier_cells``;
the filter's metric clustering (``merge_centroids_compiled``) against ``merge_centroids``.
Every comparison is ``==`` on floats: the kernels must give the same bits."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from mrexplore import _kernels
from mrexplore.grid import GridSpec, Point, Pose
from mrexplore.strategies.cfe.allocate import (
    Candidate,
    Weights,
    centroid_cells,
    corner_point,
    discounts,
    path_cost,
    path_lengths,
    rank,
    target_cells,
    targets_of,
    utility,
)
from mrexplore.strategies.cfe.detect import (
    Centroid,
    centroids_of,
    cluster_frontier_cells,
    detect,
    frontier_cells,
    sobel,
    sobel_magnitude,
    unknown_neighbours,
)
from mrexplore.strategies.cfe.filter import (
    excluded,
    gradient_walk,
    merge_centroids,
    merge_centroids_compiled,
)


def check_reference(grid, cells, angles, walk_steps, frontier_thres, upper_thres, unknown_thres):
    magnitude, unknown = sobel_magnitude(grid), unknown_neighbours(grid)
    rows, cols = grid.shape
    codes = []
    for (row, col), angle in zip(cells.tolist(), angles.tolist(), strict=True):
        if not (0 <= row < rows and 0 <= col < cols):
            codes.append(0)
            continue
        cell = gradient_walk(magnitude, row, col, angle, walk_steps, upper_thres)
        if cell is None:
            codes.append(1)
        elif excluded(magnitude, unknown, *cell, frontier_thres, upper_thres, unknown_thres):
            codes.append(2)
        else:
            codes.append(0)
    return codes


@pytest.mark.parametrize("seed", range(40))
def test_filter_check_matches_the_walk_and_exclude(seed):
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(1, 40, 2))
    # blobs of free, unknown and wall, so that walks meet walls, frontiers and borders
    grid = rng.choice(np.array([-1, 0, 100], dtype=np.int8), size=(rows, cols),
                      p=rng.dirichlet((1.0, 1.0, 0.4)))
    if rng.random() < 0.5:
        grid = np.repeat(np.repeat(grid, 3, axis=0), 3, axis=1)[:rows, :cols].copy()
    n = 60
    cells = np.stack([rng.integers(-3, rows + 3, n), rng.integers(-3, cols + 3, n)], axis=1)
    angles = rng.uniform(-4.0, 4.0, n)
    angles[:5] = (0.0, np.pi / 2, np.pi, -np.pi / 2, np.pi / 4)  # axis-aligned walks: exact steps
    args = (int(rng.integers(0, 8)), float(rng.choice([2.0, 4.0, rng.uniform(0, 50)])),
            float(rng.choice([8.0, 300.0, rng.uniform(0, 500)])), int(rng.integers(0, 8)))
    got = _kernels.cfe_check(grid, np.ascontiguousarray(cells, dtype=np.int64), angles, *args)
    assert got.tolist() == check_reference(grid, cells, angles, *args)


@pytest.mark.parametrize("seed", range(20))
def test_straight_path_lengths_match_the_numpy_sums(seed):
    # lines from 0 to ~600 cells: numpy's pairwise summation below 8, up to 128 and above
    rng = np.random.default_rng(500 + seed)
    rows, cols = (int(v) for v in rng.integers(1, 420, 2))
    grid = rng.choice(np.array([-1, 0, 100], dtype=np.int8), size=(rows, cols),
                      p=rng.dirichlet((1.0, 2.0, 0.5)))
    start = (int(rng.integers(-10, rows + 10)), int(rng.integers(-10, cols + 10)))
    goals = np.stack([rng.integers(-30, rows + 30, 25), rng.integers(-30, cols + 30, 25)], axis=1)
    goals[0] = start  # a zero-length line
    got = _kernels.cfe_path_lengths(grid, start[0], start[1], np.ascontiguousarray(goals, dtype=np.int64))
    want = [list(path_lengths(grid, start, (int(r), int(c)))) for r, c in goals]
    assert got.tolist() == want


def random_map(rng, rows, cols, p=(1.0, 2.0, 0.5)):
    return rng.choice(np.array([-1, 0, 100], dtype=np.int8), size=(rows, cols),
                      p=rng.dirichlet(p))


@pytest.mark.skipif(sys.version_info[:2] != (3, 11),
                    reason="cfe_hypot restates CPython 3.11's math.hypot; other versions round "
                           "some hard cases differently")
def test_hypot_is_pythons_to_the_last_bit():
    # libm's hypot differs from math.hypot in the last bit on ~0.6 % of random pairs; the hard
    # cases are the near-Pythagorean ones (3-4-5 multiples), where rounding is closest to a tie
    rng = np.random.default_rng(7)
    k = rng.integers(1, 100_000, 4000) * 10.0 ** -rng.integers(0, 6, 4000)
    x = np.concatenate([rng.uniform(-100, 100, 20000), rng.uniform(-1e-3, 1e-3, 2000),
                        3 * k, -5 * k, 8 * k, 20 * k, [0.0, 0.0, -0.0, 1e-310, 3e-320, 1e300]])
    y = np.concatenate([rng.uniform(-100, 100, 20000), rng.uniform(-1e-3, 1e-3, 2000),
                        -4 * k, 12 * k, 15 * k, 21 * k, [0.0, 2.5, 0.0, 1e-310, 0.0, 1e300]])
    want = [math.hypot(a, b) for a, b in zip(x.tolist(), y.tolist(), strict=True)]
    assert _kernels.cfe_hypot(x, y).tolist() == want


def random_weights(rng):
    return Weights(float(rng.choice([7.0, rng.uniform(0, 10)])), float(rng.uniform(0, 3)),
                   float(rng.uniform(0, 4)), float(rng.uniform(0, 2)), float(rng.uniform(0, 1)),
                   float(rng.choice([8.0, rng.uniform(0.1, 20)])),
                   float(rng.choice([0.0, 2.0, rng.uniform(0, 5)])),
                   float(rng.uniform(1, 800)), False, bool(rng.random() < 0.5))


def random_points(rng, n, spec):
    return [Point(float(rng.uniform(spec.origin_x - 3, spec.origin_x + spec.width_m + 3)),
                  float(rng.uniform(spec.origin_y - 3, spec.origin_y + spec.height_m + 3)))
            for _ in range(n)]


def rank_reference(targets, grid, spec, me, goals, poses, weights):
    """The straight-line ranking written out with the rules, one target at a time."""
    start = spec.cell_of(me.x, me.y)
    out = []
    for col, row in sorted(targets):
        x, y = spec.point_of(row, col)
        free, nonfree, oob = path_lengths(grid, start, (row, col))
        cost = path_cost(free, nonfree, oob, weights)
        gd, pd, d = discounts(Point(x, y), me, goals, poses, weights.radius, weights.damping)
        u = utility(cost, targets[(col, row)], d, weights)
        if weights.corner_goals:
            x, y = corner_point(spec, row, col)
        out.append(Candidate(row, col, x, y, targets[(col, row)], free, nonfree, oob, cost, gd,
                             pd, d, u))
    out.sort(key=lambda c: -c.utility)
    return out


@pytest.mark.parametrize("seed", range(30))
def test_the_compiled_ranking_equals_the_rules(seed):
    rng = np.random.default_rng(900 + seed)
    rows, cols = (int(v) for v in rng.integers(1, 120, 2))
    spec = GridSpec(rows=rows, cols=cols, resolution=float(rng.choice([0.05, 0.1, 0.3])),
                    origin_x=float(rng.uniform(-20, 20)), origin_y=float(rng.uniform(-20, 20)))
    grid = random_map(rng, rows, cols)
    n = int(rng.integers(0, 60))
    targets = {(int(rng.integers(0, cols)), int(rng.integers(0, rows))):
               float(rng.choice([1.0, 0.5, rng.uniform(0, 1)])) for _ in range(n)}
    me = Pose(*random_points(rng, 1, spec)[0], 0.0)
    goals = random_points(rng, int(rng.integers(0, 8)), spec)
    poses = [Pose(p.x, p.y, 0.0) for p in random_points(rng, int(rng.integers(0, 8)), spec)]
    if poses and rng.random() < 0.3:
        poses[0] = me  # a teammate on the spot: damping weight 0
    if goals and targets and rng.random() < 0.3:
        col, row = next(iter(targets))
        goals[0] = Point(*spec.point_of(row, col))  # a goal on a target: distance 0
    weights = random_weights(rng)
    if rng.random() < 0.3:  # equal utilities: the ties keep (col, row) order
        weights = weights._replace(c_weight=0.0, d_weight=0.0)
    got = rank(targets, grid, spec, me, goals, poses, weights)
    assert got == rank_reference(targets, grid, spec, me, goals, poses, weights)
    for candidate in got[:1]:  # plain Python numbers, as the rules give
        assert [type(v) for v in candidate] == [int, int] + [float] * 11


@pytest.mark.parametrize("seed", range(30))
def test_shared_target_cells_equal_target_cells(seed):
    rng = np.random.default_rng(1300 + seed)
    rows, cols = (int(v) for v in rng.integers(2, 60, 2))
    spec = GridSpec(rows=rows, cols=cols, resolution=0.1, origin_x=float(rng.uniform(-5, 5)),
                    origin_y=float(rng.uniform(-5, 5)))
    grid = random_map(rng, rows, cols)
    magnitude, unknown = sobel_magnitude(grid), unknown_neighbours(grid)
    points = random_points(rng, int(rng.integers(0, 50)), spec)
    centroids = [Centroid(p.x, p.y, float(rng.uniform(0, 1)), 0.0) for p in points]
    centroids += centroids[: int(rng.integers(0, 5))]  # the same cells again: the last one counts
    robot = (int(rng.integers(-3, rows + 3)), int(rng.integers(-3, cols + 3)))
    kwargs = dict(validate=bool(rng.random() < 0.7), frontier_thres=float(rng.choice([2.0, 4.0])),
                  upper_thres=float(rng.choice([8.0, 300.0])),
                  unknown_cell_thres=int(rng.integers(0, 8)))
    want = target_cells(centroids, spec, robot, magnitude, unknown, **kwargs)
    table = targets_of(centroid_cells(centroids, spec, magnitude, unknown, **kwargs), robot,
                       spec.shape)
    keys = list(zip(table.cols.tolist(), table.rows.tolist(), strict=True))
    assert list(zip(keys, table.ig.tolist(), strict=True)) == sorted(want.items())


@pytest.mark.parametrize("seed", range(12))
def test_the_detector_maps_equal_their_numpy_rules(seed):
    rng = np.random.default_rng(1700 + seed)
    shape = (int(rng.integers(1, 60)), int(rng.integers(1, 60)))
    grid = random_map(rng, *shape, p=(1.0, 1.0, 0.5))
    thresholds = (float(rng.choice([4.0, 2.0, rng.uniform(0, 10)])),
                  float(rng.choice([8.0, 300.0, rng.uniform(0, 50)])))
    gx, gy, magnitude, unknown, frontier = _kernels.cfe_detect_maps(grid, *thresholds)
    want_gx, want_gy = sobel(grid)
    np.testing.assert_array_equal(gx, want_gx)
    np.testing.assert_array_equal(gy, want_gy)
    want_magnitude = sobel_magnitude(grid)
    assert magnitude.dtype == want_magnitude.dtype and (magnitude == want_magnitude).all()
    np.testing.assert_array_equal(unknown, unknown_neighbours(grid))
    want_frontier = frontier_cells(grid, want_magnitude, *thresholds)
    assert frontier.dtype == want_frontier.dtype and (frontier == want_frontier).all()


@pytest.mark.parametrize("seed", range(12))
def test_detect_gives_the_centroids_of_the_whole_grid_angle(seed):
    # detect() takes each kept cluster's angles from its cells only; centroids_of() reads them
    # from the whole-grid angle, as written
    rng = np.random.default_rng(2100 + seed)
    rows, cols = (int(v) for v in rng.integers(10, 90, 2))
    blobs = rng.choice(np.array([-1, 0, 100], dtype=np.int8), size=(rows, cols), p=(0.5, 0.47, 0.03))
    grid = np.repeat(np.repeat(blobs, 4, axis=0), 4, axis=1)
    spec = GridSpec(rows=grid.shape[0], cols=grid.shape[1], resolution=0.1, origin_x=-1.0,
                    origin_y=2.0)
    det = detect(grid, spec, frontier_thres=4.0, upper_thres=8.0, cluster_rad=5, cluster_size=5,
                 unknown_cell_thres=5)
    angle = np.arctan2(*sobel(grid)[::-1]).astype(np.float64)
    assert (det.angle == angle).all()
    clusters = cluster_frontier_cells(frontier_cells(grid, sobel_magnitude(grid), 4.0, 8.0), 5)
    want = centroids_of(clusters, angle, unknown_neighbours(grid), spec, 5, 5)
    assert det.centroids == want and len(want) > 0


@pytest.mark.parametrize("seed", range(30))
def test_the_compiled_merge_equals_merge_centroids(seed):
    rng = np.random.default_rng(2500 + seed)
    n = int(rng.integers(0, 120))
    # cell centres at 0.1 m, so that many distances fall exactly on the radius, and a few
    # gradients, so that differences fall on the threshold; some duplicates
    x = (rng.integers(0, 80, n) + 0.5) * 0.1
    y = (rng.integers(0, 80, n) + 0.5) * 0.1
    grad = rng.choice(np.array([0.0, 0.5, 1.0, -0.25, rng.uniform(-3, 3)]), n)
    centroids = [Centroid(float(a), float(b), float(rng.uniform(0, 1)), float(g))
                 for a, b, g in zip(x, y, grad, strict=True)]
    centroids += centroids[: int(rng.integers(0, 6))]
    rad, grad_thres = float(rng.choice([1.0, 3.0, 0.3])), float(rng.choice([0.5, 0.25, 6.0]))
    want = merge_centroids(centroids, rad, grad_thres)
    assert merge_centroids_compiled(centroids, rad, grad_thres) == want


@pytest.mark.parametrize("seed", range(10))
def test_the_compiled_clustering_seeds_in_column_major_order(seed):
    # cluster_cells takes its seeds from a sorted list of the frontier cells: on long, narrow
    # and wide grids the same clusters, in the same order, as the plain scan
    from reference import cluster_frontier_cells_reference

    rng = np.random.default_rng(2900 + seed)
    shape = (int(rng.integers(1, 160)), int(rng.integers(1, 160)))
    shape = shape if seed % 3 else (shape[0], int(rng.integers(1, 6)))
    frontier = rng.random(shape) < rng.uniform(0.01, 0.4)
    rad = int(rng.integers(1, 7))
    got, want = cluster_frontier_cells(frontier, rad), cluster_frontier_cells_reference(frontier, rad)
    assert len(got) == len(want)
    for a, b in zip(got, want, strict=True):
        np.testing.assert_array_equal(a, b)
