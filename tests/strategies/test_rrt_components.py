"""The pieces of the rrt strategy on hand-made grids, with values worked out by hand."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import ndimage

from mrexplore import _rrt
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, Point, Pose
from mrexplore.params import ParameterError
from mrexplore.strategies.base import GoalStatus, Observation, TeamInfo
from mrexplore.strategies.rrt.assign import (
    Assigner,
    discount,
    information_gain,
    revenues,
    window_half_width,
)
from mrexplore.strategies.rrt.filter import (
    FrontierFilter,
    costmap_margin,
    disc_offsets,
    mean_shift,
    near_obstacle,
)
from mrexplore.strategies.rrt.strategy import RRTExploration, RRTParams
from mrexplore.strategies.rrt.tree import (
    FREE as EDGE_FREE,
)
from mrexplore.strategies.rrt.tree import (
    FRONTIER,
    OBSTACLE,
    RRTDetector,
    edge_check,
    steer,
)

# --------------------------------------------------------------------------------------------
# helpers


def strip_spec() -> GridSpec:
    """1 m x 1 m at 0.1 m, origin (0, 0): column c covers x in [0.1 c, 0.1 (c + 1))."""
    return GridSpec(rows=10, cols=10, resolution=0.1, origin_x=0.0, origin_y=0.0)


def unknown_square() -> tuple[np.ndarray, GridSpec]:
    """4 m x 4 m of unknown cells at 0.1 m, origin (-2, -2), so (0, 0) is a cell corner."""
    spec = GridSpec(rows=40, cols=40, resolution=0.1, origin_x=-2.0, origin_y=-2.0)
    return np.full(spec.shape, UNKNOWN, dtype=np.int8), spec


def observation(t, grid, spec, poses, statuses, robot_maps=None) -> Observation:
    n = len(poses)
    return Observation(
        time=t, merged=grid, robot_maps=tuple(robot_maps or [grid] * n),
        poses=tuple(Pose(x, y, 0.0) for x, y in poses), goals=(None,) * n,
        statuses=tuple(statuses), spec=spec, map_stamp=0)


# --------------------------------------------------------------------------------------------
# steer and the edge check (ObstacleFree)


def test_steer_keeps_a_close_sample_and_cuts_a_far_one():
    assert np.array_equal(steer((0.0, 0.0), (0.3, 0.4), 1.0), [0.3, 0.4])  # |b - a| = 0.5
    # |b - a| = 5 along (3, 4) / 5: a step of 1 m lands on (0.6, 0.8)
    np.testing.assert_allclose(steer((0.0, 0.0), (3.0, 4.0), 1.0), [0.6, 0.8], atol=1e-15)
    np.testing.assert_allclose(steer((1.0, 1.0), (1.0, -9.0), 2.0), [1.0, -1.0], atol=1e-15)


def test_edge_check_obstacle_before_unknown_wins():
    spec = strip_spec()
    grid = np.zeros(spec.shape, dtype=np.int8)
    grid[0, 3] = OCCUPIED  # x in [0.3, 0.4)
    grid[0, 5] = UNKNOWN  # x in [0.5, 0.6)
    code, point = edge_check(grid, spec, (0.05, 0.05), (0.95, 0.05))
    assert code == OBSTACLE
    assert 0.3 <= point[0] < 0.4


def test_edge_check_first_unknown_sample_is_the_frontier_point():
    spec = strip_spec()
    grid = np.zeros(spec.shape, dtype=np.int8)
    grid[0, 3] = UNKNOWN
    grid[0, 5] = OCCUPIED  # behind the unknown cell: never reached
    code, point = edge_check(grid, spec, (0.05, 0.05), (0.95, 0.05))
    assert code == FRONTIER
    # samples every 0.2 * res = 0.02 m from x = 0.05: 0.29 is free, 0.31 is the first unknown one
    assert 0.3 <= point[0] <= 0.3 + 0.2 * spec.resolution
    assert point[0] == pytest.approx(0.31)
    assert point[1] == 0.05


def test_edge_check_does_not_test_its_start_and_a_zero_edge_is_free():
    spec = strip_spec()
    grid = np.zeros(spec.shape, dtype=np.int8)
    grid[0, 1] = UNKNOWN  # x in [0.1, 0.2): the start lies in it
    code, point = edge_check(grid, spec, (0.199, 0.05), (0.5, 0.05))
    assert code == EDGE_FREE  # the first sample, 0.219, is already in column 2
    assert np.array_equal(point, [0.5, 0.05])
    code, point = edge_check(grid, spec, (0.15, 0.05), (0.15, 0.05))
    assert code == EDGE_FREE and np.array_equal(point, [0.15, 0.05])  # nothing sampled


@pytest.mark.parametrize(("oob", "expected"), [(100, OBSTACLE), (-1, FRONTIER)])
def test_edge_check_outside_the_grid_reads_oob_value(oob, expected):
    spec = strip_spec()
    grid = np.zeros(spec.shape, dtype=np.int8)
    code, point = edge_check(grid, spec, (0.85, 0.05), (1.25, 0.05), oob_value=oob)
    assert code == expected
    assert 1.0 <= point[0] <= 1.0 + 0.2 * spec.resolution


def test_compiled_edge_check_matches_the_vectorised_twin():
    rng = np.random.default_rng(7)
    spec = strip_spec()
    for _ in range(300):
        grid = rng.choice(np.array([FREE, FREE, FREE, UNKNOWN, OCCUPIED], dtype=np.int8),
                          size=spec.shape)
        a = rng.uniform(-0.1, 1.1, 2)
        b = a + rng.uniform(-0.7, 0.7, 2)
        oob = int(rng.choice([100, -1]))
        code, point = edge_check(grid, spec, a, b, oob)
        fast = _rrt.edge_check(grid, 0.0, 0.0, 0.1, oob, a[0], a[1], b[0], b[1])
        assert fast == (code, point[0], point[1])


# --------------------------------------------------------------------------------------------
# nearest vertex and the detectors


def test_nearest_vertex_agrees_with_a_linear_scan_and_the_last_tie_wins():
    rng = np.random.default_rng(3)
    for _ in range(50):
        n = int(rng.integers(2, 300))
        vertices = np.round(rng.uniform(0, 5, (n, 2)), 1)  # rounding makes exact ties
        n_static = int(rng.integers(0, n + 1))
        index = _rrt.kd_build(vertices[:n_static], 8) if n_static else (
            np.zeros(1, np.int64), np.zeros((1, 5), np.int64), np.zeros(1))
        for x, y in np.round(rng.uniform(-1, 6, (20, 2)), 1):
            best, dist = _rrt.nearest(vertices, n_static, n, index, x, y)
            d2 = (vertices[:, 0] - x) ** 2 + (vertices[:, 1] - y) ** 2
            # the original: ``if (temp <= min)`` over all vertices, so the last minimum wins
            assert best == np.flatnonzero(d2 == d2.min()).max()
            assert dist == math.sqrt(d2.min())


def test_local_detector_resets_at_the_robot_and_the_global_one_does_not():
    spec = strip_spec()
    grid = np.zeros(spec.shape, dtype=np.int8)
    grid[:, 6:] = UNKNOWN  # x >= 0.6 unknown
    region = spec.bounds
    local = RRTDetector((0.25, 0.5), 1.0, region, np.random.default_rng(1), local=True)
    found = local.run(grid, spec, 200, home=(0.15, 0.15), oob_value=100)
    assert len(found) > 0 and np.all(found[:, 0] >= 0.6)
    assert local.resets == len(found)
    assert np.array_equal(local.vertices[0], [0.15, 0.15])  # the tree restarted at the robot
    glob = RRTDetector((0.25, 0.5), 1.0, region, np.random.default_rng(1), local=False)
    found = glob.run(grid, spec, 200, home=(0.15, 0.15), oob_value=100)
    assert np.array_equal(glob.vertices[0], [0.25, 0.5]) and len(glob.vertices) > 1
    assert np.all(glob.vertices[:, 0] < 0.6)  # vertices only in known free space
    edges = glob.edges()
    assert edges.shape == (len(glob.vertices) - 1, 2, 2)
    lengths = np.hypot(*(edges[:, 1] - edges[:, 0]).T)
    assert np.all(lengths <= 1.0 + 1e-12)  # eta


def test_kd_rebuilds_do_not_change_the_tree():
    spec = strip_spec()
    grid = np.zeros(spec.shape, dtype=np.int8)
    grid[:, 8:] = UNKNOWN
    trees = [RRTDetector((0.5, 0.5), 0.3, spec.bounds, np.random.default_rng(5), local=False,
                         rebuild_every=every) for every in (7, 10**9)]
    for _ in range(40):
        found = [tree.run(grid, spec, 25, (0.5, 0.5), 100) for tree in trees]
        assert np.array_equal(found[0], found[1])
    assert np.array_equal(trees[0].vertices, trees[1].vertices)
    assert np.array_equal(trees[0].parents, trees[1].parents)


# --------------------------------------------------------------------------------------------
# information gain and discount


def test_window_half_width_keeps_the_float32_quirk():
    assert window_half_width(1.0, 0.1, float32_resolution=False) == 10
    assert window_half_width(1.0, 0.1) == 9  # 1 / float32(0.1) = 9.99999985
    assert window_half_width(0.5, 0.1) == 4
    assert window_half_width(1.0, 0.05) == 19


def test_information_gain_of_an_unknown_disc_counted_by_corners():
    grid, spec = unknown_square()
    p = [(0.05, 0.05)]  # a cell centre: corners sit at ((i - 0.5) 0.1, (j - 0.5) 0.1)
    # A cell counts when (2i - 1)^2 + (2j - 1)^2 <= 400 (corner within 1 m). Odd a = 2i - 1 > 0:
    # a = 1, 3, 5 -> 20 odd b each; 7, 9 -> 18; 11, 13 -> 16; 15 -> 14; 17 -> 10; 19 -> 6.
    # Sum 158, times 2 for a < 0: 316 cells = 3.16 m^2 (pi = 3.14).
    assert information_gain(grid, spec, p, 1.0, float32_resolution=False)[0] == pytest.approx(3.16)
    # R = 9 instead of 10 drops i = 10 or j = 10 (a or b = 19): 6 + 6 cells -> 304 = 3.04 m^2.
    assert information_gain(grid, spec, p, 1.0)[0] == pytest.approx(3.04)
    # r = 0.15: only the 4 corners of p's own cell are within reach (0.071 m); the next ones are
    # sqrt(0.15^2 + 0.05^2) = 0.158 m away -> 4 cells = 0.04 m^2.
    assert information_gain(grid, spec, p, 0.15)[0] == pytest.approx(0.04)


def test_information_gain_counts_unknown_only_and_clips_at_the_border():
    grid, spec = unknown_square()
    grid[:, 21:] = FREE  # x >= 0.1 known
    # r = 0.15 around (0.05, 0.05): the 4 cells with a corner in reach are columns 20 and 21 of
    # rows 20 and 21; column 21 is now free -> 2 cells = 0.02 m^2
    assert information_gain(grid, spec, [(0.05, 0.05)], 0.15)[0] == pytest.approx(0.02)
    # Near the border the window is clipped: the same point on a wider all-unknown grid whose
    # extra ring is free gives the same gain.
    grid[:] = UNKNOWN
    wide = GridSpec(rows=60, cols=60, resolution=0.1, origin_x=-3.0, origin_y=-3.0)
    padded = np.full(wide.shape, FREE, dtype=np.int8)
    padded[10:50, 10:50] = UNKNOWN
    near_corner = [(-1.93, -1.72), (1.97, 1.99)]
    np.testing.assert_allclose(information_gain(grid, spec, near_corner, 1.0),
                               information_gain(padded, wide, near_corner, 1.0))
    assert information_gain(grid, spec, near_corner, 1.0)[0] < 3.04 / 2


def test_discount_subtracts_one_per_shared_unknown_cell():
    grid, spec = unknown_square()
    a = (0.05, 0.05)
    centroids = [(0.15, 0.05), (0.05, 0.05), (1.5, 1.5)]
    gains = np.array([0.04, 0.04, 0.04])
    # r = 0.15: the 4 cells around a have corners (0, 0), (0.1, 0), (0, 0.1), (0.1, 0.1).
    # From (0.15, 0.05) the corners (0.1, 0) and (0.1, 0.1) are 0.071 m away (counted), (0, 0)
    # and (0, 0.1) are 0.158 m away -> 2 cells; from a itself all 4; (1.5, 1.5) shares none.
    out = discount(grid, spec, a, centroids, gains, 0.15, unit="cell")
    np.testing.assert_allclose(out, [0.04 - 2, 0.04 - 4, 0.04])
    out = discount(grid, spec, a, centroids, gains, 0.15, unit="area")
    np.testing.assert_allclose(out, [0.02, 0.0, 0.04], atol=1e-15)
    # at r = 1 a centroid on the assigned point loses all 304 cells: 3.04 - 304
    out = discount(grid, spec, a, [a], information_gain(grid, spec, [a], 1.0), 1.0)
    assert out[0] == pytest.approx(3.04 - 304)


# --------------------------------------------------------------------------------------------
# revenue and the assigner


def test_revenue_with_and_without_hysteresis():
    centroids = [(2.0, 0.0), (4.0, 0.0), (3.0, 0.0)]
    gains = [1.0, 1.5, 1.0]
    table = revenues([(0.0, 0.0)], centroids, gains, 3.0, 3.0, 2.0)
    # (2, 0): cost 2 <= 3 -> gain 2 -> 3 * 2 - 2 = 4;  (4, 0): 3 * 1.5 - 4 = 0.5;
    # (3, 0): exactly on the hysteresis radius (<=) -> 3 * 2 - 3 = 3
    np.testing.assert_allclose(table, [[4.0, 0.5, 3.0]])


def test_revenue_in_the_all_busy_branch_uses_the_raw_gain_near_the_own_goal():
    centroids = [(6.0, 0.0), (1.0, 0.0), (2.0, 0.0)]
    table = revenues([(0.0, 0.0)], centroids, [-100.0, 0.4, -1.0], 3.0, 3.0, 2.0,
                     assigned=[(5.0, 0.0)], raw_gains=[0.5, 0.9, 0.7])
    # (6, 0): 1 m from the assigned point (< 3) -> raw 0.5 * 2 = 1 -> 3 - 6 = -3
    # (1, 0): 4 m from it -> discounted 0.4, doubled (cost 1 <= 3) -> 2.4 - 1 = 1.4
    # (2, 0): exactly 3 m from it (not < 3) -> discounted -1, doubled -> -6 - 2 = -8
    np.testing.assert_allclose(table, [[-3.0, 1.4, -8.0]])


def make_assigner(n: int = 3) -> Assigner:
    return Assigner(n, info_radius=1.0, info_multiplier=3.0, hysteresis_radius=3.0,
                    hysteresis_gain=2.0, delay=0.5)


def test_assigner_waits_for_a_list_then_starts_every_robot_at_its_position():
    grid, spec = unknown_square()
    assigner = make_assigner()
    poses = [(0.0, 0.0), (0.0, -1.0), (0.0, 1.0)]
    obs = observation(0.0, grid, spec, poses, [GoalStatus.NONE] * 3)
    assert assigner.tick(obs, np.zeros((0, 2))) == {}
    assert not assigner.started
    goals = assigner.tick(obs, np.array([[1.5, 0.0]]))
    assert assigner.started and len(goals) == 3
    winner = [i for i, g in goals.items() if g == Point(1.5, 0.0)]
    assert len(winner) == 1  # one auction; the others got their own positions
    for i, g in goals.items():
        if i != winner[0]:
            assert g == Point(*poses[i])
    np.testing.assert_array_equal(assigner.assigned[winner[0]], [1.5, 0.0])


def test_one_assignment_per_cycle_then_half_a_second_of_sleep():
    grid, spec = unknown_square()
    assigner = make_assigner()
    poses = [(-1.5, 0.0), (0.0, -1.5), (1.5, 1.5)]
    centroids = np.array([[-1.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
    idle = [GoalStatus.SUCCEEDED, GoalStatus.ABORTED, GoalStatus.PENDING]  # all available
    sent = []
    for step in range(16):
        t = round(0.1 * step, 10)
        goals = assigner.tick(observation(t, grid, spec, poses, idle), centroids)
        if step > 0:
            assert len(goals) <= 1
        if goals and step > 0:
            sent.append(t)
    assert sent == [0.5, 1.0, 1.5]  # t = 0 was start-up plus the first auction


def test_all_busy_robots_are_re_auctioned():
    grid, spec = unknown_square()
    assigner = make_assigner(2)
    poses = [(-1.5, 0.0), (1.5, 0.0)]
    centroids = np.array([[-1.0, 0.0], [1.0, 0.0]])
    assigner.tick(observation(0.0, grid, spec, poses, [GoalStatus.NONE] * 2), centroids)
    busy = observation(0.5, grid, spec, poses, [GoalStatus.ACTIVE] * 2)
    goals = assigner.tick(busy, centroids)
    assert len(goals) == 1  # a busy robot is re-sent a goal (possibly the one it has)
    robot, point = next(iter(goals.items()))
    assert assigner.history[-1][:2] == (0.5, robot)
    assert tuple(point) in {(-1.0, 0.0), (1.0, 0.0)}


def test_a_robots_own_copy_under_limited_communication_assigns_only_its_robot():
    # centrally one robot wins the auction; a losing robot's own copy of the assigner (obs.me,
    # only its goal is used) must send that robot, or it never moves
    grid, spec = unknown_square()
    poses = [(-1.0, 0.0), (1.5, 1.5), (1.5, -1.5)]
    centroids = np.array([[-1.0, 0.5], [-1.0, -0.5]])
    idle = [GoalStatus.SUCCEEDED] * 3
    central = make_assigner()
    central.tick(observation(0.0, grid, spec, poses, idle), centroids)
    winner = central.history[-1][1]
    for me in {0, 1, 2} - {winner}:
        mine = make_assigner()
        obs = dataclasses.replace(observation(0.0, grid, spec, poses, idle), me=me,
                                  heard=(0.0, 0.0, 0.0))
        goals = mine.tick(obs, centroids)
        assert mine.history[-1][1] == me and goals[me] in {Point(-1.0, 0.5), Point(-1.0, -0.5)}
    # the teammates' goals as heard take the place of this copy's (never sent) records
    heard_goal = dataclasses.replace(obs, goals=(Point(-1.0, 0.5), None, None))
    np.testing.assert_array_equal(mine._assigned(heard_goal, 0), [-1.0, 0.5])
    np.testing.assert_array_equal(mine._assigned(heard_goal, 1), [1.5, 1.5])


# --------------------------------------------------------------------------------------------
# mean shift


def reference_mean_shift(points, bandwidth=0.3, max_iter=300):
    """Plain O(n^2) sklearn MeanShift(bandwidth) with every point a seed (the semantics)."""
    X = np.asarray(points, dtype=float)
    within = lambda c, P: [j for j in range(len(P)) if  # noqa: E731
                           (P[j, 0] - c[0]) ** 2 + (P[j, 1] - c[1]) ** 2 <= bandwidth**2]
    intensity = {}
    for seed in X:
        mean, done = seed, 0
        while True:
            idx = within(mean, X)
            if not idx:
                break
            old, mean = mean, np.mean(X[idx], axis=0)
            if np.linalg.norm(mean - old) < 1e-3 * bandwidth or done == max_iter:
                break
            done += 1
        if idx:
            intensity[tuple(mean)] = len(idx)
    ranked = sorted(intensity.items(), key=lambda kv: (kv[1], kv[0]), reverse=True)
    centres = np.array([c for c, _ in ranked])
    counts = np.array([k for _, k in ranked])
    unique = np.ones(len(centres), dtype=bool)
    for i, c in enumerate(centres):
        if unique[i]:
            unique[within(c, centres)] = False
            unique[i] = True
    return centres[unique], counts[unique]


@pytest.mark.parametrize("seed", range(12))
def test_mean_shift_matches_the_plain_reference(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 150))
    k = int(rng.integers(1, 8))
    centres = rng.uniform(0, 4, (k, 2))
    points = centres[rng.integers(0, k, n)] + rng.normal(0, [0.05, 0.15, 0.4][seed % 3], (n, 2))
    if seed % 4 == 0:
        points = np.concatenate([points, points[: n // 3]])  # exact duplicates
    got = mean_shift(points)
    want = reference_mean_shift(points)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


@pytest.mark.parametrize("max_iter", [0, 1, 2])
def test_mean_shift_iteration_cap(max_iter):
    rng = np.random.default_rng(99)
    points = np.cumsum(rng.uniform(0.05, 0.12, (40, 2)), axis=0)  # a drifting chain
    got = mean_shift(points, max_iter=max_iter)
    want = reference_mean_shift(points, max_iter=max_iter)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


def test_mean_shift_of_two_blobs():
    blob = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.1], [0.1, 0.1]])
    centres, counts = mean_shift(np.concatenate([blob, blob + 2.0]))
    # both blobs collapse to their means (0.05, 0.05) and (2.05, 2.05), 4 points each; equal
    # intensity, so the larger centre comes first
    np.testing.assert_allclose(centres, [[2.05, 2.05], [0.05, 0.05]])
    assert counts.tolist() == [4, 4]


# --------------------------------------------------------------------------------------------
# the filter


def test_costmap_margin_from_costmap_2d():
    # value > 70 needs raw cost >= 183: 252 exp(-10 d) >= 183 -> d <= ln(252 / 183) / 10
    assert costmap_margin(70, 0.21) == pytest.approx(0.21 + math.log(252 / 183) / 10)
    assert costmap_margin(70, 0.0) == pytest.approx(0.032, abs=5e-4)
    assert costmap_margin(50, 0.0) == pytest.approx(0.065, abs=5e-4)
    assert costmap_margin(99, 0.2) == 0.0  # only the lethal cell itself
    assert costmap_margin(100, 0.2) == -math.inf


def test_costmap_test_equals_the_distance_transform():
    rng = np.random.default_rng(11)
    spec = GridSpec(rows=30, cols=40, resolution=0.1, origin_x=-1.0, origin_y=-2.0)
    for margin in (0.0, 0.15, 0.242, 0.5):
        grid = rng.choice(np.array([FREE] * 30 + [OCCUPIED, UNKNOWN], dtype=np.int8), spec.shape)
        points = rng.uniform([-1.0, -2.0], [3.0, 1.0], (200, 2))
        got = near_obstacle(grid, spec, points, disc_offsets(spec.resolution, margin))
        distance = ndimage.distance_transform_edt(grid != OCCUPIED) * spec.resolution
        rows, cols = spec.cell_of(points[:, 0], points[:, 1])
        np.testing.assert_array_equal(got, distance[rows, cols] <= margin + 1e-12)
    outside = near_obstacle(grid, spec, [(5.0, 0.0)], disc_offsets(0.1, 0.2))
    assert outside.tolist() == [True]  # off the costmap reads 100


def known_room() -> tuple[np.ndarray, GridSpec]:
    """4 m x 4 m at 0.1 m, origin (-2, -2): free for x < 0, unknown for x >= 0."""
    grid, spec = unknown_square()
    grid[:, :20] = FREE
    return grid, spec


def test_store_is_replaced_by_the_centres_before_the_validity_test():
    grid, spec = known_room()
    filt = FrontierFilter(1, info_radius=1.0, margin=0.242)
    # (-1.5, 0) lies in known free space (no unknown within 0.5 m): invalid; (0.2, 0) is valid
    filt.add(np.array([[-1.5, 0.0], [-1.5, 0.1], [0.2, 0.0]]))
    published = filt.cycle(grid, [grid], spec)
    np.testing.assert_allclose(published, [[0.2, 0.0]])
    # the store holds both centres, the invalid one included (strongest first: 2 points)
    np.testing.assert_allclose(filt.store, [[-1.5, 0.05], [0.2, 0.0]])
    # the invalid centre still counts as one point and pulls a new detection to the middle
    filt.add(np.array([[-1.5, 0.25]]))
    filt.cycle(grid, [grid], spec)
    np.testing.assert_allclose(filt.store, [[-1.5, 0.15], [0.2, 0.0]])


def test_store_pruning_switch():
    grid, spec = known_room()
    filt = FrontierFilter(1, info_radius=1.0, margin=0.242, keep_invalid_in_store=False)
    filt.add(np.array([[-1.5, 0.0], [0.2, 0.0]]))
    filt.cycle(grid, [grid], spec)
    np.testing.assert_allclose(filt.store, [[0.2, 0.0]])


def test_costmap_test_uses_every_robot_map():
    grid, spec = known_room()
    walled = grid.copy()
    walled[20, 21] = OCCUPIED  # the cell left of the centre's cell (20, 22): 0.1 m away
    filt = FrontierFilter(2, info_radius=1.0, margin=0.242)
    filt.add(np.array([[0.2, 0.0]]))
    assert len(filt.cycle(grid, [grid, grid], spec)) == 1
    filt.add(np.zeros((0, 2)))
    assert len(filt.cycle(grid, [grid, walled], spec)) == 0


def test_skipped_clustering_changes_only_the_order():
    rng = np.random.default_rng(4)
    points = rng.uniform(-2, 2, (60, 2))
    centres = mean_shift(points)[0]
    again = mean_shift(centres)
    order = np.lexsort((centres[:, 1], centres[:, 0]))[::-1]
    np.testing.assert_array_equal(again[0], centres[order])
    assert np.all(again[1] == 1)


# --------------------------------------------------------------------------------------------
# the strategy


def test_parameters_are_checked():
    with pytest.raises(ParameterError, match="discount_unit"):
        RRTParams(discount_unit="m2")
    with pytest.raises(ParameterError, match="local_tree_map"):
        RRTParams(local_tree_map="shared")
    assert RRTParams().delay_after_assignement == 0.5


def test_iterations_follow_simulated_time_with_the_fraction_carried():
    strategy = RRTExploration(RRTParams(rrt_hz=100.0, rate=10.0))
    counts = [strategy._iterations(t) for t in (0.0, 0.05, 0.2, 0.2, 0.333, 1.0)]
    # the first call counts one period (0.1 s); then 5, 15, 0, 13.3 -> 13, 66.7 + 0.3 -> 67
    assert counts == [10, 5, 15, 0, 13, 67]


def test_root_moves_to_the_nearest_free_cell_when_asked():
    grid, spec = known_room()  # robot 1 starts in unknown space at (0.35, 0.05)
    team = TeamInfo(1, (Pose(0.35, 0.05, 0.0),), spec.resolution, 0.18, 10.0, 0.5)
    obs = observation(0.0, grid, spec, [(0.35, 0.05)], [GoalStatus.NONE])
    for on_free, root in ((True, (-0.05, 0.05)), (False, (0.35, 0.05))):
        strategy = RRTExploration(RRTParams(root_on_free=on_free, clicked_point_delay=0.0,
                                            clicked_point_spread=0.0))
        strategy.reset(team, np.random.default_rng(0))
        strategy.decide(obs)
        np.testing.assert_allclose(strategy.global_tree.vertices[0], root)
