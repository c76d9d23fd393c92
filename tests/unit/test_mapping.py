"""mapping: the compiled scan integration against its slow twin, the published map, RobotMap, and
the property that a noise-free scan never marks a true wall free."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from reference import integrate_reference

from mrexplore import _kernels
from mrexplore.config import MappingConfig
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec
from mrexplore.robot.mapping import RobotMap, gmapping_readings, integrate_scan, threshold_map
from mrexplore.sim.raycast import RayCaster, cast_rays

CONFIG = MappingConfig()


def random_start(rng, shape, clamp):
    """Log-odds with about half the cells never observed (nan), the rest within the clamp."""
    values = rng.uniform(-clamp, clamp, shape)
    return np.where(rng.random(shape) < 0.5, np.nan, values).astype(np.float32)


def random_ranges(rng, n, scale, used_range):
    """Ranges [m] mixing short, long, beyond-used-range, exactly-used-range, inf and nan."""
    ranges = rng.uniform(0.0, 1.5, n) * scale
    kind = rng.random(n)
    ranges[kind < 0.1] = np.inf
    ranges[(kind >= 0.1) & (kind < 0.15)] = np.nan
    ranges[(kind >= 0.15) & (kind < 0.2)] = used_range * rng.uniform(1.0001, 2.0)
    ranges[(kind >= 0.2) & (kind < 0.22)] = used_range
    return ranges


# (seed, shape, resolution, hit_extension, l_clamp)
SCENES = [
    (0, (1, 30), 0.1, 0.02, 20.0),
    (1, (30, 1), 0.1, 0.0, 20.0),
    (2, (3, 3), 1.0, 0.3, 20.0),
    (3, (12, 12), 0.05, 0.02, 1.0),  # a low clamp: the clamp is hit often
    (4, (20, 25), 0.1, 0.0, 0.5),
    (5, (20, 25), 0.25, 0.02, 20.0),
    (6, (16, 9), 0.1, 0.1, 20.0),
    (7, (24, 24), 0.1, 0.02, 2.0),
]


@pytest.mark.parametrize("scene", SCENES, ids=lambda s: f"seed{s[0]}-{s[1][0]}x{s[1][1]}")
def test_integrate_scan_matches_the_reference_on_random_scans(scene):
    seed, shape, resolution, extension, clamp = scene
    rng = np.random.default_rng(seed)
    spec = GridSpec(shape[0], shape[1], resolution, rng.uniform(-5, 5), rng.uniform(-5, 5))
    size = max(shape) * resolution
    # even scenes: maxRange = maxUrange; odd: readings between 0.6 and 0.9 of the size are cut
    max_range = 0.8 * size if seed % 2 == 0 else 0.9 * size
    config = MappingConfig(max_range=max_range, used_range=0.8 * size if seed % 2 == 0
                           else 0.6 * size, hit_extension=extension, l_clamp=clamp)
    sensor_max = (math.inf, 0.7 * size)[seed % 2]  # no returns count as this
    start = random_start(rng, shape, clamp)
    fast, slow = start.copy(), start.copy()
    for _ in range(4):
        # the sensor anywhere on the grid; beams may end inside, beyond the edge, or be skipped
        sx = spec.origin_x + rng.random() * spec.width_m
        sy = spec.origin_y + rng.random() * spec.height_m
        angles = rng.uniform(-math.pi, math.pi, 60)
        ranges = random_ranges(rng, 60, size, config.used_range)
        length = integrate_scan(fast, spec, sx, sy, angles, ranges, config, sensor_max)
        integrate_reference(slow, spec, sx, sy, angles, ranges, config, sensor_max)
        # the compiled pass returns gmapping_readings' lengths, float for float
        np.testing.assert_array_equal(length, gmapping_readings(ranges, config, sensor_max)[0])
        assert fast.dtype == np.float32
        np.testing.assert_array_equal(fast, slow)
    assert not np.array_equal(fast, start, equal_nan=True)  # the scans did change the map


@pytest.mark.parametrize("seed", range(6))
def test_integrate_scan_matches_the_reference_on_cast_scans(seed):
    # real scans: ranges from the ray caster on a random walled grid
    rng = np.random.default_rng(100 + seed)
    spec = GridSpec(20, 30, 0.1, rng.uniform(-3, 3), rng.uniform(-3, 3))
    blocked = rng.random(spec.shape) < 0.08
    blocked[0, :] = blocked[-1, :] = blocked[:, 0] = blocked[:, -1] = True
    caster = RayCaster(blocked, spec)
    config = dataclasses.replace(CONFIG, hit_extension=(0.0, 0.02)[seed % 2])
    fast = np.full(spec.shape, np.nan, dtype=np.float32)
    slow = fast.copy()
    free = np.argwhere(~blocked)
    for _ in range(3):
        row, col = free[rng.integers(len(free))]
        sx = spec.origin_x + (col + rng.random()) * spec.resolution
        sy = spec.origin_y + (row + rng.random()) * spec.resolution
        angles = rng.uniform(-math.pi, math.pi, 90)
        ranges = caster.cast(sx, sy, angles, config.used_range)
        ranges += rng.normal(0.0, 0.01, ranges.shape)  # lidar noise
        integrate_scan(fast, spec, sx, sy, angles, ranges, config)
        integrate_reference(slow, spec, sx, sy, angles, ranges, config)
    np.testing.assert_array_equal(fast, slow)


ROW = GridSpec(rows=1, cols=6, resolution=0.1, origin_x=0.0, origin_y=0.0)


def test_a_beam_along_a_row_marks_misses_then_one_hit():
    logodds = np.full(ROW.shape, np.nan, dtype=np.float32)
    # from x = 0.05 a return at 0.35 m ends at x = 0.42 (0.02 m extension): cell 4
    integrate_scan(logodds, ROW, 0.05, 0.05, np.array([0.0]), np.array([0.35]), CONFIG)
    expected = np.array([[-0.4, -0.4, -0.4, -0.4, 1.2, np.nan]], dtype=np.float32)
    np.testing.assert_array_equal(logodds, expected)
    assert threshold_map(logodds).tolist() == [[FREE] * 4 + [OCCUPIED, UNKNOWN]]


@pytest.mark.parametrize("measured", [0.335, 0.35, 0.365])
def test_range_noise_within_the_extension_puts_the_hit_in_the_wall_cell(measured):
    # the wall cell 4 begins 0.35 m from the sensor; with a 0.02 m extension a return up to
    # 0.015 m short or long still hits cell 4 and leaves cell 3 free
    logodds = np.full(ROW.shape, np.nan, dtype=np.float32)
    integrate_scan(logodds, ROW, 0.05, 0.05, np.array([0.0]), np.array([measured]), CONFIG)
    assert threshold_map(logodds).tolist() == [[FREE] * 4 + [OCCUPIED, UNKNOWN]]


def test_without_extension_a_short_return_hits_the_cell_before_the_wall():
    # gmapping's rule (hit_extension = 0): the end point's cell takes the hit
    config = dataclasses.replace(CONFIG, hit_extension=0.0)
    logodds = np.full(ROW.shape, np.nan, dtype=np.float32)
    integrate_scan(logodds, ROW, 0.05, 0.05, np.array([0.0]), np.array([0.34]), config)
    assert threshold_map(logodds).tolist() == [[FREE] * 3 + [OCCUPIED, UNKNOWN, UNKNOWN]]


def test_gmapping_skips_readings_beyond_max_range_and_no_returns_beyond_it():
    logodds = np.full(ROW.shape, np.nan, dtype=np.float32)
    config = dataclasses.replace(CONFIG, max_range=0.3, used_range=0.3)
    ranges = np.array([np.inf, np.nan, 0.30001, 5.0, 0.0])
    integrate_scan(logodds, ROW, 0.05, 0.05, np.zeros(5), ranges, config, sensor_max=0.5)
    assert np.isnan(logodds).all()


def test_gmapping_cuts_readings_beyond_used_range_to_free_cells_only():
    """maxUrange 0.3 < reading <= maxRange 0.5: the cells up to 0.3 m are free, no hit; a reading
    exactly at maxUrange is cut too (gmapping hits only when d < maxUrange)."""
    config = dataclasses.replace(CONFIG, max_range=0.5, used_range=0.3)
    for reading in (0.3, 0.45, np.inf):
        logodds = np.full(ROW.shape, np.nan, dtype=np.float32)
        integrate_scan(logodds, ROW, 0.05, 0.05, np.zeros(1), np.array([reading]), config,
                       sensor_max=0.5)
        # the beam from x = 0.05 ends at 0.35 m, in cell 3: cells 0-2 free, cell 3 untouched
        assert (logodds[0, :3] == np.float32(-0.4)).all(), reading
        assert np.isnan(logodds[0, 3:]).all(), reading
    logodds = np.full(ROW.shape, np.nan, dtype=np.float32)
    integrate_scan(logodds, ROW, 0.05, 0.05, np.zeros(1), np.array([0.2]), config)
    assert logodds[0, 2] == np.float32(1.2)  # short of maxUrange: a hit (end point at 0.25 m)


def test_a_short_sensor_in_an_open_room_frees_space_with_gmapping_ranges():
    """A 3.5 m laser in the middle of a 12 m room sees no wall. With maxRange 3.5 and maxUrange
    3.0 (how short-range set-ups configure gmapping) the room fills with free cells out to 3 m
    and nothing is marked occupied; with the seed's 50 m the no-return readings (reported at
    3.5 m, as Gazebo does) become hits: a ring of phantom walls."""
    spec = GridSpec(rows=120, cols=120, resolution=0.1, origin_x=-6.0, origin_y=-6.0)
    angles = np.linspace(-math.pi, math.pi, 720, endpoint=False)
    ranges = np.full(720, np.inf)  # nothing within reach
    short = dataclasses.replace(CONFIG, max_range=3.5, used_range=3.0)
    logodds = np.full(spec.shape, np.nan, dtype=np.float32)
    integrate_scan(logodds, spec, 0.0, 0.0, angles, ranges, short, sensor_max=3.5)
    published = threshold_map(logodds)
    free_m2 = np.count_nonzero(published == FREE) * 0.01
    assert free_m2 == pytest.approx(math.pi * 3.0**2, rel=0.08)
    assert not (published == OCCUPIED).any()
    seed = dataclasses.replace(CONFIG, max_range=50.0, used_range=50.0)
    logodds = np.full(spec.shape, np.nan, dtype=np.float32)
    integrate_scan(logodds, spec, 0.0, 0.0, angles, ranges, seed, sensor_max=3.5)
    ring = np.argwhere(threshold_map(logodds) == OCCUPIED)
    radius = np.hypot(*spec.point_of(ring[:, 0], ring[:, 1]))
    assert len(ring) > 100 and np.all(np.abs(radius - 3.5) < 0.15)


def test_a_beam_leaving_the_grid_marks_misses_only():
    logodds = np.full(ROW.shape, np.nan, dtype=np.float32)
    integrate_scan(logodds, ROW, 0.15, 0.05, np.array([0.0]), np.array([4.0]), CONFIG)
    expected = np.array([[np.nan, -0.4, -0.4, -0.4, -0.4, -0.4]], dtype=np.float32)
    np.testing.assert_array_equal(logodds, expected)


def test_repeated_scans_saturate_at_the_clamp():
    config = dataclasses.replace(CONFIG, l_clamp=2.0)
    logodds = np.full(ROW.shape, np.nan, dtype=np.float32)
    for _ in range(20):
        integrate_scan(logodds, ROW, 0.05, 0.05, np.array([0.0]), np.array([0.35]), config)
    np.testing.assert_array_equal(logodds[0, :5], [-2.0, -2.0, -2.0, -2.0, 2.0])


def test_noise_free_corner_graze_keeps_the_wall_occupied():
    # The beam from the centre of (0, 0) meets the wall cell (0, 1) at (0.1, 0.099), 1 mm below
    # its north-west corner, so it crosses that cell for only ~1.4 mm. The wall cell must end up
    # occupied and the free cell (1, 1) behind the corner must not. With hit_extension = 0.02 the
    # end point lands in (1, 1): the wall gets -l_miss (published free), (1, 1) gets +l_hit.
    spec = GridSpec(rows=3, cols=3, resolution=0.1, origin_x=0.0, origin_y=0.0)
    blocked = np.zeros(spec.shape, dtype=bool)
    blocked[0, 1] = True
    angles = np.array([math.atan2(0.049, 0.05)])
    ranges = cast_rays(blocked, spec, 0.05, 0.05, angles, CONFIG.used_range)
    assert ranges[0] == pytest.approx(math.hypot(0.05, 0.049), abs=1e-9)
    logodds = np.full(spec.shape, np.nan, dtype=np.float32)
    integrate_scan(logodds, spec, 0.05, 0.05, angles, ranges, CONFIG)
    published = threshold_map(logodds)
    assert published[0, 1] == OCCUPIED
    assert published[1, 1] != OCCUPIED


@st.composite
def scenes(draw):
    """A small random truth grid and a sensor point strictly inside one of its free cells."""
    rows = draw(st.integers(2, 10))
    cols = draw(st.integers(2, 10))
    blocked = draw(hnp.arrays(bool, (rows, cols)))
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked[rows // 2, cols // 2] = False
        free = np.argwhere(~blocked)
    row, col = free[draw(st.integers(0, len(free) - 1))]
    fx = draw(st.floats(0.001, 0.999))
    fy = draw(st.floats(0.001, 0.999))
    spec = GridSpec(rows, cols, 0.1, -0.4, 0.3)
    sx = spec.origin_x + (col + fx) * spec.resolution
    sy = spec.origin_y + (row + fy) * spec.resolution
    angles = np.array(draw(st.lists(st.floats(-math.pi, math.pi), min_size=1, max_size=40)))
    return blocked, spec, sx, sy, angles


@pytest.mark.parametrize("extension", [0.0, 0.02])
@settings(max_examples=100, deadline=None)
@given(scene=scenes())
def test_a_noise_free_scan_never_marks_a_true_wall_free(extension, scene):
    blocked, spec, sx, sy, angles = scene
    config = dataclasses.replace(CONFIG, hit_extension=extension)
    ranges = RayCaster(blocked, spec).cast(sx, sy, angles, config.used_range)
    logodds = np.full(spec.shape, np.nan, dtype=np.float32)
    integrate_scan(logodds, spec, sx, sy, angles, ranges, config)
    walls_marked_free = blocked & (logodds <= 0)
    assert not walls_marked_free.any(), np.argwhere(walls_marked_free)


def test_threshold_map():
    logodds = np.array([[np.nan, -1.0, 0.0, 1e-6, 20.0]], dtype=np.float32)
    published = threshold_map(logodds)
    assert published.dtype == np.int8
    # log-odds 0 (an even count of evidence) is free: occupied needs > 0
    assert published.tolist() == [[UNKNOWN, FREE, FREE, OCCUPIED, OCCUPIED]]


def test_robot_map_starts_unknown_and_publishes_read_only_snapshots():
    robot_map = RobotMap.empty(ROW)
    assert robot_map.logodds.dtype == np.float32 and np.isnan(robot_map.logodds).all()
    assert (robot_map.published == UNKNOWN).all()
    robot_map.integrate(0.05, 0.05, np.array([0.0]), np.array([0.35]), CONFIG)
    # integrating does not publish: the snapshot is refreshed only by publish()
    assert (robot_map.published == UNKNOWN).all()
    first = robot_map.publish()
    assert first is robot_map.published
    assert first.tolist() == [[FREE] * 4 + [OCCUPIED, UNKNOWN]]
    assert not first.flags.writeable
    with pytest.raises(ValueError):
        first[0, 0] = OCCUPIED
    robot_map.integrate(0.05, 0.05, np.array([0.0]), np.array([0.45]), CONFIG)
    second = robot_map.publish()
    assert second is not first
    assert first[0, 5] == UNKNOWN and second[0, 5] == OCCUPIED


@pytest.mark.parametrize("seed", range(6))
def test_compiled_threshold_equals_the_numpy_rule_on_any_window(seed):
    # publish thresholds only the cells its extent shares with the canvas, through a strided
    # window: the same values as the whole-grid numpy rule, pasted
    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(1, 50)), int(rng.integers(1, 50)))
    logodds = rng.normal(0.0, 1.0, shape).astype(np.float32)
    logodds[rng.random(logodds.shape) < 0.3] = np.nan
    logodds[rng.random(logodds.shape) < 0.1] = 0.0
    expected = np.where(logodds > 0.0, OCCUPIED, FREE).astype(np.int8)
    expected[np.isnan(logodds)] = UNKNOWN
    np.testing.assert_array_equal(threshold_map(logodds), expected)
    r0, c0 = int(rng.integers(0, logodds.shape[0])), int(rng.integers(0, logodds.shape[1]))
    window = np.full((shape[0] + 3, shape[1] + 5), 7, dtype=np.int8)
    inner = window[2:2 + shape[0] - r0, 1:1 + shape[1] - c0]
    _kernels.threshold_into(logodds[r0:, c0:], inner)
    np.testing.assert_array_equal(inner, expected[r0:, c0:])
    assert (window[:2] == 7).all() and (window[:, :1] == 7).all()


@pytest.mark.parametrize("seed", range(6))
def test_end_box_is_the_numpy_box_of_the_end_points(seed):
    """The grown extent's box of end points (compiled) against the numpy expression it replaced."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 400))
    angles = rng.uniform(-4.0, 4.0, n)
    length = rng.uniform(0.0, 30.0, n)
    length[rng.random(n) < 0.3] = np.inf
    length[rng.random(n) < 0.05] = np.nan
    sx, sy = rng.uniform(-50, 50, 2)
    used = np.isfinite(length)
    xs = np.append(sx + length[used] * np.cos(angles[used]), sx)
    ys = np.append(sy + length[used] * np.sin(angles[used]), sy)
    box = _kernels.end_box(float(sx), float(sy), length, np.cos(angles), np.sin(angles))
    assert box == (xs.min(), ys.min(), xs.max(), ys.max())


def test_robot_map_grows_the_same_with_the_directions_given_or_not():
    rng = np.random.default_rng(3)
    spec = GridSpec(200, 200, 0.05, -5.0, -5.0)
    config = MappingConfig(max_range=6.0, used_range=4.0, extent="gmapping")
    given, computed = (RobotMap.empty(spec, (0.0, 0.0), config) for _ in range(2))
    for _ in range(5):
        sx, sy = rng.uniform(-2, 2, 2)
        angles = rng.uniform(-math.pi, math.pi, 90)
        ranges = random_ranges(rng, 90, 5.0, config.used_range)
        given.integrate(sx, sy, angles, ranges, config, 5.5, (np.cos(angles), np.sin(angles)))
        computed.integrate(sx, sy, angles, ranges, config, 5.5)
        assert given.extent == computed.extent
        np.testing.assert_array_equal(given.logodds, computed.logodds)
    assert given.extent != given.anchor  # the scans did grow it
