"""The built-in worlds against the seed's ground-truth maps (read from ../shared, never copied)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN
from mrexplore.world import BUILTIN_WORLDS, load_world, read_map_yaml, world_stats

SEED_MAPS = Path(__file__).resolve().parents[2].parent / "shared" / "reference" / "seed_maps"


@pytest.fixture(scope="module")
def seed_maps() -> Path:
    if not SEED_MAPS.is_dir():
        pytest.skip(f"the thesis' seed maps are not on this machine: this comparison needs the folder "
                    f"{SEED_MAPS}")
    return SEED_MAPS


@pytest.mark.parametrize("name", BUILTIN_WORLDS)
def test_builtin_world_matches_the_seed_map(seed_maps, name):
    reference = read_map_yaml(seed_maps / f"{name}.yaml")  # maze.yaml names mazetwo.pgm
    ours = load_world(name).truth
    assert ours.spec == reference.spec
    assert not (reference.data == UNKNOWN).any()  # nothing lies between the seed's thresholds
    ours_wall, seed_wall = ours.data == OCCUPIED, reference.data == OCCUPIED
    iou = np.count_nonzero(ours_wall & seed_wall) / np.count_nonzero(ours_wall | seed_wall)
    assert iou >= 0.97, f"{name}: occupied-cell IoU {iou:.4f}"
    free, seed_free = (np.count_nonzero(grid.data == FREE) for grid in (ours, reference))
    assert abs(free - seed_free) <= 0.02 * seed_free, f"{name}: free cells {free} vs {seed_free}"


@pytest.mark.parametrize("name", BUILTIN_WORLDS)
def test_seed_map_stats_follow_the_env_stats_rule(seed_maps, name):
    expected = yaml.safe_load((seed_maps / f"{name}_stats.yaml").read_text())
    stats = world_stats(read_map_yaml(seed_maps / f"{name}.yaml"))
    for key in ("Free_Area", "Occupied_Area", "Total_Area"):
        assert stats[key] == pytest.approx(expected[key], abs=0.005), key


@pytest.mark.parametrize("name", BUILTIN_WORLDS)
def test_seed_start_poses_are_free_in_the_seed_map(seed_maps, name):
    reference = read_map_yaml(seed_maps / f"{name}.yaml")
    for start, poses in load_world(name).starts.items():
        for pose in poses:
            row, col = reference.spec.cell_of(pose.x, pose.y)
            assert reference.data[row, col] == FREE, (start, pose)
