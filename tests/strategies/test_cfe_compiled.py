"""CFE's compiled kernels against the plain functions they replace, exactly, on seeded random
grids: the filter's check of centroids against a robot map (``_kernels.cfe_check``) against
``gradient_walk`` and ``excluded`` on the whole-grid Sobel magnitude and unknown counts, and the
allocator's straight-line lengths (``_kernels.cfe_path_lengths``) against ``path_lengths``."""

from __future__ import annotations

import numpy as np
import pytest

from mrexplore import _kernels
from mrexplore.strategies.cfe.allocate import path_lengths
from mrexplore.strategies.cfe.detect import sobel_magnitude, unknown_neighbours
from mrexplore.strategies.cfe.filter import excluded, gradient_walk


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
