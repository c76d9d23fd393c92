"""The baselines' compiled kernels (``_baselines.pyx``: bfs4, label_linked, MMPF's descent) against
plain, slow twins on seeded random scenes, exactly (the same arrays, the same goal cells).

The twins restate the numba kernels the compiled ones replaced, in the same order of operations;
before numba was removed, the compiled kernels returned exactly what numba returned on these
scenes and on 3000 more of each kind."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from mrexplore import _baselines
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN
from mrexplore.strategies import mmpf
from mrexplore.strategies.baseline_common import bfs4, label_linked, linked_offsets

SCENES = 60


def bfs4_twin(passable: np.ndarray, sources: list[int]) -> np.ndarray:
    rows, cols = passable.shape
    steps = np.full((rows, cols), -1, dtype=np.int32)
    queue: deque[tuple[int, int]] = deque()
    for flat in sources:
        r, c = divmod(flat, cols)
        if steps[r, c] < 0:
            steps[r, c] = 0
            queue.append((r, c))
    while queue:
        r, c = queue.popleft()
        for dr, dc in ((0, -1), (0, 1), (-1, 0), (1, 0)):  # left, right, row-1, row+1
            nr, nc = r + dr, c + dc
            if 0 <= nr < rows and 0 <= nc < cols and steps[nr, nc] < 0 and passable[nr, nc]:
                steps[nr, nc] = steps[r, c] + 1
                queue.append((nr, nc))
    return steps


def label_linked_twin(mask: np.ndarray, max_l1: int) -> tuple[np.ndarray, int]:
    rows, cols = mask.shape
    offsets = [(dr, dc) for dr in range(-max_l1, max_l1 + 1) for dc in range(-max_l1, max_l1 + 1)
               if 0 < abs(dr) + abs(dc) <= max_l1]
    labels = np.zeros((rows, cols), dtype=np.int32)
    n = 0
    for r0 in range(rows):
        for c0 in range(cols):
            if not mask[r0, c0] or labels[r0, c0]:
                continue
            n += 1
            labels[r0, c0] = n
            queue = deque([(r0, c0)])
            while queue:
                r, c = queue.popleft()
                for dr, dc in offsets:
                    nr, nc = r + dr, c + dc
                    if 0 <= nr < rows and 0 <= nc < cols and mask[nr, nc] and not labels[nr, nc]:
                        labels[nr, nc] = n
                        queue.append((nr, nc))
    return labels, n


def potential_twin(dist, gains, k_attract, path, river, others, radius_cells, scale, r, c) -> float:
    """mmpf_node.cpp's potential of cell (r, c), summed in its order (floats as Python floats)."""
    attract = 0.0
    for j in range(len(gains)):
        d = int(dist[j, r, c])
        if d >= 1 and gains[j] != 0.0:
            attract -= k_attract * float(gains[j]) / d
    for cell in path:
        if cell == (r, c):
            attract += river * mmpf.PATH_PENALTY
    for orow, ocol in others:
        dis = abs(r - int(orow)) + abs(c - int(ocol))
        if dis < radius_cells:
            attract += (radius_cells - dis) * scale
    return attract


def descend_twin(dist, gains, centres, start, others, params, resolution, free):
    radius_cells = params.robot_interfere_radius / resolution
    scale = resolution / mmpf.ORIGINAL_CELL
    k, rows, cols = dist.shape
    args = (dist, gains, params.k_attract)
    path = [(int(start[0]), int(start[1]))]
    current, river, min_dis, iteration = 10000.0, 1.0, 10000, 1
    while iteration < mmpf.MAX_ITERATIONS and min_dis > 1:
        r, c = path[-1]
        best, best_cell = 1e18, None
        for dr, dc in ((0, 1), (-1, 0), (0, -1), (1, 0)):  # col+1, row-1, col-1, row+1
            nr, nc = r + dr, c + dc
            if 0 <= nr < rows and 0 <= nc < cols and (free is None or free[nr, nc]):
                pot = potential_twin(*args, path, river, others, radius_cells, scale, nr, nc)
                if pot < best:
                    best, best_cell = pot, (nr, nc)
        if best_cell is not None and current > best:
            path.append(best_cell)
            current = best
        else:
            river += 1.0
            if params.river_refill:
                current = potential_twin(*args, path, river, others, radius_cells, scale, r, c)
        r, c = path[-1]
        for j in range(k):
            d = int(dist[j, r, c])
            if gains[j] == 0.0 or (d == 0 and abs(r - centres[j, 0]) + abs(c - centres[j, 1]) > 0):
                continue
            min_dis = min(min_dis, d)
        iteration += 1
    return path[-1]


def random_grid(rng: np.random.Generator) -> np.ndarray:
    """int8 (rows, cols): free rooms and walls in unknown, with unknown and wall specks."""
    rows, cols = (int(v) for v in rng.integers(6, 36, size=2))
    grid = np.full((rows, cols), UNKNOWN, dtype=np.int8)
    for _ in range(int(rng.integers(1, 6))):
        r, c = int(rng.integers(0, rows)), int(rng.integers(0, cols))
        h, w = (int(v) for v in rng.integers(2, 16, size=2))
        grid[max(r - 1, 0):r + h + 1, max(c - 1, 0):c + w + 1] = OCCUPIED
        grid[r:r + h, c:c + w] = FREE
    grid[rng.random(grid.shape) < 0.05] = UNKNOWN
    grid[rng.random(grid.shape) < 0.05] = OCCUPIED
    return grid


@pytest.mark.parametrize("seed", range(SCENES))
def test_bfs4_is_its_twin(seed):
    rng = np.random.default_rng(seed)
    passable = rng.random(tuple(int(v) for v in rng.integers(1, 40, size=2))) < rng.uniform(0.3, 0.9)
    sources = [int(s) for s in rng.integers(0, passable.size, size=int(rng.integers(1, 4)))]
    np.testing.assert_array_equal(bfs4(passable, sources), bfs4_twin(passable, sources))
    # not C-contiguous, not bool: the wrapper converts
    view = np.asfortranarray(passable.astype(np.int64))
    np.testing.assert_array_equal(bfs4(view, sources), bfs4_twin(passable, sources))


def test_bfs4_refuses_a_source_outside_the_grid():
    with pytest.raises(ValueError, match="outside"):
        bfs4(np.ones((2, 3), dtype=bool), [6])


@pytest.mark.parametrize("seed", range(SCENES))
def test_label_linked_is_its_twin(seed):
    rng = np.random.default_rng(seed)
    mask = rng.random(tuple(int(v) for v in rng.integers(1, 40, size=2))) < rng.uniform(0.02, 0.6)
    link = int(rng.integers(1, 4))
    labels, n = label_linked(mask, link)
    twin, n_twin = label_linked_twin(mask, link)
    assert n == n_twin and labels.dtype == np.int32
    np.testing.assert_array_equal(labels, twin)


def descend_scene(seed: int):
    """A descent's inputs from the MMPF pipeline on a random grid (clusters left out at random)."""
    rng = np.random.default_rng(seed)
    grid = random_grid(rng)
    resolution = float(rng.choice([0.05, 0.1]))
    found = mmpf.targets(grid, resolution, float(rng.choice([0.0, 0.3])))
    clusters = mmpf.cluster_targets(found, int(rng.integers(1, 4)))
    dist = mmpf.distance_maps(grid, clusters.centres)
    gains = np.where(rng.random(clusters.gains.shape) < 0.2, 0, clusters.gains)
    free_rows, free_cols = np.nonzero(grid == FREE)
    if free_rows.size and rng.random() < 0.8:
        k = int(rng.integers(0, free_rows.size))
        start = (int(free_rows[k]), int(free_cols[k]))
    else:
        start = (int(rng.integers(0, grid.shape[0])), int(rng.integers(0, grid.shape[1])))
    m = int(rng.integers(0, 4))
    others = np.stack([rng.integers(0, grid.shape[0], size=m), rng.integers(0, grid.shape[1], size=m)],
                      axis=1).astype(np.int64)
    params = mmpf.MMPFParams(k_attract=float(rng.choice([1.0, rng.uniform(0.1, 5.0)])),
                             robot_interfere_radius=float(rng.uniform(0.0, 3.0)),
                             river_refill=bool(rng.random() < 0.7))
    free = grid == FREE if rng.random() < 0.7 else None
    return dist, gains, clusters.centres, start, others, params, resolution, free


@pytest.mark.parametrize("seed", range(SCENES))
def test_descend_is_its_twin(seed):
    dist, gains, centres, start, others, params, resolution, free = descend_scene(seed)
    goal = mmpf.descend(dist, gains, centres, start, others, params, resolution, free)
    assert goal == descend_twin(dist, gains, centres, start, others, params, resolution, free)
    assert all(type(v) is int for v in goal)


def test_descend_with_no_cluster_walks_on_repulsion_alone():
    """k = 0: nothing stops the descent but its 3000 iterations; a teammate pushes it away."""
    dist = np.zeros((0, 5, 9), dtype=np.int32)
    none = np.zeros(0, dtype=np.int64)
    params = mmpf.MMPFParams(robot_interfere_radius=1.0)
    mate = np.array([[2, 3]], dtype=np.int64)
    goal = mmpf.descend(dist, none, none.reshape(0, 2), (2, 4), mate, params, 0.1)
    assert goal == descend_twin(dist, none, none.reshape(0, 2), (2, 4), mate, params, 0.1, None)
    assert goal != (2, 4)


def test_descend_refuses_a_start_outside_the_grid():
    dist = np.zeros((1, 3, 3), dtype=np.int32)
    with pytest.raises(ValueError, match="outside"):
        mmpf.descend(dist, np.ones(1), np.zeros((1, 2), dtype=np.int64), (3, 0),
                     np.zeros((0, 2), dtype=np.int64), mmpf.MMPFParams(), 0.1)


def test_offsets_are_the_twins():
    assert linked_offsets(2).tolist() == [[-2, 0], [-1, -1], [-1, 0], [-1, 1], [0, -2], [0, -1],
                                          [0, 1], [0, 2], [1, -1], [1, 0], [1, 1], [2, 0]]
    assert _baselines.label_linked(np.ones((1, 3), dtype=np.uint8), linked_offsets(1))[1] == 1

