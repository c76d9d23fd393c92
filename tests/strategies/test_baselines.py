"""The baseline strategies (greedy, burgard, minpos, hungarian, mmpf) on hand-made grids, with the
values worked out by hand in the comments."""

from __future__ import annotations

import dataclasses
import doctest
import math

import numpy as np
import pytest

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, Point, Pose
from mrexplore.strategies import baseline_common, burgard, greedy, hungarian, minpos, mmpf
from mrexplore.strategies.base import GoalStatus, Observation, TeamInfo


def observation(t, grid, spec, poses, goals=None, statuses=None, stamp=0) -> Observation:
    n = len(poses)
    return Observation(
        time=t, merged=grid, robot_maps=(grid,) * n, poses=tuple(Pose(x, y, 0.0) for x, y in poses),
        goals=tuple(goals or (None,) * n), statuses=tuple(statuses or (GoalStatus.NONE,) * n),
        spec=spec, map_stamp=stamp)


def team(n, radius=0.0, tolerance=0.05) -> TeamInfo:
    return TeamInfo(n_robots=n, start_poses=(Pose(0, 0, 0),) * n, resolution=0.1,
                    robot_radius=radius, sensor_range=50.0, goal_tolerance=tolerance)


@pytest.mark.parametrize("module", [baseline_common, burgard, greedy, hungarian, minpos, mmpf])
def test_docstring_examples(module):
    failures, _ = doctest.testmod(module)
    assert failures == 0


# ---------------------------------------------------------------------------------------------
# greedy (explore_lite)


@pytest.fixture
def two_doors():
    """A walled 10 x 30-cell room (rows 5-14, cols 5-34) with unknown all around; the left wall
    has a 6-cell gap (rows 8-13), the right wall a 10-cell gap (rows 5-14)."""
    spec = GridSpec(rows=20, cols=40, resolution=0.1, origin_x=0.0, origin_y=0.0)
    grid = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    grid[4:16, 4:36] = OCCUPIED
    grid[5:15, 5:35] = FREE
    grid[8:14, 4] = UNKNOWN
    grid[5:15, 35] = UNKNOWN
    return grid, spec


ROBOT = (0.85, 0.95)  # cell (9, 8)


def test_greedy_frontiers_are_unknown_cells_with_hand_worked_costs(two_doors):
    grid, spec = two_doors
    found = greedy.search_frontiers(grid, spec, (9, 8), greedy.GreedyParams())
    right, left = found  # defaults: the larger frontier first
    assert (right.size, left.size) == (10, 6)
    # the first cell met is (9, 35) / (9, 4); min_distance leaves it out: to (8, 4) or (10, 4)
    assert left.initial == 9 * 40 + 4 and right.initial == 9 * 40 + 35
    assert left.min_distance == pytest.approx(math.sqrt(0.4**2 + 0.1**2))
    assert right.min_distance == pytest.approx(math.sqrt(2.7**2 + 0.1**2))
    # 1e-3 * d * 0.1 - size * 0.1
    assert left.cost == pytest.approx(1e-4 * 0.41231056 - 0.6)
    assert right.cost == pytest.approx(1e-4 * 2.70185122 - 1.0)
    # the centroid sums the 5 other cells and divides by 6: x 5 * 0.45 / 6, y 5.65 / 6
    assert left.centroid == pytest.approx((2.25 / 6, 5.65 / 6))
    exact = greedy.search_frontiers(grid, spec, (9, 8), greedy.GreedyParams(exact_centroid=True))
    assert exact[1].centroid == pytest.approx((0.45, 1.1))


def test_greedy_launch_file_values_rank_the_near_frontier_first(two_doors):
    grid, spec = two_doors
    launch = greedy.GreedyParams(potential_scale=3.0)  # explore.launch
    left, right = greedy.search_frontiers(grid, spec, (9, 8), launch)
    # 3 * 0.4123 * 0.1 - 0.6 = -0.4763 < 3 * 2.7019 * 0.1 - 1.0 = -0.1894
    assert left.size == 6 and left.cost == pytest.approx(-0.476307, abs=1e-6)
    assert right.cost == pytest.approx(-0.189445, abs=1e-6)
    smaller = greedy.search_frontiers(grid, spec, (9, 8), greedy.GreedyParams(min_frontier_size=0.75))
    assert [f.size for f in smaller] == [10]  # 6 cells * 0.1 m < 0.75 m


def test_greedy_blacklists_an_aborted_goal_and_one_without_progress(two_doors):
    grid, spec = two_doors
    strategy = greedy.Greedy(greedy.GreedyParams())
    strategy.reset(team(1), np.random.default_rng(0))
    first = strategy.decide(observation(0.0, grid, spec, [ROBOT]))[0]
    assert first.x == pytest.approx(9 * 3.55 / 10)  # the right frontier's centroid
    active = dict(goals=[first], statuses=[GoalStatus.ACTIVE])
    assert strategy.decide(observation(1.0, grid, spec, [ROBOT], **active)) == {}  # same goal
    # the robot does not move: no progress for more than progress_timeout (30 s)
    assert strategy.decide(observation(30.0, grid, spec, [ROBOT], **active)) == {}
    # checked at the planner's next tick (1 Hz): 31 - 0 > 30
    assert strategy.decide(observation(30.4, grid, spec, [ROBOT], **active)) == {}
    second = strategy.decide(observation(31.0, grid, spec, [ROBOT], **active))[0]
    assert second == pytest.approx((2.25 / 6, 5.65 / 6))
    aborted = dict(goals=[second], statuses=[GoalStatus.ABORTED])
    # the only frontier left aborts: blacklisted, nothing left, the node stops and cancels
    # a goal that ends is acted on at once, not at the next tick
    assert strategy.decide(observation(31.2, grid, spec, [ROBOT], **aborted)) == {0: None}
    assert strategy.decide(observation(40.0, grid, spec, [ROBOT])) == {}


# ---------------------------------------------------------------------------------------------
# burgard


def test_burgard_discount_sends_the_second_robot_elsewhere():
    # targets at x = 0, 1, 10 m; visibility range 5 m
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [10.0, 0.0]])
    cost = np.array([[0.1, 0.2, 0.5], [0.15, 0.3, 0.9]])
    # step 1: robot 0 -> target 0 (1 - 0.1 = 0.9 is the best); U -= 1 - d / 5 = [1, 0.8, 0]
    # step 2: robot 1: [0 - 0.15, 0.2 - 0.3, 1 - 0.9] -> target 2 (without the discount: 0)
    assert burgard.assign(cost, xy, 1.0, 5.0, [0, 1]) == {0: 0, 1: 2}
    # a tiny range discounts only the assigned target itself: robot 1 takes the next one
    assert burgard.assign(cost, xy, 1.0, 1e-9, [0, 1]) == {0: 0, 1: 1}


def test_burgard_strategy_spreads_two_robots_over_two_doors(two_doors):
    grid, spec = two_doors
    # beta 0.1, range 1 m: robot 0 takes the left gap (1 - 0.1 * ~3/29 cells); its cells 0.5 m
    # away keep about 0.5 utility, less than the right gap's 1 - 0.1 * ~25/29 for robot 1
    strategy = burgard.Burgard(burgard.BurgardParams(beta=0.1, visibility_range=1.0, clearance=0.0))
    strategy.reset(team(2), np.random.default_rng(0))
    goals = strategy.decide(observation(0.0, grid, spec, [ROBOT, (0.95, 0.95)]))
    xs = sorted(g.x for g in goals.values())
    # our frontier cells are the free cells inside the gaps: col 5 (x 0.55) and col 34 (x 3.45)
    assert xs == pytest.approx([0.55, 3.45])


# ---------------------------------------------------------------------------------------------
# minpos


@pytest.fixture
def corridor():
    """A 3-cell wide corridor (rows 1-3) from col 2 to col 17, walls above and below, unknown
    at both ends (cols 0-1 and 18-19)."""
    spec = GridSpec(rows=5, cols=20, resolution=0.1, origin_x=0.0, origin_y=0.0)
    grid = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    grid[1:4, 2:18] = FREE
    grid[0, :] = grid[4, :] = OCCUPIED
    return grid, spec


def test_minpos_rank_beats_nearest(corridor):
    grid, spec = corridor
    # robot 0 at cell (2, 6), robot 1 at (2, 9); frontiers: col 2 (A) and col 17 (B)
    # steps: robot 0 A 4, B 11; robot 1 A 7, B 8. Robot 1's nearest is A, but robot 0 is closer
    # there (rank 1), while at B nobody is closer (rank 0): robot 1 goes to B.
    strategy = minpos.MinPos(minpos.MinPosParams())
    strategy.reset(team(2), np.random.default_rng(0))
    goals = strategy.decide(observation(0.0, grid, spec, [(0.65, 0.25), (0.95, 0.25)]))
    assert goals == {0: Point(0.25, 0.25), 1: Point(1.75, 0.25)}
    # replanning: not again before min_replanning_period (3 s) while the goal is far (> 3 m? no:
    # 0.4 m, within exploration_goal_distance, so after max_replanning_period 1 s it re-plans)
    moving = dict(goals=list(goals.values()), statuses=[GoalStatus.ACTIVE] * 2)
    assert strategy.decide(observation(0.5, grid, spec, [(0.65, 0.25), (0.95, 0.25)], **moving)) == {}
    assert strategy.last_check == [0.0, 0.0]
    strategy.decide(observation(1.5, grid, spec, [(0.65, 0.25), (0.95, 0.25)], **moving))
    assert strategy.last_check == [1.5, 1.5]


def test_minpos_frontier_cells_have_an_unknown_8_neighbour():
    grid = np.zeros((7, 7), dtype=np.int8)
    grid[3, 3] = UNKNOWN
    cells = minpos.frontier_cells(grid, grid == FREE)
    # the 8 cells around the unknown (3, 3), diagonals included; off the grid counts as unknown
    # (GridMap::getData returns -1 there), so the outer ring is frontier too
    ring = {(r, c) for r in (2, 3, 4) for c in (2, 3, 4)} - {(3, 3)}
    inner = cells[1:-1, 1:-1]
    assert {(r + 1, c + 1) for r, c in zip(*np.nonzero(inner), strict=True)} == ring
    assert cells[0].all() and cells[:, 0].all()


# ---------------------------------------------------------------------------------------------
# hungarian


def test_hungarian_is_optimal_where_greedy_is_not():
    cost = np.array([[1.0, 2.0], [1.5, 10.0]])
    # greedy (cheapest pair first): 0->0 (1) then 1->1 (10), total 11; optimal 2 + 1.5 = 3.5
    assert hungarian.optimal_assignment(cost) == {0: 1, 1: 0}


def test_hungarian_more_robots_than_clusters():
    cost = np.array([[1.0], [2.0], [np.inf]])
    # robot 0 gets the cluster, robot 1 shares it (its cheapest), robot 2 reaches nothing
    assert hungarian.optimal_assignment(cost) == {0: 0, 1: 0}


def test_hungarian_strategy_on_the_corridor(corridor):
    grid, spec = corridor
    strategy = hungarian.Hungarian(hungarian.HungarianParams(clearance=0.0))
    strategy.reset(team(2), np.random.default_rng(0))
    # mrexplore frontier cells: free with an unknown 4-neighbour: col 2 and col 17 (rows 1-3)
    # path costs [cells]: robot 0 (2, 6): 4 / 11, robot 1 (2, 9): 7 / 8 -> 4 + 8 = 12 < 11 + 7
    goals = strategy.decide(observation(0.0, grid, spec, [(0.65, 0.25), (0.95, 0.25)]))
    assert goals == {0: Point(0.25, 0.25), 1: Point(1.75, 0.25)}
    moving = dict(goals=list(goals.values()), statuses=[GoalStatus.ACTIVE] * 2)
    assert strategy.decide(observation(1.0, grid, spec, [(0.65, 0.25), (0.95, 0.25)], stamp=1,
                                       **moving)) == {}  # the same clusters: goals kept


# ---------------------------------------------------------------------------------------------
# mmpf


@pytest.fixture
def line():
    """A one-cell corridor (row 3, cols 3-17) between walls, unknown at cols 2 and 18."""
    spec = GridSpec(rows=7, cols=21, resolution=0.1, origin_x=0.0, origin_y=0.0)
    grid = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    grid[2, :] = grid[4, :] = OCCUPIED
    grid[3, 3:18] = FREE
    return grid, spec


def test_mmpf_targets_clusters_and_distance_maps(line):
    grid, spec = line
    found = mmpf.targets(grid, spec.resolution, 0.0)
    assert set(zip(*np.nonzero(found), strict=True)) == {(3, 2), (3, 18)}
    # the default 0.3 m drops both: the walls are 1 cell (0.1 m, Manhattan) away
    assert not mmpf.targets(grid, spec.resolution, 0.3).any()
    clusters = mmpf.cluster_targets(found, 2)
    assert clusters.centres.tolist() == [[3, 2], [3, 18]] and clusters.gains.tolist() == [1, 1]
    dist = mmpf.distance_maps(grid, clusters.centres)
    assert dist[0, 3, 9] == 7 and dist[1, 3, 9] == 9 and dist[0, 3, 2] == 0 and dist[0, 2, 9] == -2


def test_mmpf_descends_to_the_nearer_target_and_a_teammate_repels(line):
    grid, spec = line
    clusters = mmpf.cluster_targets(mmpf.targets(grid, spec.resolution, 0.0), 2)
    dist = mmpf.distance_maps(grid, clusters.centres)
    params = mmpf.MMPFParams(inflation_radius=0.0, robot_interfere_radius=1.0)
    alone = np.zeros((0, 2), dtype=np.int64)
    # from (3, 9): left -(1/6 + 1/10) = -0.267 < right -(1/8 + 1/8) = -0.25: down to (3, 3),
    # one step from the left centre
    assert mmpf.descend(dist, clusters.gains, clusters.centres, (3, 9), alone, params, 0.1) == (3, 3)
    # a teammate at (3, 5), radius 10 cells, 2 units of 0.05 m per cell: left (3, 8) gets
    # (10 - 3) * 2 = 14, right (3, 10) gets (10 - 5) * 2 = 10: the robot goes right, to (3, 17)
    mate = np.array([[3, 5]])
    assert mmpf.descend(dist, clusters.gains, clusters.centres, (3, 9), mate, params, 0.1) == (3, 17)


def test_mmpf_first_loop_sends_nothing_then_resends_every_loop(line):
    grid, spec = line
    strategy = mmpf.MMPF(mmpf.MMPFParams(inflation_radius=0.0))
    strategy.reset(team(1), np.random.default_rng(0))
    assert strategy.decide(observation(0.0, grid, spec, [(0.95, 0.35)])) == {}
    goal = strategy.decide(observation(1.0, grid, spec, [(0.95, 0.35)]))
    assert goal == {0: Point(*spec.point_of(3, 3))}
    again = strategy.decide(observation(2.0, grid, spec, [(0.95, 0.35)], goals=[goal[0]],
                                        statuses=[GoalStatus.ACTIVE]))
    assert again == goal  # ac.sendGoal every loop


def test_mmpf_node_exits_after_five_loops_without_targets(line):
    grid, spec = line
    strategy = mmpf.MMPF(dataclasses.replace(mmpf.MMPFParams(), inflation_radius=0.3))
    strategy.reset(team(1), np.random.default_rng(0))
    for t in range(5):
        assert strategy.decide(observation(float(t), grid, spec, [(0.95, 0.35)])) == {}
    assert strategy.exited == [True]
