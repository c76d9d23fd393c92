"""Generated worlds: seeded, connected, of the asked size; and the generate command."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from mrexplore.cli import app
from mrexplore.errors import InputError
from mrexplore.grid import FREE, OCCUPIED
from mrexplore.imaging import label8
from mrexplore.world import load_world
from mrexplore.world.generate import building, corridor, loop


def components(grid) -> int:
    return label8(grid.data == FREE)[1]


@pytest.mark.parametrize("seed", range(4))
def test_a_building_is_one_connected_free_space_with_rooms(seed):
    grid = building(40.0, 30.0, seed)
    assert grid.data.shape == (300, 400) and grid.spec.resolution == 0.1
    assert components(grid) == 1
    # rooms: the interior holds walls besides the outer frame
    inner = grid.data[5:-5, 5:-5]
    assert 0.03 < (inner == OCCUPIED).mean() < 0.3


def test_the_same_seed_gives_the_same_building_and_another_seed_another():
    assert np.array_equal(building(30, 30, 7).data, building(30, 30, 7).data)
    assert not np.array_equal(building(30, 30, 7).data, building(30, 30, 8).data)


def test_a_loop_is_a_ring_and_a_corridor_is_straight():
    ring = loop(20.0, 2.0)
    assert components(ring) == 1
    assert ring.data[100, 100] == OCCUPIED  # the solid core
    assert ring.data[5, 100] == FREE  # the ring
    hall = corridor(20.0, 2.0)
    assert hall.spec.width_m == pytest.approx(20.4) and hall.spec.height_m == pytest.approx(2.4)
    assert (hall.data[2:-2, 2:-2] == FREE).all()


def test_too_small_is_refused():
    with pytest.raises(InputError, match="too small"):
        building(0.5, 0.5)


def test_the_command_writes_a_map_that_loads(tmp_path):
    out = tmp_path / "b.yaml"
    result = CliRunner().invoke(app, ["generate", "building", "--size", "30x20", "--seed", "2",
                                      "--out", str(out)])
    assert result.exit_code == 0, result.output
    world = load_world(out)
    assert np.array_equal(world.truth.data, building(30, 20, 2).data)
    bad = CliRunner().invoke(app, ["generate", "loop", "--size", "big", "--out", str(out)])
    assert bad.exit_code == 2 and "WIDTHxHEIGHT" in bad.output
