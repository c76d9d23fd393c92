"""move_base and a goal sent again (the seed's CFE re-sends its goal every iteration): a re-sent goal
is a new goal on the same action, so the previous one ends PREEMPTED and the planner patience,
controller patience and oscillation clocks restart. The global plan runs on the robot's own map
grown to the goal, and unknown costs like free."""

from __future__ import annotations

import numpy as np

from mrexplore.config import NavConfig, RobotConfig
from mrexplore.grid import FREE, OCCUPIED, GridSpec, Point, Pose
from mrexplore.robot.navigation import Navigator
from mrexplore.strategies.base import GoalStatus

ROBOT = RobotConfig()
DT = 0.1


def room() -> tuple[np.ndarray, GridSpec]:
    """A 10 x 4 m room, walls one cell thick, origin at its lower-left corner."""
    spec = GridSpec(rows=42, cols=102, resolution=0.1, origin_x=0.0, origin_y=0.0)
    data = np.full(spec.shape, OCCUPIED, dtype=np.int8)
    data[1:-1, 1:-1] = FREE
    return data, spec


def stuck_robot(navigator: Navigator, pose: Pose, t0: float, t1: float) -> dict[float, GoalStatus]:
    """Step the navigator from ``t0`` to ``t1`` for a robot that never moves (its commands are
    not applied): the statuses by time."""
    seen = {}
    for k in range(int(round((t1 - t0) / DT))):
        t = round(t0 + k * DT, 9)
        navigator.step(pose, t, [], False, False, 0.0, 0.0)
        seen[t] = navigator.status
    return seen


def first(seen: dict[float, GoalStatus], status: GoalStatus) -> float | None:
    return next((t for t, s in seen.items() if s == status), None)


def test_a_re_sent_goal_restarts_the_oscillation_clock():
    data, spec = room()
    nav = NavConfig()
    pose, goal = Pose(2.0, 2.0, 0.0), Point(8.0, 2.0)
    # without re-sending: no progress for oscillation_timeout (30 s) aborts
    alone = Navigator(spec, ROBOT, nav)
    alone.update_map(data, spec)
    alone.send_goal(goal, pose, 0.0)
    aborted = first(stuck_robot(alone, pose, 0.0, 40.0), GoalStatus.ABORTED)
    assert aborted is not None and nav.oscillation_timeout < aborted < nav.oscillation_timeout + 0.5
    # re-sent every 10 s, as CFE does at its iteration rate: never aborted
    navigator = Navigator(spec, ROBOT, nav)
    navigator.update_map(data, spec)
    statuses: dict[float, GoalStatus] = {}
    for k in range(6):
        navigator.send_goal(goal, pose, 10.0 * k)
        assert navigator.status == GoalStatus.PENDING
        statuses |= stuck_robot(navigator, pose, 10.0 * k, 10.0 * (k + 1))
    assert GoalStatus.ABORTED not in statuses.values()
    # each re-send ended the one under way PREEMPTED, and the plan was made anew each time
    assert [s for _, s in navigator.results] == [GoalStatus.PREEMPTED] * 5
    assert navigator.plans >= 6


def test_a_re_sent_goal_restarts_the_planner_patience_and_an_aborted_goal_is_tried_again():
    data, spec = room()
    nav = NavConfig()
    pose, wall = Pose(2.0, 2.0, 0.0), Point(5.0, 0.05)  # in the south wall: no plan
    navigator = Navigator(spec, ROBOT, nav)
    navigator.update_map(data, spec)
    navigator.send_goal(wall, pose, 0.0)
    stuck_robot(navigator, pose, 0.0, 0.8)
    navigator.send_goal(wall, pose, 0.8)  # re-sent before planner_patience (1 s) ran out
    seen = stuck_robot(navigator, pose, 0.8, 3.0)
    aborted = first(seen, GoalStatus.ABORTED)
    assert aborted is not None and aborted > 0.8 + nav.planner_patience
    assert [s for _, s in navigator.results] == [GoalStatus.PREEMPTED, GoalStatus.ABORTED]
    navigator.send_goal(wall, pose, 5.0)  # the aborted goal again: a new try
    assert navigator.status == GoalStatus.PENDING
    navigator.step(pose, 5.0, [], False)
    assert navigator.status == GoalStatus.ACTIVE


def test_the_follower_keeps_the_plan_of_a_goal_sent_again():
    data, spec = room()
    navigator = Navigator(spec, ROBOT, NavConfig(controller="follower"))
    navigator.update_map(data, spec)
    pose = Pose(2.0, 2.0, 0.0)
    navigator.send_goal(Point(8.0, 2.0), pose, 0.0)
    navigator.step(pose, 0.0, [], False)
    navigator.send_goal(Point(8.0, 2.0), pose, 0.1)
    assert navigator.status == GoalStatus.ACTIVE and navigator.results == []


def test_a_goal_beyond_the_own_map_is_planned_through_unknown_like_free():
    # the robot's published map covers only the room's west half; the goal lies in the east
    # half, outside the map: the rolling global costmap reaches it, unknown costs like free
    data, spec = room()
    own = GridSpec(rows=42, cols=51, resolution=0.1, origin_x=0.0, origin_y=0.0)
    navigator = Navigator(spec, ROBOT, NavConfig())
    navigator.update_map(data[:, :51], own)
    pose = Pose(2.0, 2.0, 0.0)
    navigator.send_goal(Point(8.0, 2.0), pose, 0.0)
    navigator.step(pose, 0.0, [], False)
    assert navigator.status == GoalStatus.ACTIVE and navigator.path is not None
    assert navigator.path[-1].tolist() == [8.0, 2.0]
    # the path is straight: no detour, since unknown cells cost what free cells cost
    assert np.abs(navigator.path[:, 1] - 2.0).max() < 0.11
    grid = navigator.cost_spec
    assert grid is not None and grid.bounds[1] >= 8.0 + NavConfig().inflation_radius
    # the costmap beyond the own map (all unknown there) equals a free one
    east = grid.cell_of(8.0, 2.0)
    assert navigator.cost is not None and navigator.cost[east] == NavConfig().neutral_cost
