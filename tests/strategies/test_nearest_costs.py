"""nearest's step costs, brought up to date block by block, against the whole-grid ones."""

from __future__ import annotations

import numpy as np
import pytest

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, Pose
from mrexplore.robot.planning import changed_tiles
from mrexplore.strategies.base import TeamInfo
from mrexplore.strategies.nearest import Nearest, NearestParams, cost_grid


def test_changed_tiles_names_the_blocks_with_a_difference():
    old = np.zeros((10, 7), dtype=np.int8)
    new = old.copy()
    new[0, 0] = 1
    new[9, 6] = 1  # the last, cut blocks
    assert changed_tiles(old, new, 4) == [((0, 3), (0, 3)), ((8, 9), (4, 6))]
    assert changed_tiles(old, old, 4) == []


def _team(resolution: float) -> TeamInfo:
    return TeamInfo(n_robots=2, start_poses=(Pose(0.0, 0.0, 0.0), Pose(1.0, 0.0, 0.0)),
                    resolution=resolution, robot_radius=0.2, sensor_range=5.0, goal_tolerance=0.5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_kept_costs_equal_the_whole_grid_ones_after_each_change(seed):
    rng = np.random.default_rng(seed)
    shape = (150, 170)  # not a multiple of the block
    grid = np.full(shape, UNKNOWN, dtype=np.int8)
    strategy = Nearest(NearestParams(clearance=0.3))
    strategy.reset(_team(0.05), np.random.default_rng(0))
    for _ in range(12):
        # a few robots' worth of changes: free discs and walls, some at the edges
        for _ in range(int(rng.integers(1, 4))):
            r, c = int(rng.integers(0, shape[0])), int(rng.integers(0, shape[1]))
            rr, cc = np.ogrid[:shape[0], :shape[1]]
            grid[(rr - r) ** 2 + (cc - c) ** 2 < int(rng.integers(4, 400))] = FREE
            grid[max(r - 3, 0):r + 3, c] = OCCUPIED
            if rng.random() < 0.3:
                grid[r, :] = UNKNOWN  # cells may go back to unknown
        got = strategy._cost(grid).copy()
        np.testing.assert_array_equal(got, cost_grid(grid, 0.05, 0.3))


def test_a_new_map_shape_starts_afresh():
    strategy = Nearest(NearestParams())
    strategy.reset(_team(0.1), np.random.default_rng(0))
    small = np.zeros((20, 20), dtype=np.int8)
    strategy._cost(small)
    large = np.zeros((30, 25), dtype=np.int8)
    large[10, 10] = OCCUPIED
    np.testing.assert_array_equal(strategy._cost(large), cost_grid(large, 0.1, 0.2))
