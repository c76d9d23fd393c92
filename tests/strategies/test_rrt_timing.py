"""rrt_exploration's start-up, compute time and costmap cut-off, on hand-made cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, Pose
from mrexplore.strategies.base import GoalStatus, Observation, TeamInfo
from mrexplore.strategies.rrt.assign import information_gain
from mrexplore.strategies.rrt.filter import (
    FOOTPRINT,
    FrontierFilter,
    costmap_margin,
    padded_inscribed_radius,
)
from mrexplore.strategies.rrt.strategy import RRTExploration, RRTParams
from mrexplore.strategies.rrt.timing import ComputeTime, FilterClock

SPEC = GridSpec(rows=60, cols=80, resolution=0.1, origin_x=-2.0, origin_y=-3.0)
STARTS = (Pose(0.0, 0.0, 0.0), Pose(0.0, -1.0, 0.0), Pose(0.0, 1.0, 0.0))
COST = ComputeTime(meanshift_s_per_point=1.05e-3, filter_s_per_centroid=0.18e-3,
                   assign_s_base=2e-3, assign_s_per_centroid=0.55e-3, gain_s_per_cell=1e-6,
                   period=0.01, info_radius=1.0)


def room() -> np.ndarray:
    """8 m x 6 m: a walled, known strip on the left, unknown to the right."""
    grid = np.full(SPEC.shape, UNKNOWN, dtype=np.int8)
    grid[5:55, 5:30] = FREE
    grid[5, 5:30] = grid[54, 5:30] = OCCUPIED
    grid[5:55, 5] = OCCUPIED
    grid.flags.writeable = False
    return grid


def drive(params: RRTParams, seed: int = 1, steps: int = 200):
    """Decide every 0.1 s on a fixed room; (time, goals) of every step that sent goals."""
    strategy = RRTExploration(params)
    team = TeamInfo(3, STARTS, SPEC.resolution, robot_radius=0.18, sensor_range=10.0, goal_tolerance=0.5)
    strategy.reset(team, np.random.default_rng(seed))
    grid = room()
    sent = []
    for step in range(steps):
        obs = Observation(time=round(0.1 * step, 10), merged=grid, robot_maps=(grid,) * 3,
                          poses=STARTS, goals=(None,) * 3, statuses=(GoalStatus.NONE,) * 3,
                          spec=SPEC, map_stamp=0)
        goals = strategy.decide(obs)
        if goals:
            sent.append((obs.time, sorted((i, (g.x, g.y)) for i, g in goals.items() if g)))
    return strategy, sent


# --------------------------------------------------------------------------------------------
# start-up


def test_no_goal_and_no_tree_before_the_clicks():
    strategy, sent = drive(RRTParams(clicked_point_delay=5.0, clicked_point_spread=0.0), steps=120)
    assert strategy.start_time == 5.0
    assert sent, "the pipeline never sent a goal"
    assert sent[0][0] >= 5.0
    # the first goals: every robot at its own position, then one robot per 0.5 s at least
    assert [i for i, _ in sent[0][1]] == [0, 1, 2]
    times = [t for t, _ in sent]
    assert all(b - a >= 0.5 - 1e-9 for a, b in zip(times, times[1:], strict=False))


def test_start_delay_is_drawn_per_run_within_its_spread():
    starts = []
    for seed in range(20):
        strategy, _ = drive(RRTParams(clicked_point_delay=9.0, clicked_point_spread=3.0), seed,
                            steps=0)
        starts.append(strategy.start_time)
    assert all(6.0 <= s <= 12.0 for s in starts)
    assert len(set(starts)) == len(starts)


def test_same_seed_same_start_losses_and_goals():
    params = RRTParams(clicked_point_delay=2.0, clicked_point_spread=1.0)
    a, sent_a = drive(params, seed=4, steps=100)
    b, sent_b = drive(params, seed=4, steps=100)
    c, _ = drive(params, seed=5, steps=100)
    assert sent_a == sent_b
    assert a.start_time == b.start_time != c.start_time
    assert a.filter_clock is not None and b.filter_clock is not None
    assert (a.filter_clock.arrived, a.filter_clock.lost) == (b.filter_clock.arrived,
                                                            b.filter_clock.lost)
    assert a.filter_clock.cycles == b.filter_clock.cycles


# --------------------------------------------------------------------------------------------
# compute time and the filter's lost points


def test_compute_time_grows_with_the_work():
    assert COST.meanshift_s(100) == pytest.approx(0.105)
    assert COST.meanshift_s(400) == pytest.approx(4 * COST.meanshift_s(100))
    assert COST.meanshift_s(1) == 0.0  # one point is its own centroid, no MeanShift
    assert COST.checks_s(10, 0.1) == pytest.approx(1.8e-3)
    # with the float32 resolution the 0.5 m window is 19^2 = 361 cells at 0.05 m instead of
    # 9^2 = 81 at 0.1 m: +280 us per centre
    assert COST.checks_s(10, 0.05) == pytest.approx(10 * (0.18e-3 + 280e-6))
    assert COST.assign_s(0, 0.1) == pytest.approx(2e-3)
    assert COST.assign_s(40, 0.1) == pytest.approx(2e-3 + 40 * 0.55e-3)


def test_points_arriving_during_meanshift_are_lost_and_later_ones_survive():
    # the first cycle starts at the first arrival (t = 1.0) with the 10 points then present:
    # MeanShift takes 10.5 ms, the checks about 2 ms, so the cycle ends near 1.0125
    spec = GridSpec(rows=40, cols=40, resolution=0.1, origin_x=0.0, origin_y=0.0)
    grid = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    filt = FrontierFilter(1, info_radius=1.0, margin=0.2)
    clock = FilterClock(filt, COST)
    first = np.column_stack([np.arange(10) * 0.35 + 0.2, np.full(10, 1.0)])  # 10 apart
    clock.add(first, np.full(10, 1.0))
    during = np.array([[3.0, 3.0], [3.5, 3.0]])
    after = np.array([[1.0, 3.0]])
    clock.add(during, np.array([1.002, 1.010]))  # inside [1.0, 1.0105)
    clock.add(after, np.array([1.0110]))  # after MeanShift, before the next start
    clock.advance(1.05, grid, [grid], spec)
    start, end, publish, n = clock.cycles[0]
    assert (start, n) == (1.0, 10)
    assert end == pytest.approx(1.0105)
    assert clock.lost == 2
    second = clock.cycles[1]
    assert second[0] == pytest.approx(max(1.01, publish))
    assert second[3] == 11  # 10 stored centres + the point that came after MeanShift
    stored = {tuple(np.round(p, 6)) for p in filt.store}
    assert (1.0, 3.0) in stored
    assert not {(3.0, 3.0), (3.5, 3.0)} & stored


def test_a_cycle_waits_until_its_meanshift_has_ended():
    filt = FrontierFilter(1, info_radius=1.0, margin=0.2)
    clock = FilterClock(filt, COST)
    points = np.column_stack([np.arange(100) * 0.35, np.zeros(100)])
    grid = np.full(SPEC.shape, UNKNOWN, dtype=np.int8)
    clock.add(points, np.zeros(100))
    clock.advance(0.1, grid, [grid], SPEC)  # MeanShift of 100 points ends at 0.105
    assert clock.cycles == [] and clock.latest(0.1) is None
    clock.advance(0.2, grid, [grid], SPEC)
    assert len(clock.cycles) == 1
    assert clock.cycles[0][1] == pytest.approx(0.105)
    assert clock.latest(0.105) is None  # published only after the checks
    assert clock.latest(0.2) is not None


def test_switch_off_gives_one_lossless_cycle_per_step():
    strategy, sent = drive(RRTParams(compute_time=False, clicked_point_delay=0.0,
                                     clicked_point_spread=0.0), steps=30)
    assert strategy.filter_clock is None
    assert sent and sent[0][0] == 0.0
    assert strategy.filter is not None and strategy.filter.clusterings > 0


# --------------------------------------------------------------------------------------------
# the costmap cut-off


def test_inscribed_radius_of_the_padded_octagon():
    assert padded_inscribed_radius(FOOTPRINT, 0.0) == pytest.approx(0.1661, abs=1e-4)
    assert padded_inscribed_radius(FOOTPRINT, 0.01) == pytest.approx(0.1772, abs=1e-4)
    margin = costmap_margin(70, padded_inscribed_radius(FOOTPRINT, 0.01))
    assert margin == pytest.approx(0.1772 + math.log(252 / 183) / 10, abs=1e-4)
    assert margin == pytest.approx(0.2092, abs=1e-4)


def test_cut_off_on_a_hand_made_costmap():
    # a wall in column 10; centres 0.2 m from its cell centre are dropped, 0.3 m kept, and a
    # cell at (2, 1) offsets (0.2236 m) is kept: the 0.2092 m cut-off lies between
    spec = GridSpec(rows=30, cols=30, resolution=0.1, origin_x=0.0, origin_y=0.0)
    merged = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    own = np.full(spec.shape, FREE, dtype=np.int8)
    own[15, 10] = OCCUPIED
    strategy, _ = drive(RRTParams(clicked_point_spread=0.0), steps=0)
    assert strategy.filter is not None
    assert strategy.filter.margin == pytest.approx(0.2092, abs=1e-4)
    centres = np.array([[1.25, 1.55], [1.35, 1.55], [1.25, 1.65]])  # (15,12) (15,13) (16,12)
    valid = strategy.filter.valid(centres, merged, [own], spec)
    assert valid.tolist() == [False, True, True]


# --------------------------------------------------------------------------------------------
# Python 2 integer division in functions.py


def py2_information_gain(grid: np.ndarray, spec: GridSpec, point, r: float) -> float:
    """functions.py's informationGain as Python 2 ran it: flat indices, ``/`` on ints floors.

    The resolution is the float32 that ROS publishes.
    """
    data = grid.ravel()  # row-major, row 0 at origin_y, like OccupancyGrid.data
    width = spec.cols
    res = float(np.float32(spec.resolution))
    index = int(math.floor((point[1] - spec.origin_y) / res) * width
                + math.floor((point[0] - spec.origin_x) / res))
    r_region = int(r / res)
    init_index = index - r_region * (width + 1)
    gain = 0
    for n in range(2 * r_region + 1):
        start = n * width + init_index
        end = start + 2 * r_region
        limit = ((start // width) + 2) * width
        for i in range(start, end + 1):
            if 0 <= i < limit and i < len(data) and data[i] == -1:
                x = spec.origin_x + (i - (i // width) * width) * res
                y = spec.origin_y + (i // width) * res
                if math.hypot(point[0] - x, point[1] - y) <= r:
                    gain += 1
    return gain * res**2


@pytest.mark.parametrize("seed", range(4))
def test_information_gain_follows_python_2(seed):
    rng = np.random.default_rng(seed)
    spec = GridSpec(rows=25, cols=31, resolution=0.1, origin_x=-1.3, origin_y=0.4)
    grid = rng.choice(np.array([UNKNOWN, FREE, OCCUPIED], dtype=np.int8), size=spec.shape)
    # inside, and near every edge, where the flat window wraps into the neighbouring rows
    points = np.column_stack([rng.uniform(-1.3, 1.8, 40), rng.uniform(0.4, 2.9, 40)])
    for radius in (0.5, 1.0):
        ours = information_gain(grid, spec, points, radius)
        twin = [py2_information_gain(grid, spec, p, radius) for p in points]
        np.testing.assert_allclose(ours, twin, atol=1e-9)
