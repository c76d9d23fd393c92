"""CFE as its code ran on gmapping's maps (issue 11): the cost normaliser is the diagonal of the
merged map received, a centroid pushed past the outer wall is dropped by the filter's walk, goals
are re-sent every iteration, the filter's list is one iteration old, goals are cell corners in
float32."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mrexplore.strategies.cfe.strategy as cfe_strategy
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, Point, Pose
from mrexplore.strategies import GoalStatus, Observation, TeamInfo
from mrexplore.strategies.cfe.allocate import Candidate, corner_point, rank, target_cells
from mrexplore.strategies.cfe.detect import Centroid, sobel_magnitude, unknown_neighbours
from mrexplore.strategies.cfe.filter import check_against_maps
from mrexplore.strategies.cfe.strategy import CFE, CFEParams, allocator_weights

RES = 0.1


def spec_of(rows: int, cols: int, x0: float = 0.0, y0: float = 0.0) -> GridSpec:
    return GridSpec(rows=rows, cols=cols, resolution=RES, origin_x=x0, origin_y=y0)


def observe(t: int, merged: np.ndarray, spec: GridSpec, robot_map: np.ndarray | None = None,
            robot_spec: GridSpec | None = None, goal: Point | None = None) -> Observation:
    own = merged if robot_map is None else robot_map
    return Observation(float(t), merged, (own,), (Pose(1.5, 1.5),), (goal,), (GoalStatus.ACTIVE,),
                       spec, t, robot_specs=(robot_spec or spec,))


def test_the_cost_normaliser_is_the_diagonal_of_the_merged_map_received(monkeypatch):
    diagonals = []
    real = cfe_strategy.rank_table

    def spy(targets, grid, spec, me, goals, poses, weights):
        diagonals.append(weights.diag)
        return real(targets, grid, spec, me, goals, poses, weights)

    monkeypatch.setattr(cfe_strategy, "rank_table", spy)
    cfe = CFE(CFEParams(startup_delay=0.0, filter_latency=0))
    cfe.reset(TeamInfo(1, (Pose(1.5, 1.5),), RES, 0.18, 50.0, 0.5), np.random.default_rng(0))
    small = spec_of(40, 30)
    cfe.decide(observe(1, np.full(small.shape, UNKNOWN, np.int8), small))
    # the maps grew: the merged map is now 100 x 80 cells, its origin moved
    grown = spec_of(100, 80, -2.0, -3.0)
    cfe.decide(observe(2, np.full(grown.shape, UNKNOWN, np.int8), grown))
    assert diagonals == [50.0, float(int(math.hypot(80, 100)))]  # 128, truncated to an int
    plain = allocator_weights(CFEParams(ros_int_params=False), grown)
    assert plain.diag == pytest.approx(math.hypot(80, 100))


def outer_wall_room(rows_beyond: int) -> np.ndarray:
    """A free room (rows 1-19, cols 1-18) under its outer north wall (row 20), and
    ``rows_beyond`` unknown rows beyond it (gmapping's map reaches past every wall)."""
    data = np.full((21 + rows_beyond, 20), UNKNOWN, dtype=np.int8)
    data[0:21, :] = OCCUPIED
    data[1:20, 1:19] = FREE
    return data


def test_a_centroid_pushed_past_the_outer_wall_is_dropped_on_gmappings_map():
    # the detector's push crosses walls: a centroid two cells beyond the north wall, its
    # gradient pointing north (away from the room)
    centroid = Centroid(x=1.05, y=2.25, ig=1.0, grad=math.pi / 2)
    gmapping = outer_wall_room(rows_beyond=20)
    kept, dropped = check_against_maps([centroid], [gmapping], spec_of(*gmapping.shape),
                                       walk_steps=3, frontier_thres=4, upper_thres=8,
                                       unknown_thres=2)
    # the walk's backward leg meets the wall's Sobel band: dropped (the original's isFrontier)
    assert kept == [] and dropped == [(centroid, 0, "walk")]
    # on a map that ends at the outer wall the centroid lies off the map: it passes the filter,
    # and the allocator projects it onto the map's border, i.e. into the wall
    world = outer_wall_room(rows_beyond=0)
    spec = spec_of(*world.shape)
    kept, _ = check_against_maps([centroid], [world], spec, walk_steps=3, frontier_thres=4,
                                 upper_thres=8, unknown_thres=2)
    assert kept == [centroid]
    targets = target_cells(kept, spec, spec.cell_of(1.5, 1.0), sobel_magnitude(world),
                           unknown_neighbours(world), validate=True, frontier_thres=4,
                           upper_thres=8, unknown_cell_thres=5)
    ((col, row),) = targets
    assert world[row, col] == OCCUPIED


def test_the_filter_checks_each_robot_map_on_its_own_geometry():
    # the same room in a robot map whose origin is (-1, 1) m: the centroid two cells past the
    # wall is that map's cell (22, 10) and is dropped; read with another map's origin (0, 0)
    # it would be cell (32, 0), deep in the unknown, and kept
    gmapping = outer_wall_room(rows_beyond=20)
    own = spec_of(*gmapping.shape, x0=-1.0, y0=1.0)
    centroid = Centroid(x=0.05, y=3.25, ig=1.0, grad=math.pi / 2)
    checks = dict(walk_steps=3, frontier_thres=4, upper_thres=8, unknown_thres=2)
    kept, dropped = check_against_maps([centroid], [gmapping], [own], **checks)
    assert kept == [] and dropped[0][2] == "walk"
    kept, _ = check_against_maps([centroid], [gmapping], [spec_of(*gmapping.shape)], **checks)
    assert kept == [centroid]


def scripted(monkeypatch, **params) -> CFE:
    cfe = CFE(CFEParams(startup_delay=0.0, staggered_start=False, **params))
    cfe.reset(TeamInfo(1, (Pose(1.5, 1.5),), RES, 0.18, 50.0, 0.5), np.random.default_rng(0))
    goal = Candidate(0, 0, 3.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    monkeypatch.setattr(cfe, "_ranking", lambda i, obs, detection: [goal])
    return cfe


def test_the_goal_is_re_sent_every_iteration(monkeypatch):
    spec = spec_of(30, 30)
    merged = np.full(spec.shape, FREE, np.int8)
    cfe = scripted(monkeypatch)
    sent = [cfe.decide(observe(1, merged, spec))]
    for t in (2, 3):  # the robot has the goal: it is sent again all the same (Planner.cpp:117-124)
        sent.append(cfe.decide(observe(t, merged, spec, goal=Point(3.0, 1.0))))
    assert sent == [{0: Point(3.0, 1.0)}] * 3
    only_changes = scripted(monkeypatch, resend_goals=False)
    only_changes.decide(observe(1, merged, spec))
    assert only_changes.decide(observe(2, merged, spec, goal=Point(3.0, 1.0))) == {}


def test_the_filter_list_reaches_the_allocator_one_iteration_late():
    # merged: a free block in unknown -> centroids; robot map = merged keeps them (a list),
    # a fully free robot map excludes them all (an empty list)
    spec = spec_of(40, 40)
    merged = np.full(spec.shape, UNKNOWN, np.int8)
    merged[5:25, 5:25] = FREE
    free = np.full(spec.shape, FREE, np.int8)
    team = TeamInfo(1, (Pose(1.5, 1.5),), RES, 0.18, 50.0, 0.5)
    late, now = CFE(CFEParams(startup_delay=0.0)), CFE(CFEParams(startup_delay=0.0, filter_latency=0))
    for cfe in (late, now):
        cfe.reset(team, np.random.default_rng(0))
        cfe.decide(observe(1, merged, spec, merged))
    listed = list(now._assigned)
    assert listed and late._assigned == []  # decision 1 ranks the robot's own centroids
    late.decide(observe(2, merged, spec, free))  # decision 2 ranks decision 1's list
    assert late._assigned == listed


def test_goals_are_cell_corners_in_float32():
    spec = spec_of(30, 30, x0=-12.3, y0=-7.7)
    grid = np.full(spec.shape, FREE, np.int8)
    targets = {(20, 10): 1.0}  # (col, row)
    me = Pose(-11.0, -6.0)
    corner = rank(targets, grid, spec, me, [], [], allocator_weights(CFEParams(), spec))[0]
    f32 = np.float32
    assert (corner.x, corner.y) == corner_point(spec, 10, 20) == (
        float(f32(-12.3) + f32(20) * f32(0.1)), float(f32(-7.7) + f32(10) * f32(0.1)))
    assert corner.x == pytest.approx(-10.3, abs=1e-6) and corner.y == pytest.approx(-6.7, abs=1e-6)
    centre = rank(targets, grid, spec, me, [], [],
                  allocator_weights(CFEParams(goal_point="centre"), spec))[0]
    assert (centre.x, centre.y) == pytest.approx(spec.point_of(10, 20))
    # the goal point does not change the evaluation, only where the goal is sent
    assert corner.utility == centre.utility


def test_no_module_iterates_before_the_start_up_delay_drawn_within_its_spread():
    grid = np.full((30, 30), FREE, dtype=np.int8)
    grid[:, 20:] = UNKNOWN
    spec = spec_of(30, 30)
    team = TeamInfo(1, (Pose(1.5, 1.5),), RES, 0.18, 50.0, 0.5)
    starts = []
    for seed in range(20):
        cfe = CFE(CFEParams(staggered_start=False, startup_delay=3.0, startup_spread=1.0))
        cfe.reset(team, np.random.default_rng(seed))
        first = next(t for t in np.arange(0.0, 10.0, 0.1)
                     if cfe.decide(observe(t, grid, spec)))  # type: ignore[arg-type]
        starts.append(first)
    assert all(2.0 - 1e-9 <= t <= 4.1 for t in starts) and len(set(starts)) > 5
    exact = CFE(CFEParams(staggered_start=False, startup_delay=3.0, startup_spread=1.0))
    exact.reset(TeamInfo(1, (Pose(1.5, 1.5),), RES, 0.18, 50.0, 0.5, vary=False),
                np.random.default_rng(0))
    assert not exact.decide(observe(2.9, grid, spec)) and exact.decide(observe(3.0, grid, spec))
