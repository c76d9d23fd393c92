"""``fplus`` (our strategy) on hand-made grids: time costs with gain, hysteresis, re-planning when
a frontier disappears, the aborted-goal blacklist and spreading, with values worked by hand."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, Point, Pose
from mrexplore.robot.frontiers import frontier_clusters
from mrexplore.strategies import fplus, get_spec
from mrexplore.strategies.base import GoalStatus, Observation, TeamInfo

LEFT, RIGHT = Point(0.25, 0.25), Point(1.75, 0.25)  # nearest frontier cells (2, 2) and (2, 17)
ROBOT = (0.65, 0.25)  # cell (2, 6): 4 cells to LEFT, 11 to RIGHT


@pytest.fixture
def corridor():
    """A 3-cell wide corridor (rows 1-3) from col 2 to col 17, walls above and below, unknown at
    both ends: frontier clusters of 3 cells at col 2 and at col 17."""
    spec = GridSpec(rows=5, cols=20, resolution=0.1, origin_x=0.0, origin_y=0.0)
    grid = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    grid[1:4, 2:18] = FREE
    grid[0, :] = grid[4, :] = OCCUPIED
    return grid, spec


def observation(t, grid, spec, poses, goals=None, statuses=None, stamp=0) -> Observation:
    n = len(poses)
    return Observation(
        time=t, merged=grid, robot_maps=(grid,) * n, poses=tuple(Pose(x, y, 0.0) for x, y in poses),
        goals=tuple(goals or (None,) * n), statuses=tuple(statuses or (GoalStatus.NONE,) * n),
        spec=spec, map_stamp=stamp)


def started(n, **params) -> fplus.FPlus:
    """An fplus for ``n`` robots with the hand-worked settings: 3-cell clusters count, a gain of
    1 s per metre of frontier, no area gain, no shared-view discount, no near or start radius,
    no view gain, no clearance."""
    settings = dict(clearance=0.0, min_cluster=3, gain_weight=1.0, area_weight=0.0,
                    share_weight=0.0, near_radius=0.0, start_radius=0.0, view_weight=0.0) | params
    strategy = fplus.FPlus(fplus.FPlusParams(**settings))
    strategy.reset(TeamInfo(n_robots=n, start_poses=(Pose(0, 0, 0),) * n, resolution=0.1,
                            robot_radius=0.0, sensor_range=50.0, goal_tolerance=0.05),
                   np.random.default_rng(0))
    return strategy


def test_docstring_examples():
    assert doctest.testmod(fplus).failed == 0


def test_registered_as_a_central_strategy():
    spec = get_spec("fplus")
    assert spec.factory is fplus.FPlus and not spec.decentralised and "Kuhn" in spec.source


def test_time_costs_by_hand():
    # 0.3 m/s: 30 cells = 3 m = 10 s; gains 1 s/m * min(0.5 m, 2 m) and min(4 m, 2 m)
    p = fplus.FPlusParams(speed=0.3, gain_weight=1.0, gain_cap=2.0)
    cost = fplus.time_costs(np.array([[30.0, 30.0]]), np.array([5, 40]), 0.1, p)
    np.testing.assert_allclose(cost, [[9.5, 8.0]])


def test_gain_prefers_the_longer_frontier():
    # the longer frontier is 9 cells (0.9 m, 3 s at 0.3 m/s) further but 5.7 m longer: with a gain
    # of 1 s/m capped at 4 m it is 3 - 3.7 s cheaper
    path = np.array([[10.0, 19.0]])
    sizes = np.array([3, 60])
    none = fplus.time_costs(path, sizes, 0.1, fplus.FPlusParams(gain_weight=0.0))
    some = fplus.time_costs(path, sizes, 0.1, fplus.FPlusParams(gain_weight=1.0, gain_cap=4.0))
    assert fplus.assign(none, 0.0) == {0: 0} and fplus.assign(some, 0.0) == {0: 1}


def test_nearest_cluster_first(corridor):
    grid, spec = corridor
    # equal gains (3 cells each): LEFT 4 cells = 1.33 s, RIGHT 11 cells = 3.67 s
    assert started(1).decide(observation(0.0, grid, spec, [ROBOT])) == {0: LEFT}


def test_frontier_beside_the_robot_left_while_another_is_in_reach(corridor):
    grid, spec = corridor
    # LEFT's nearest cell is 0.4 m away, so its whole 3-cell column lies within 0.5 m: left out
    assert started(1, near_radius=0.5).decide(observation(0.0, grid, spec, [ROBOT])) == {0: RIGHT}
    only_left = grid.copy()
    only_left[1:4, 18] = FREE  # the right end closed by a wall: LEFT is the only cluster...
    only_left[1:4, 19] = OCCUPIED
    # ...so it is taken after all
    assert started(1, near_radius=0.5).decide(
        observation(0.0, only_left, spec, [ROBOT])) == {0: LEFT}


def test_hysteresis_keeps_the_goal_under_way(corridor):
    grid, spec = corridor
    moving = dict(goals=[RIGHT], statuses=[GoalStatus.ACTIVE], stamp=1)
    # RIGHT 3.67 s - margin 5 s < LEFT 1.33 s: kept, nothing re-sent
    assert started(1, switch_margin=5.0).decide(observation(1.0, grid, spec, [ROBOT], **moving)) == {}
    # without the margin the robot switches to the nearer cluster
    assert started(1, switch_margin=0.0).decide(
        observation(1.0, grid, spec, [ROBOT], **moving)) == {0: LEFT}


def test_goal_replaced_when_its_frontier_is_seen(corridor):
    grid, spec = corridor
    seen = grid.copy()
    seen[1:4, 18] = FREE  # the right end was seen, a wall behind it: its frontier is gone
    seen[1:4, 19] = OCCUPIED
    moving = dict(goals=[RIGHT], statuses=[GoalStatus.ACTIVE], stamp=1)
    assert fplus.current_cluster(observation(1.0, seen, spec, [ROBOT], **moving), 0,
                                 frontier_clusters(seen, 3)[0], 0.3) is None
    assert started(1, switch_margin=100.0).decide(
        observation(1.0, seen, spec, [ROBOT], **moving)) == {0: LEFT}


def test_aborted_goal_is_not_chosen_again(corridor):
    grid, spec = corridor
    strategy = started(1)
    aborted = dict(goals=[LEFT], statuses=[GoalStatus.ABORTED], stamp=1)
    assert strategy.decide(observation(5.0, grid, spec, [ROBOT], **aborted)) == {0: RIGHT}
    # still avoided 299 s later (blacklist_time 300 s), chosen again after it
    idle = dict(goals=[RIGHT], statuses=[GoalStatus.SUCCEEDED])
    assert strategy.decide(observation(304.0, grid, spec, [ROBOT], stamp=2, **idle)) == {}
    assert strategy.decide(observation(306.0, grid, spec, [ROBOT], stamp=3, **idle)) == {0: LEFT}


def test_area_gain_prefers_the_open_side(corridor):
    grid, spec = corridor
    grid = grid.copy()
    grid[0:5, 0:2] = OCCUPIED  # the left end is closed off 2 cells behind its frontier...
    grid[1:4, 1] = UNKNOWN  # ...leaving 3 unknown cells; the right end keeps 3 x 2 = 6
    # within 0.2 m (2 cells) of the goal cells: LEFT (2, 2) 3 unknown, RIGHT (2, 17) 6 unknown;
    # at 10 s/m^2 that is 0.3 s against 0.6 s: not enough to beat 4 against 11 cells (2.33 s)
    assert started(1, area_weight=10.0, area_radius=0.2).decide(
        observation(0.0, grid, spec, [ROBOT])) == {0: LEFT}
    # at 100 s/m^2: LEFT 1.33 - 3 = -1.67 s, RIGHT 3.67 - 6 = -2.33 s: the open side
    assert started(1, area_weight=100.0, area_radius=0.2).decide(
        observation(0.0, grid, spec, [ROBOT])) == {0: RIGHT}


def test_robots_spread_one_per_cluster_then_share(corridor):
    grid, spec = corridor
    # two robots at cells (2, 6) and (2, 9): 4 + 8 cells beats 11 + 7; the third robot at (2, 7)
    # shares a cluster: LEFT 5 cells + 20 s penalty vs RIGHT 10 cells + 20 s: LEFT
    poses = [(0.65, 0.25), (0.95, 0.25), (0.75, 0.25)]
    goals = started(3).decide(observation(0.0, grid, spec, poses))
    assert goals[0] == LEFT and goals[1] == RIGHT and goals[2] == LEFT


def test_a_robot_with_no_path_under_the_clearance_rule_goes_to_its_nearest_frontier(corridor):
    # a 1-cell wide gap between the robot (col 6) and both ends: with 0.1 m of clearance no path
    # leaves it; the fallback sends it to the nearest frontier cell in a straight line (LEFT), and
    # without the fallback it stays idle
    grid, spec = corridor
    grid = grid.copy()
    grid[1:4, 4] = OCCUPIED
    grid[2, 4] = FREE
    grid[1:4, 8] = OCCUPIED
    grid[2, 8] = FREE
    obs = observation(0.0, grid, spec, [ROBOT])
    assert started(1, clearance=0.1).decide(obs) == {0: LEFT}
    assert started(1, clearance=0.1, unreachable_fallback=False).decide(obs) == {}
    # a goal under way is kept, not sent again at every decision
    busy = observation(1.0, grid, spec, [ROBOT], goals=[LEFT], statuses=[GoalStatus.ACTIVE], stamp=1)
    assert started(1, clearance=0.1).decide(busy) == {}


def test_shared_unknown_by_hand():
    # one row, unknown but for col 2; the square of half side 1 around col 3 covers cols 2-4
    g = np.full((1, 6), UNKNOWN, dtype=np.int8)
    g[0, 2] = FREE
    # around col 0 (cols 0-1): nothing in common; col 1 (0-2): col 2, free; col 5 (4-5): col 4
    np.testing.assert_array_equal(fplus.shared_unknown(g, np.array([0, 1, 5, -1]), 3, 1),
                                  [0, 0, 1, 0])
    assert fplus.shared_unknown(g, np.array([4]), -1, 1).tolist() == [0]  # no teammate goal


@pytest.fixture
def two_corridors():
    """Two 3-cell wide corridors (rows 1-3 and 5-7, cols 2-17) split by a wall (row 4, cols 2-15)
    and joined at their right ends (cols 16-17). Unknown: cols 0-1 (rows 1-7, one unknown region
    behind both left ends) and cols 18-19. Frontier clusters: BL (col 2, rows 1-3), TL (col 2,
    rows 5-7), RIGHT (col 17, rows 1-7)."""
    spec = GridSpec(rows=9, cols=20, resolution=0.1, origin_x=0.0, origin_y=0.0)
    grid = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    grid[1:8, 2:18] = FREE
    grid[4, 2:16] = OCCUPIED
    grid[0, :] = grid[8, :] = OCCUPIED
    return grid, spec


def test_a_teammate_s_view_is_not_gained_twice(two_corridors):
    grid, spec = two_corridors
    # robot 0 at cell (2, 5), robot 1 at (6, 9); no frontier gain. Path costs: 0 -> BL 3 cells
    # (1 s at 0.3 m/s), 1 -> TL 7 cells (2.33 s), 1 -> RIGHT 8 cells (2.67 s), the others longer
    poses = [(0.55, 0.25), (0.95, 0.65)]
    bl, tl, right = Point(0.25, 0.25), Point(0.25, 0.65), Point(1.75, 0.65)
    obs = observation(0.0, grid, spec, poses)
    assert started(2, gain_weight=0.0, share_weight=0.0).decide(obs) == {0: bl, 1: tl}
    # robot 0 (the cheaper) keeps BL; squares of half side 3 cells around (2, 2) and (6, 2) meet
    # in rows 3-5, cols 0-5, where cols 0-1 are unknown: 6 cells = 0.06 m^2, at 10 s/m^2 0.6 s
    # more for TL: 2.93 s > 2.67 s, robot 1 takes RIGHT
    strategy = started(2, gain_weight=0.0, share_weight=10.0, share_radius=0.3)
    assert strategy.decide(obs) == {0: bl, 1: right}
    # at 5 s/m^2 (0.3 s: 2.63 s < 2.67 s) it still takes TL
    assert started(2, gain_weight=0.0, share_weight=5.0, share_radius=0.3).decide(obs) == {
        0: bl, 1: tl}


def test_the_cells_beside_a_robot_are_left_to_the_others_on_its_first_leg(corridor):
    grid, spec = corridor
    strategy = started(1, start_radius=0.5)
    # LEFT's nearest cell is 4 cells (0.4 m) away: on the first leg it is left out
    assert strategy.decide(observation(0.0, grid, spec, [ROBOT])) == {0: RIGHT}
    moving = dict(goals=[RIGHT], statuses=[GoalStatus.ACTIVE])
    assert strategy.decide(observation(1.0, grid, spec, [ROBOT], stamp=1, **moving)) == {}
    # the first goal ended: the first leg is over, the nearer LEFT is taken again
    done = dict(goals=[RIGHT], statuses=[GoalStatus.SUCCEEDED])
    assert strategy.decide(observation(2.0, grid, spec, [ROBOT], stamp=2, **done)) == {0: LEFT}
    only_left = grid.copy()
    only_left[1:4, 18] = FREE  # the right end closed by a wall: LEFT is the only cluster...
    only_left[1:4, 19] = OCCUPIED
    # ...so it is taken on the first leg too
    assert started(1, start_radius=0.5).decide(
        observation(0.0, only_left, spec, [ROBOT])) == {0: LEFT}


def test_fragments_count_when_no_cluster_of_min_cluster_cells_is_left(corridor):
    # the corridor's two frontier clusters have 3 cells each: with min_cluster 4 none counts;
    # small_clusters takes them (LEFT: 4 cells away, RIGHT: 11), without it nothing is sent
    grid, spec = corridor
    assert frontier_clusters(grid, 4)[1] == 0
    obs = observation(0.0, grid, spec, [ROBOT])
    assert started(1, min_cluster=4).decide(obs) == {0: LEFT}
    assert started(1, min_cluster=4, small_clusters=False).decide(obs) == {}


def test_visible_unknown_by_hand():
    # a 5 x 7 room of unknown cells with a wall column at col 4 from row 1 to row 3
    grid = np.full((5, 7), UNKNOWN, dtype=np.int8)
    grid[1:4, 4] = OCCUPIED
    grid[2, 2] = FREE
    centre = 2 * 7 + 2
    # 4 rays (east, north, west, south) from (2, 2): east (2, 3), then the wall;
    # north (3, 2), (4, 2); west (2, 1), (2, 0); south (1, 2), (0, 2): 7 cells
    assert fplus.visible_unknown(grid, np.array([centre]), 4, 10.0).tolist() == [7]
    # reach 1 cell: one cell per ray
    assert fplus.visible_unknown(grid, np.array([centre]), 4, 1.0).tolist() == [4]
    # the same cell twice and a -1: the counts follow the input's shape
    got = fplus.visible_unknown(grid, np.array([[centre, -1], [centre, centre]]), 4, 10.0)
    assert got.tolist() == [[7, 0], [7, 7]]
    # many rays count each cell once: at most every unknown cell on this side of the wall
    # and the ones past its ends
    many = int(fplus.visible_unknown(grid, np.array([centre]), 720, 10.0)[0])
    assert many <= int((grid == UNKNOWN).sum())
    assert many > 7


def test_visible_mask_and_skip_by_hand():
    grid = np.full((5, 7), UNKNOWN, dtype=np.int8)
    grid[1:4, 4] = OCCUPIED
    grid[2, 2] = FREE
    mask = fplus.visible_mask(grid, np.array([2 * 7 + 2, -1]), 4, 10.0)
    assert sorted(zip(*np.nonzero(mask), strict=True)) == [
        (0, 2), (1, 2), (2, 0), (2, 1), (2, 3), (3, 2), (4, 2)]
    # from (4, 2), the top row past the wall's end: itself, east (4, 3)-(4, 6), west (4, 1),
    # (4, 0), south (3, 2), (1, 2), (0, 2) past the free (2, 2): 10 cells
    top = np.array([4 * 7 + 2])
    assert fplus.visible_unknown(grid, top, 4, 10.0).tolist() == [10]
    # the mask holds (4, 2), (3, 2), (1, 2), (0, 2) of them
    assert fplus.visible_unknown(grid, top, 4, 10.0, skip=mask).tolist() == [6]


def test_view_gain_counts_what_the_robot_does_not_see_already(corridor):
    grid, spec = corridor
    grid = grid.copy()
    grid[:, 19] = OCCUPIED  # the right end: a column of unknown cells (col 18), then a wall
    grid[:, 0:2] = UNKNOWN  # the left end: cols 0-1 all unknown
    grid[2, 7] = OCCUPIED  # a post in the corridor: the robot's row-2 ray west stops at it
    robot = (1.35, 0.25)  # cell (2, 13): 11 cells to LEFT, 4 to RIGHT
    reach = 100.0  # view_range 10 m over 0.1 m cells, with the default 90 rays
    skip = fplus.visible_mask(grid, np.array([2 * 20 + 13]), 90, reach)
    gained = fplus.visible_unknown(grid, np.array([2 * 20 + 2, 2 * 20 + 17]), 90, reach, skip)
    assert np.all(skip[1:4, 18])  # the right end's cells are in the robot's own sight
    g_left, g_right = gained.tolist()
    assert g_left > g_right  # past the post, the left end sees cells the robot does not
    assert started(1).decide(observation(0.0, grid, spec, [robot])) == {0: RIGHT}
    # LEFT (its nearest cell (1, 2), round the post: 10 straight steps and a diagonal, 1.141 m):
    # 1.141 / 0.3 m/s - 0.3 s of frontier gain = 3.505 s, RIGHT 0.4 / 0.3 - 0.3 = 1.033 s,
    # 2.471 s apart; the view takes weight * gained * 0.01 m^2 off each
    # (the robot's own sight as far and with as many rays as the goals', no time discount)
    flat = dict(view_tau=0.0, view_own_range=0.0, view_own_rays=0)
    for margin, expected_x in ((2.5, LEFT.x), (2.2, RIGHT.x)):
        weight = margin / ((g_left - g_right) * 0.01)
        goal = started(1, view_weight=weight, **flat).decide(
            observation(0.0, grid, spec, [robot]))[0]
        assert goal is not None and goal.x == pytest.approx(expected_x)
    # the robots' own sight: at LEFT's winning weight above, a robot that sees only 0.3 m
    # round itself leaves the right end's 7 cells to the gain (10 against 7 cells: RIGHT
    # wins), and one that sees with 360 rays to 10 m takes 10 - 2 cells out of the left end's
    # gain (2 against 0 cells: RIGHT wins)
    weight = 2.5 / ((g_left - g_right) * 0.01)
    assert (g_left, g_right) == (10, 4)
    for own in (dict(view_own_range=0.3), dict(view_own_rays=360)):
        goal = started(1, view_weight=weight, **(flat | own)).decide(
            observation(0.0, grid, spec, [robot]))[0]
        assert goal is not None and goal.x == pytest.approx(RIGHT.x)
    # with view_tau each gain counts exp(-t / view_tau), t = path / 0.3 m/s: LEFT's
    # 1.141 m is 3.805 s, RIGHT's 0.4 m 1.333 s; with view_tau 5 s the margin to beat is
    # 2.471 s against weight * 0.01 * (g_left * e^-0.761 - g_right * e^-0.267)
    left_t, right_t = (10 + math.sqrt(2)) * 0.1 / 0.3, 0.4 / 0.3
    discounted = g_left * math.exp(-left_t / 5.0) - g_right * math.exp(-right_t / 5.0)
    assert discounted > 0
    for factor, expected_x in ((1.02, LEFT.x), (0.98, RIGHT.x)):
        weight = factor * 2.471 / (discounted * 0.01)
        # the undiscounted margin would be reached at a weight this much lower
        assert weight * (g_left - g_right) * 0.01 > 2.5
        goal = started(1, view_weight=weight, **(flat | dict(view_tau=5.0))).decide(
            observation(0.0, grid, spec, [robot]))[0]
        assert goal is not None and goal.x == pytest.approx(expected_x)


def test_two_aborts_in_one_place_send_the_robot_a_metre_towards_the_last(corridor):
    grid, spec = corridor
    robot = (0.45, 0.25)  # cell (2, 4)
    first, second = Point(1.25, 0.15), Point(1.65, 0.25)  # both aborted, east of the robot
    strategy = started(1)
    out = strategy.decide(observation(0.0, grid, spec, [robot], goals=[first],
                                      statuses=[GoalStatus.ABORTED], stamp=1))
    assert out.get(0) != Point(1.45, 0.25)  # one abort: the assignment decides
    # the same abort seen again is not a second one
    out = strategy.decide(observation(0.5, grid, spec, [robot], goals=[first],
                                      statuses=[GoalStatus.ABORTED], stamp=2))
    assert out.get(0) != Point(1.45, 0.25) and strategy.unsticking[0] is None
    # a second goal aborted within 0.3 m of the first abort's place: 1 m towards it, the cell
    # (2, 14) whose centre is (1.45, 0.25)
    out = strategy.decide(observation(1.0, grid, spec, [(0.5, 0.3)], goals=[second],
                                      statuses=[GoalStatus.ABORTED], stamp=3))
    assert out[0] == Point(pytest.approx(1.45), pytest.approx(0.25))


def test_aborts_in_different_places_or_unstick_off_send_nothing_extra(corridor):
    grid, spec = corridor
    first, second = Point(1.25, 0.15), Point(1.65, 0.25)
    # moved 0.4 m between the aborts (more than 0.3 m); or unstick_distance 0 (off)
    for distance, second_pose in ((1.0, (0.85, 0.25)), (0.0, (0.45, 0.25))):
        strategy = started(1, unstick_distance=distance)
        strategy.decide(observation(0.0, grid, spec, [(0.45, 0.25)], goals=[first],
                                    statuses=[GoalStatus.ABORTED], stamp=1))
        strategy.decide(observation(1.0, grid, spec, [second_pose], goals=[second],
                                    statuses=[GoalStatus.ABORTED], stamp=2))
        assert strategy.unsticking[0] is None
