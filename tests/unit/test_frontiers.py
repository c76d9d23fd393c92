"""frontiers: frontier cells (free, touching unknown by a 4-neighbour) and their 8-connected
clusters, against nested loops and scipy."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from reference import frontier_clusters_reference, frontier_reference
from scipy import ndimage

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN
from mrexplore.robot.frontiers import frontier_clusters, frontier_mask

VALUES = np.array([UNKNOWN, FREE, OCCUPIED], dtype=np.int8)

grids = hnp.arrays(
    np.int8,
    hnp.array_shapes(min_dims=2, max_dims=2, min_side=1, max_side=14),
    elements=st.sampled_from([UNKNOWN, FREE, OCCUPIED]),
)


@settings(max_examples=100, deadline=None)
@given(grid=grids)
def test_frontier_cells_are_free_and_touch_unknown(grid):
    mask = frontier_mask(grid)
    assert mask.dtype == bool and mask.shape == grid.shape
    rows, cols = grid.shape
    for r, c in np.argwhere(mask):
        assert grid[r, c] == FREE
        around = [(r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)]
        assert any(0 <= a < rows and 0 <= b < cols and grid[a, b] == UNKNOWN for a, b in around)
    np.testing.assert_array_equal(mask, frontier_reference(grid))


@settings(max_examples=100, deadline=None)
@given(grid=grids, min_size=st.integers(1, 5))
def test_frontier_clusters_are_the_big_enough_8_components(grid, min_size):
    labels, n = frontier_clusters(grid, min_size)
    assert labels.dtype == np.int32 and labels.shape == grid.shape
    components, count = ndimage.label(frontier_reference(grid), structure=np.ones((3, 3)))
    kept = [k for k in range(1, count + 1) if (components == k).sum() >= min_size]
    assert n == len(kept)
    assert set(np.unique(labels[labels > 0]).tolist()) == set(range(1, n + 1))
    # each kept component is one cluster, whole; dropped components are 0
    for k in range(1, count + 1):
        values = np.unique(labels[components == k])
        assert len(values) == 1
        assert (values[0] > 0) == (k in kept)
    assert not labels[components == 0].any()


@pytest.mark.parametrize("seed", range(5))
def test_frontier_mask_matches_nested_loops_on_random_maps(seed):
    rng = np.random.default_rng(seed)
    grid = VALUES[rng.integers(0, 3, (40 + seed, 31))]
    np.testing.assert_array_equal(frontier_mask(grid), frontier_reference(grid))


def test_frontier_hand_worked():
    grid = np.array([
        [0, 0, -1],
        [0, 100, -1],
    ], dtype=np.int8)
    # (0,1) touches the unknown (0,2); (1,0) touches nothing unknown; diagonals do not count
    np.testing.assert_array_equal(frontier_mask(grid).astype(int), [[0, 1, 0], [0, 0, 0]])
    diagonal_only = np.array([[0, 100], [100, -1]], dtype=np.int8)
    assert not frontier_mask(diagonal_only).any()


def test_frontier_clusters_join_diagonals_and_drop_small_ones():
    grid = np.full((5, 7), UNKNOWN, dtype=np.int8)
    grid[1, 1] = grid[2, 2] = FREE  # diagonal neighbours: one cluster of 2
    grid[4, 6] = FREE  # alone: a cluster of 1
    labels, n = frontier_clusters(grid)
    assert n == 2
    assert labels[1, 1] == labels[2, 2] == 1 and labels[4, 6] == 2
    labels, n = frontier_clusters(grid, min_size=2)
    assert n == 1 and labels[1, 1] == labels[2, 2] == 1 and labels[4, 6] == 0
    labels, n = frontier_clusters(grid, min_size=3)
    assert n == 0 and not labels.any()


def test_no_frontier_on_a_fully_known_or_fully_unknown_map():
    for value in (FREE, UNKNOWN, OCCUPIED):
        labels, n = frontier_clusters(np.full((4, 4), value, dtype=np.int8))
        assert n == 0 and not labels.any()


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("min_size", [1, 3, 10])
def test_compiled_clusters_equal_the_numpy_ones(seed, min_size):
    rng = np.random.default_rng(seed)
    # blobs of free space in unknown, with walls: clusters of many sizes
    grid = VALUES[rng.choice(3, size=(60 + seed, 47), p=[0.45, 0.45, 0.1])]
    labels, n = frontier_clusters(grid, min_size)
    ref_labels, ref_n = frontier_clusters_reference(grid, min_size)
    assert n == ref_n
    assert labels.dtype == np.int32
    np.testing.assert_array_equal(labels, ref_labels)


def test_compiled_clusters_on_edge_cases():
    for grid in (np.zeros((0, 0), np.int8), np.zeros((1, 1), np.int8), np.full((3, 3), -1, np.int8),
                 np.array([[0, -1]], np.int8), np.array([[-1], [0]], np.int8)):
        labels, n = frontier_clusters(grid, 1)
        ref_labels, ref_n = frontier_clusters_reference(grid, 1)
        assert n == ref_n
        np.testing.assert_array_equal(labels, ref_labels)
