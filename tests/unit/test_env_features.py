"""The environment's observation functions: map codes, crops and frontier targets."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

pytest.importorskip("pettingzoo")
pytest.importorskip("gymnasium")

from mrexplore.env import features  # noqa: E402
from mrexplore.env.features import crop, frontier_targets, map_codes, nearest  # noqa: E402
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec  # noqa: E402
from mrexplore.robot.frontiers import frontier_clusters  # noqa: E402


def test_docstring_examples():
    assert doctest.testmod(features).failed == 0


def slow_crop(codes, spec, x, y, cells, downsample):
    """The obvious twin: each observation cell looks up its map cells one by one."""
    row, col = spec.cell_of(x, y)
    size = cells * downsample
    out = np.zeros((cells, cells), dtype=np.uint8)
    for i in range(cells):
        for j in range(cells):
            for a in range(downsample):
                for b in range(downsample):
                    r = row - size // 2 + i * downsample + a
                    c = col - size // 2 + j * downsample + b
                    if 0 <= r < spec.rows and 0 <= c < spec.cols:
                        out[i, j] = max(out[i, j], codes[r, c])
    return out


@given(st.integers(0, 2**32 - 1), st.floats(-3.0, 5.0), st.floats(-3.0, 5.0),
       st.integers(1, 6), st.integers(1, 4))
def test_crop_matches_the_cell_by_cell_twin(seed, x, y, cells, downsample):
    rng = np.random.default_rng(seed)
    spec = GridSpec(rows=13, cols=17, resolution=0.2, origin_x=-0.5, origin_y=0.3)
    grid = rng.choice(np.array([UNKNOWN, FREE, OCCUPIED], dtype=np.int8), size=spec.shape)
    codes = map_codes(grid)
    assert np.array_equal(crop(codes, spec, x, y, cells, downsample),
                          slow_crop(codes, spec, x, y, cells, downsample))


def test_crop_centres_the_robot_and_is_unknown_off_the_map():
    spec = GridSpec(rows=10, cols=10, resolution=1.0, origin_x=0.0, origin_y=0.0)
    codes = np.ones(spec.shape, dtype=np.uint8)
    codes[5, 5] = 2
    out = crop(codes, spec, 5.5, 5.5, cells=4, downsample=1)
    assert out[2, 2] == 2  # the robot's cell at (cells // 2, cells // 2)
    far = crop(codes, spec, 100.0, 100.0, cells=4, downsample=2)
    assert not far.any()


def test_frontier_targets_are_frontier_cells_one_per_cluster():
    spec = GridSpec(rows=20, cols=30, resolution=0.1, origin_x=0.0, origin_y=0.0)
    grid = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    grid[2:18, 2:12] = FREE  # a known room, unknown around it: one ring of frontier cells
    grid[5:8, 20:28] = FREE  # a second, separate known patch
    labels, n = frontier_clusters(grid, 3)
    targets = frontier_targets(grid, spec, 3)
    assert len(targets) == n == 2
    cells = spec.cell_of(targets.points[:, 0], targets.points[:, 1])
    assert labels[cells].tolist() == [1, 2]
    assert targets.sizes.tolist() == np.bincount(labels.ravel())[1:].tolist()


def test_frontier_targets_of_a_map_without_frontiers():
    spec = GridSpec(rows=5, cols=5, resolution=0.1, origin_x=0.0, origin_y=0.0)
    targets = frontier_targets(np.zeros(spec.shape, dtype=np.int8), spec, 1)
    assert len(targets) == 0 and targets.points.shape == (0, 2)
    assert nearest(targets, 0.0, 0.0, 3, 0.5).size == 0
