"""Robot maps with gmapping's extent: the first box, the growth rule (10 m step, 3.2 m patches),
the published geometry, merging maps of different extents, and metrics on such maps."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mrexplore.config import MappingConfig, Scenario, SimConfig
from mrexplore.evaluation.metrics import Trace
from mrexplore.evaluation.record import METRICS, Evidence
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec
from mrexplore.robot.mapping import RobotMap, enlarged_extent, snapped_box
from mrexplore.robot.merge import (
    IDENTITY,
    lattice_offset,
    merge_aligned,
    merge_maps,
    overlap,
    paste,
    union_spec,
)
from mrexplore.sim.loop import Simulation

CONFIG = MappingConfig()
# a 20 x 30 m canvas at 0.1 m, origin on a whole cell
CANVAS = GridSpec(rows=300, cols=200, resolution=0.1, origin_x=-10.0, origin_y=-15.0)


def test_the_first_extent_is_the_launch_box_snapped_outward_to_whole_cells():
    robot_map = RobotMap.empty(CANVAS, (0.03, -0.07), CONFIG)
    extent = robot_map.extent
    x0, x1, y0, y1 = extent.bounds
    # -5 + 0.03 = -4.97 -> -5.0; 5.03 -> 5.1; -5.07 -> -5.1; 4.93 -> 5.0
    assert (x0, x1, y0, y1) == pytest.approx((-5.0, 5.1, -5.1, 5.0))
    assert lattice_offset(extent, CANVAS) is not None
    assert robot_map.published.shape == extent.shape == robot_map.published_spec.shape
    assert (robot_map.published == UNKNOWN).all()


def test_extent_world_is_the_canvas():
    robot_map = RobotMap.empty(CANVAS, (0.0, 0.0), MappingConfig(extent="world"))
    assert robot_map.extent == robot_map.published_spec == CANVAS
    assert RobotMap.empty(CANVAS).extent == CANVAS


FIRST = GridSpec(rows=100, cols=100, resolution=0.1, origin_x=-5.0, origin_y=-5.0)


def test_a_box_inside_the_map_changes_nothing():
    assert enlarged_extent(FIRST, FIRST, (-4.9, -4.9), (4.9, 4.9), CONFIG) is FIRST


def test_growth_moves_only_the_sides_left_to_the_box_plus_10_m_in_whole_patches():
    # a hit 7 m east: the east side moves to 7 + 10 = 17 m, i.e. cell 220 from the corner, and
    # Map::resize rounds up to whole patches: ceil(220 / 32) = 7 patches = 224 cells (22.4 m).
    # The other sides stay, but are rounded out to patches too: north cell 99 -> 4 patches.
    grown = enlarged_extent(FIRST, FIRST, (-1.0, -1.0), (7.0, 1.0), CONFIG)
    assert (grown.origin_x, grown.origin_y) == pytest.approx((-5.0, -5.0))
    assert (grown.cols, grown.rows) == (224, 128)
    assert grown.bounds[1] == pytest.approx(17.4) and grown.bounds[1] >= 7.0 + CONFIG.enlarge_step
    # a hit 3 m west of the map: -8 - 10 = -18 m = cell -130 -> floor(-130 / 32) = -5 patches
    west = enlarged_extent(grown, FIRST, (-8.0, 0.0), (0.0, 0.0), CONFIG)
    assert west.origin_x == pytest.approx(-5.0 - 5 * 3.2)
    assert west.bounds[1] == pytest.approx(grown.bounds[1])  # the east side stays
    # patches count from the first map's corner: every edge lies on its 3.2 m lattice
    for edge in (west.origin_x, west.bounds[1], west.origin_y, west.bounds[3]):
        assert ((edge + 5.0) / 3.2) == pytest.approx(round((edge + 5.0) / 3.2))


def test_growth_follows_the_step_and_patch_parameters():
    config = MappingConfig(enlarge_step=2.0, patch_cells=1)
    grown = enlarged_extent(FIRST, FIRST, (0.0, 0.0), (6.0, 0.0), config)
    # 6 + 2 m is cell 130 from the corner; Map::resize's size ceil(130 / 1) - 0 leaves it out
    assert grown.cols == 130
    assert grown.rows == FIRST.rows  # a side the box did not leave never shrinks


def test_a_scan_grows_the_map_and_the_published_map_shows_the_extent_at_publication():
    robot_map = RobotMap.empty(CANVAS, (0.0, 0.0), CONFIG)
    first = robot_map.extent
    robot_map.publish()
    # one beam east to a wall 8 m away (inside the canvas, outside the first box)
    robot_map.integrate(0.0, 0.05, np.array([0.0]), np.array([8.0]), CONFIG)
    assert robot_map.extent != first
    assert robot_map.extent.bounds[1] >= 18.0
    assert robot_map.published_spec == first  # not published yet
    published = robot_map.publish()
    assert robot_map.published_spec == robot_map.extent and published.shape == robot_map.extent.shape
    # the beam's cells are known where they are; cells of the extent beyond the canvas are unknown
    row, col = robot_map.extent.cell_of(4.0, 0.05)
    assert published[row, col] == FREE
    row, col = robot_map.extent.cell_of(8.05, 0.05)
    assert published[row, col] == OCCUPIED
    beyond = robot_map.extent.cell_of(12.0, 0.05)  # the canvas ends at x = 10 m
    assert published[beyond] == UNKNOWN
    np.testing.assert_array_equal(paste(published, robot_map.extent, CANVAS)[:, :],
                                  np.where(np.isnan(robot_map.logodds), UNKNOWN,
                                           np.where(robot_map.logodds > 0, OCCUPIED, FREE)))


def test_skipped_readings_do_not_grow_the_map():
    robot_map = RobotMap.empty(CANVAS, (0.0, 0.0), CONFIG)
    first = robot_map.extent
    # beyond maxRange (50 m): skipped by gmapping's computeActiveArea too
    robot_map.integrate(0.0, 0.0, np.array([0.0]), np.array([np.inf]), CONFIG, sensor_max=60.0)
    assert robot_map.extent == first


# -- lattice helpers and the merge ------------------------------------------------------------

def test_lattice_offset_and_overlap():
    a = GridSpec(rows=3, cols=4, resolution=0.1, origin_x=0.2, origin_y=-0.1)
    b = GridSpec(rows=5, cols=5, resolution=0.1, origin_x=0.0, origin_y=0.0)
    assert lattice_offset(a, b) == (-1, 2)
    dst, src = overlap(a, b)
    assert dst == (slice(0, 2), slice(2, 5)) and src == (slice(1, 3), slice(0, 3))
    shifted = dataclasses.replace(a, origin_x=0.25)
    assert lattice_offset(shifted, b) is None
    with pytest.raises(ValueError, match="lattice"):
        overlap(shifted, b)
    far = dataclasses.replace(a, origin_x=5.0)
    assert overlap(far, b) is None
    assert (paste(np.zeros(a.shape, np.int8), far, b) == UNKNOWN).all()


def random_map(rng, shape):
    return rng.choice(np.array([UNKNOWN, FREE, OCCUPIED], dtype=np.int8), size=shape)


def test_merge_of_maps_of_different_extents_is_their_union():
    rng = np.random.default_rng(11)
    specs = [GridSpec(rows=6, cols=9, resolution=0.1, origin_x=-0.3, origin_y=0.0),
             GridSpec(rows=10, cols=4, resolution=0.1, origin_x=0.4, origin_y=-0.5),
             GridSpec(rows=3, cols=3, resolution=0.1, origin_x=-1.0, origin_y=0.9)]
    maps = [random_map(rng, s.shape) for s in specs]
    merged, spec = merge_aligned(maps, specs)
    assert spec == union_spec(specs)
    assert spec.bounds == pytest.approx((-1.0, 0.8, -0.5, 1.2))
    # the fast slicing path agrees with the general rigid-transform merge into the same grid
    np.testing.assert_array_equal(merged, merge_maps(maps, specs, [IDENTITY] * 3, spec))
    # and with a cell-by-cell maximum of the maps pasted onto it
    expected = np.maximum.reduce([paste(m, s, spec) for m, s in zip(maps, specs, strict=True)])
    np.testing.assert_array_equal(merged, expected)


# -- metrics on maps of their own extents -----------------------------------------------------

def test_metrics_do_not_depend_on_the_maps_extents():
    rng = np.random.default_rng(5)
    truth_spec = GridSpec(rows=20, cols=30, resolution=0.1, origin_x=0.0, origin_y=0.0)
    truth = random_map(rng, truth_spec.shape)
    truth[truth == UNKNOWN] = FREE
    robots = [random_map(rng, truth_spec.shape) for _ in range(2)]
    merged = np.maximum(robots[0], robots[1])
    own = [GridSpec(rows=40, cols=40, resolution=0.1, origin_x=-0.5, origin_y=-1.0),
           GridSpec(rows=26, cols=60, resolution=0.1, origin_x=-2.0, origin_y=-0.3)]
    grown = [paste(m, truth_spec, s) for m, s in zip(robots, own, strict=True)]
    merged_grown, merged_spec = merge_aligned(grown, own)
    trace = Trace(n_robots=2)
    trace.add(0.0, 0.5, 1.0, 0.1, [(0, 0, 0), (1, 1, 0)], [0.0, 0.0])
    common = dict(trace=trace, stop_at=0.95, distances=(1.0, 2.0), truth=truth, resolution=0.1,
                  explorable_cells=100, thesis_total_m2=6.0, wall_time_s=0.0)
    world = Evidence(merged=merged, robot_maps=tuple(robots), **common)
    extents = Evidence(merged=merged_grown, robot_maps=tuple(grown), merged_spec=merged_spec,
                       robot_specs=tuple(own), truth_spec=truth_spec, **common)
    for metric in METRICS:
        assert metric.compute(extents) == metric.compute(world), metric.key


@pytest.mark.parametrize("extent", ["world", "gmapping"])
def test_a_run_keeps_its_maps_on_one_lattice(extent):
    scenario = Scenario(world="office", strategy="nearest", sim=SimConfig(max_time=6.0),
                        mapping=MappingConfig(extent=extent))
    sim = Simulation(scenario)
    result = sim.run()
    world = sim.spec
    if extent == "world":
        assert result.merged_spec == world and all(s == world for s in result.robot_specs)
    else:
        # the first scan already reaches the outer walls: every map is far larger than the world
        assert all(s.width_m > world.width_m and s.height_m > world.height_m
                   for s in result.robot_specs)
        assert result.merged_spec == union_spec(result.robot_specs)
    assert all(lattice_offset(s, world) is not None for s in result.robot_specs)
    assert result.merged.shape == result.merged_spec.shape
    assert result.metrics["completeness"] > 0.0


def test_snapped_box_covers_the_box():
    box = snapped_box(CANVAS, -0.04, 0.01, 0.31, 0.2)
    assert box.bounds == pytest.approx((-0.1, 0.4, 0.0, 0.2))
