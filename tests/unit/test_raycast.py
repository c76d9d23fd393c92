"""raycast: the compiled grid walk + distance-field march against the slow slab-method twin, and
hand-worked rays (along a row, through a diagonal gap, from inside a wall, off the grid)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import ray_hit_reference

from mrexplore.grid import GridSpec
from mrexplore.sim.raycast import (
    RayCaster,
    beam_angles,
    cast_discs,
    cast_rays,
    clearance_cells,
    min_disc_ranges,
)

TOL = 1e-9  # [m]


def random_scene(seed: int, shape: tuple[int, int], density: float, resolution: float,
                 room: bool = False):
    """A seeded random blocked grid with an arbitrary origin (optionally walled in)."""
    rng = np.random.default_rng(seed)
    blocked = rng.random(shape) < density
    if room:
        blocked[0, :] = blocked[-1, :] = blocked[:, 0] = blocked[:, -1] = True
    spec = GridSpec(shape[0], shape[1], resolution, rng.uniform(-7, 7), rng.uniform(-7, 7))
    return rng, blocked, spec


def random_sensor(rng, blocked, spec):
    """A uniformly random point inside a uniformly random free cell."""
    free = np.argwhere(~blocked)
    row, col = free[rng.integers(len(free))]
    return (spec.origin_x + (col + rng.random()) * spec.resolution,
            spec.origin_y + (row + rng.random()) * spec.resolution)


def assert_ranges_agree(got, blocked, spec, sx, sy, angles, max_range):
    for angle, value in zip(angles, got, strict=True):
        expected = ray_hit_reference(blocked, spec, sx, sy, float(angle), max_range)
        if math.isinf(expected):
            assert math.isinf(value), (sx, sy, angle, max_range, value)
        else:
            assert abs(value - expected) <= TOL, (sx, sy, angle, max_range, value, expected)


# (seed, shape, density, resolution, walled room)
SCENES = [
    (0, (1, 40), 0.1, 0.1, False),
    (1, (40, 1), 0.1, 0.1, False),
    (2, (3, 3), 0.3, 1.0, False),
    (3, (10, 10), 0.0, 0.1, False),
    (4, (10, 10), 0.2, 0.05, False),
    (5, (25, 40), 0.05, 0.1, False),
    (6, (25, 40), 0.3, 0.25, False),
    (7, (30, 30), 0.6, 0.1, False),
    (8, (120, 120), 0.004, 0.1, False),  # open space: the distance-field march does the work
    (9, (90, 110), 0.002, 0.05, True),  # a big room: long marches ending at the walls
    (10, (60, 60), 0.02, 0.1, True),
    (11, (17, 53), 0.1, 0.3, True),
]


@pytest.mark.parametrize("scene", SCENES, ids=lambda s: f"seed{s[0]}-{s[1][0]}x{s[1][1]}")
def test_cast_matches_the_reference_on_random_scenes(scene):
    seed, shape, density, resolution, room = scene
    rng, blocked, spec = random_scene(seed, shape, density, resolution, room)
    caster = RayCaster(blocked, spec)
    diagonal = math.hypot(spec.width_m, spec.height_m)
    hits = 0
    for _ in range(4):
        sx, sy = random_sensor(rng, blocked, spec)
        angles = rng.uniform(-math.pi, math.pi, 50)
        max_range = float(rng.uniform(0.05, 1.2) * diagonal)
        got = caster.cast(sx, sy, angles, max_range)
        assert got.shape == angles.shape and got.dtype == np.float64
        assert_ranges_agree(got, blocked, spec, sx, sy, angles, max_range)
        hits += int(np.isfinite(got).sum())
    if blocked.any() and density > 0.01:
        assert hits > 0  # the scene exercised hits, not only misses


def off_the_diagonals(angle: float) -> bool:
    """False within 1e-9 rad of a multiple of 45 degrees: from a point like a cell centre such a
    ray passes within rounding of cell corners, where the walk (in cell units) and the reference
    (in metres) may round to different sides; a ray through an exact corner is tested by hand."""
    eighth = angle / (math.pi / 4)
    return abs(eighth - round(eighth)) * math.pi / 4 > 1e-9


@settings(max_examples=60, deadline=None)
@given(
    rows=st.integers(1, 12),
    cols=st.integers(1, 12),
    seed=st.integers(0, 2**32 - 1),
    density=st.floats(0.0, 0.7),
    # off the grid lines: a ray running exactly along a cell edge grazes the cells on both sides,
    # which the reference counts as touching and the walk does not (a measure-zero case)
    fx=st.floats(0.001, 0.999),
    fy=st.floats(0.001, 0.999),
    angles=st.lists(st.floats(-math.pi, math.pi).filter(off_the_diagonals), min_size=1,
                    max_size=16),
)
def test_cast_matches_the_reference_on_generated_grids(rows, cols, seed, density, fx, fy, angles):
    rng = np.random.default_rng(seed)
    blocked = rng.random((rows, cols)) < density
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked[0, 0] = False
        free = np.argwhere(~blocked)
    row, col = free[rng.integers(len(free))]
    spec = GridSpec(rows, cols, 0.1, -0.3, 0.2)
    sx = spec.origin_x + (col + fx) * spec.resolution
    sy = spec.origin_y + (row + fy) * spec.resolution
    angles = np.array(angles)
    got = cast_rays(blocked, spec, sx, sy, angles, 5.0)
    assert_ranges_agree(got, blocked, spec, sx, sy, angles, 5.0)


ROW = GridSpec(rows=1, cols=10, resolution=0.1, origin_x=0.0, origin_y=0.0)


def test_ray_along_a_row_stops_at_the_wall_face():
    blocked = np.zeros(ROW.shape, dtype=bool)
    blocked[0, 7] = True  # its west face is at x = 0.7
    got = cast_rays(blocked, ROW, 0.25, 0.05, np.array([0.0, math.pi]), 5.0)
    assert got[0] == pytest.approx(0.45, abs=TOL)
    assert math.isinf(got[1])  # westward the ray leaves the grid at x = 0 without a hit


def test_ray_through_the_corner_of_a_diagonal_gap_hits():
    # the ray from the centre of (1, 1) at 45 degrees meets the corner (0.2, 0.2) shared by the
    # blocked cells (1, 2) and (2, 1); it must not slip between them
    spec = GridSpec(rows=4, cols=4, resolution=0.1, origin_x=0.0, origin_y=0.0)
    blocked = np.zeros(spec.shape, dtype=bool)
    blocked[1, 2] = blocked[2, 1] = True
    got = cast_rays(blocked, spec, 0.15, 0.15, np.array([math.pi / 4]), 5.0)
    assert got[0] == pytest.approx(0.05 * math.sqrt(2.0), abs=TOL)


def test_ray_through_a_diagonal_wall_after_a_long_march_hits():
    # a 45-degree staircase wall across a big empty grid: every ray from the lower-left side
    # that crosses it hits it (cells (i, 80 - i) touch only at corners)
    spec = GridSpec(rows=100, cols=100, resolution=0.1, origin_x=0.0, origin_y=0.0)
    blocked = np.zeros(spec.shape, dtype=bool)
    for i in range(81):
        blocked[i, 80 - i] = True
    angles = np.linspace(0.05, math.pi / 2 - 0.05, 301)
    got = cast_rays(blocked, spec, 1.0, 1.05, angles, 50.0)
    assert np.isfinite(got).all()
    assert_ranges_agree(got, blocked, spec, 1.0, 1.05, angles, 50.0)


def test_ray_from_inside_a_wall_has_range_zero():
    blocked = np.zeros(ROW.shape, dtype=bool)
    blocked[0, 3] = True
    got = cast_rays(blocked, ROW, 0.33, 0.05, np.array([0.0, 1.0, math.pi]), 5.0)
    np.testing.assert_array_equal(got, [0.0, 0.0, 0.0])


def test_ray_leaving_the_grid_or_beyond_max_range_is_inf():
    spec = GridSpec(rows=3, cols=3, resolution=1.0, origin_x=0.0, origin_y=0.0)
    blocked = np.zeros(spec.shape, dtype=bool)
    blocked[:, 2] = True  # a wall along the east column, its face at x = 2
    angles = np.array([0.0, math.pi, math.pi / 2, -math.pi / 2])
    got = cast_rays(blocked, spec, 0.5, 1.5, angles, 10.0)
    assert got[0] == pytest.approx(1.5, abs=TOL)
    assert np.isinf(got[1:]).all()
    # the same wall beyond max_range is no hit; exactly at max_range it is
    assert np.isinf(cast_rays(blocked, spec, 0.5, 1.5, angles[:1], 1.4))[0]
    assert cast_rays(blocked, spec, 0.5, 1.5, angles[:1], 1.5)[0] == pytest.approx(1.5)


def test_ray_starting_off_the_grid_is_inf():
    spec = GridSpec(rows=3, cols=3, resolution=1.0, origin_x=0.0, origin_y=0.0)
    blocked = np.ones(spec.shape, dtype=bool)
    assert np.isinf(cast_rays(blocked, spec, -0.5, 1.5, np.array([0.0]), 10.0)).all()


def test_ray_on_a_grid_with_nothing_blocked_is_inf():
    spec = GridSpec(rows=50, cols=50, resolution=0.1, origin_x=0.0, origin_y=0.0)
    blocked = np.zeros(spec.shape, dtype=bool)
    assert np.isinf(cast_rays(blocked, spec, 2.5, 2.5, np.linspace(-3, 3, 40), 100.0)).all()
    clear = clearance_cells(blocked)
    assert clear.dtype == np.float32 and np.isfinite(clear).all() and clear.min() >= 50


def test_one_caster_reused_from_many_poses_matches_the_reference():
    """The caster's distance field is built once and reused; every later cast, from other poses
    and with other ranges, must still agree with the slow twin (not with itself)."""
    rng, blocked, spec = random_scene(42, (30, 30), 0.1, 0.1)
    caster = RayCaster(blocked, spec)
    for max_range in (0.7, 3.0, 50.0):
        for _ in range(5):
            sx, sy = random_sensor(rng, blocked, spec)
            angles = rng.uniform(-math.pi, math.pi, 40)
            assert_ranges_agree(caster.cast(sx, sy, angles, max_range), blocked, spec, sx, sy,
                                angles, max_range)


def test_beam_angles_span_the_field_of_view_evenly():
    angles = beam_angles(720, math.pi)
    assert angles.shape == (720,)
    assert angles[0] == pytest.approx(-math.pi / 2) and angles[-1] == pytest.approx(math.pi / 2)
    np.testing.assert_allclose(np.diff(angles), math.pi / 719)
    np.testing.assert_array_equal(beam_angles(1, math.pi), [0.0])
    np.testing.assert_allclose(beam_angles(3, 2.0), [-1.0, 0.0, 1.0])


@pytest.mark.parametrize("seed", range(20))
def test_compiled_disc_ranges_equal_the_numpy_cast_bit_for_bit(seed):
    # the lidar folds teammates' discs into its ranges with the compiled kernel: exactly the
    # floats of cast_discs (including discs that hold the origin, grazing and missed beams)
    rng = np.random.default_rng(seed)
    sx, sy = rng.uniform(-3.0, 3.0, 2)
    angles = np.sort(rng.uniform(-math.pi, math.pi, int(rng.integers(1, 800))))
    k = int(rng.integers(0, 6))
    discs = np.column_stack([rng.uniform(-4.0, 4.0, k), rng.uniform(-4.0, 4.0, k), rng.uniform(0.05, 1.0, k)])
    if k and seed % 3 == 0:
        discs[0, :2] = (sx, sy)  # a disc around the sensor is not seen
    ranges = rng.uniform(0.1, 8.0, len(angles))
    ranges[rng.random(len(angles)) < 0.2] = np.inf
    expected = np.minimum(ranges, cast_discs(sx, sy, angles, discs))
    got = ranges.copy()
    min_disc_ranges(got, np.cos(angles), np.sin(angles), sx, sy, np.ascontiguousarray(discs))
    np.testing.assert_array_equal(got, expected)
