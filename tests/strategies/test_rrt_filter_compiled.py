"""The compiled filter kernels (:mod:`mrexplore._rrt_filter`) against plain, slow twins, exactly.

The twins below restate the kernels' arithmetic in plain Python (same operations in the same
order: ``dx * dx + dy * dy <= r * r``, neighbour sums in ascending index order), with brute-force
neighbour search instead of buckets, so any difference in neighbour sets, rounding, tie-breaking or
ranking shows as a failed ``np.array_equal``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrexplore import _rrt_filter
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec
from mrexplore.strategies.rrt.filter import STOP_FRACTION, disc_offsets, mean_shift, near_obstacle


def twin_mean_shift(X: np.ndarray, bandwidth: float = 0.3,
                    max_iter: int = 300) -> tuple[np.ndarray, np.ndarray]:
    """sklearn MeanShift(bandwidth), every point a seed, in plain Python (O(M^2) per iteration)."""
    stop = STOP_FRACTION * bandwidth
    r2 = bandwidth * bandwidth
    pts = [(float(x), float(y)) for x, y in X]

    def within(qx: float, qy: float, P: list[tuple[float, float]]) -> list[int]:
        found = []
        for j, (x, y) in enumerate(P):
            dx, dy = x - qx, y - qy
            if dx * dx + dy * dy <= r2:
                found.append(j)
        return found

    means, counts = [], []
    for mx, my in pts:
        done = 0
        while True:
            idx = within(mx, my, pts)
            if not idx:
                break
            sx = sy = 0.0
            for j in idx:
                sx += pts[j][0]
                sy += pts[j][1]
            old_x, old_y = mx, my
            mx, my = sx / len(idx), sy / len(idx)
            if math.sqrt((mx - old_x) * (mx - old_x) + (my - old_y) * (my - old_y)) < stop \
                    or done == max_iter:
                break
            done += 1
        means.append((mx, my))
        counts.append(len(idx))
    last: dict[tuple[float, float], int] = {}  # sklearn's dict: equal centres keep the last seed
    for s, (mean, count) in enumerate(zip(means, counts, strict=True)):
        if count:
            last[mean] = s
    ranked = sorted(last.values(), key=lambda s: (counts[s], means[s]), reverse=True)
    centres = [means[s] for s in ranked]
    keep = [True] * len(centres)
    for i, (cx, cy) in enumerate(centres):
        if keep[i]:
            for j in within(cx, cy, centres):
                keep[j] = False
            keep[i] = True
    kept = [i for i in range(len(centres)) if keep[i]]
    return (np.array([centres[i] for i in kept], dtype=float).reshape(-1, 2),
            np.array([counts[ranked[i]] for i in kept], dtype=np.int64))


def twin_near_obstacle(grid: np.ndarray, spec: GridSpec, points: np.ndarray,
                       offsets: np.ndarray) -> np.ndarray:
    rows, cols = grid.shape
    out = np.zeros(len(points), dtype=bool)
    for k, (x, y) in enumerate(points):
        r0 = math.floor((y - spec.origin_y) / spec.resolution)
        c0 = math.floor((x - spec.origin_x) / spec.resolution)
        if not (0 <= r0 < rows and 0 <= c0 < cols):
            out[k] = True
            continue
        out[k] = any(0 <= r0 + dr < rows and 0 <= c0 + dc < cols and grid[r0 + dr, c0 + dc] == OCCUPIED
                     for dr, dc in offsets)
    return out


def random_points(rng: np.random.Generator, kind: int, n_max: int = 150) -> np.ndarray:
    """Point sets that stress the kernel: blobs, lattices (exact ties), duplicates, wide spreads."""
    n = int(rng.integers(1, n_max))
    if kind == 0:  # blobs of three widths
        k = int(rng.integers(1, 8))
        centres = rng.uniform(-3, 4, (k, 2))
        return centres[rng.integers(0, k, n)] + rng.normal(0, rng.choice([0.05, 0.15, 0.4]), (n, 2))
    if kind == 1:  # a lattice: equal coordinates, equal means, ties in the ranking
        return rng.integers(-10, 10, (n, 2)) * rng.choice([0.05, 0.1, 0.15])
    if kind == 2:  # a blob and its exact duplicates
        pts = rng.uniform(0, 2, (n, 2))
        return np.concatenate([pts, pts[: n // 2 + 1]])
    if kind == 3:  # spread wide: the bucket side doubles
        return rng.uniform(-500, 500, (n, 2))
    # a tight cluster, a far outlier and a drifting chain
    chain = np.cumsum(rng.uniform(0.05, 0.12, (n, 2)), axis=0)
    return np.concatenate([chain, rng.normal(0, 0.02, (5, 2)), [[900.0, -700.0]]])


@pytest.mark.parametrize("seed", range(40))
def test_mean_shift_equals_the_twin(seed):
    rng = np.random.default_rng(seed)
    points = random_points(rng, seed % 5)
    bandwidth = [0.3, 0.3, 0.1, 0.7][seed % 4]
    max_iter = [300, 0, 1, 2, 300][seed % 5]
    got = mean_shift(points, bandwidth, max_iter)
    want = twin_mean_shift(points, bandwidth, max_iter)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    assert got[0].dtype == np.float64 and got[1].dtype == np.int64


def test_mean_shift_of_one_point_and_of_none():
    centres, counts = mean_shift([[1.5, -2.0]])
    assert centres.tolist() == [[1.5, -2.0]] and counts.tolist() == [1]
    with pytest.raises(ValueError, match="M >= 1"):
        _rrt_filter.mean_shift(np.zeros((0, 2)), 0.3, 300, 3e-4)


def random_scene(rng: np.random.Generator):
    rows, cols = (int(v) for v in rng.integers(1, 60, 2))
    spec = GridSpec(rows=rows, cols=cols, resolution=float(rng.choice([0.05, 0.1, 0.25])),
                    origin_x=float(rng.uniform(-5, 5)), origin_y=float(rng.uniform(-5, 5)))
    values = np.array([FREE] * int(rng.integers(1, 40)) + [OCCUPIED, UNKNOWN], dtype=np.int8)
    grid = rng.choice(values, spec.shape)
    lo = np.array([spec.origin_x, spec.origin_y]) - 1.0  # some points off the grid
    hi = lo + 2.0 + np.array([cols, rows]) * spec.resolution
    points = rng.uniform(lo, hi, (int(rng.integers(0, 80)), 2))
    offsets = disc_offsets(spec.resolution, float(rng.choice([-math.inf, 0.0, 0.1, 0.2092, 0.5])))
    return grid, spec, points, offsets


@pytest.mark.parametrize("seed", range(20))
def test_near_obstacle_equals_the_twin(seed):
    grid, spec, points, offsets = random_scene(np.random.default_rng(seed))
    got = near_obstacle(grid, spec, points, offsets)
    assert got.dtype == np.bool_ and got.shape == (len(points),)
    assert np.array_equal(got, twin_near_obstacle(grid, spec, points, offsets))
