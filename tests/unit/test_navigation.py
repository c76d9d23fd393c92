"""navigation with ``nav.controller=follower``: goal statuses of the Navigator (PENDING -> ACTIVE ->
SUCCEEDED / ABORTED / NONE), driven on a small known map by a fake robot that follows the commands
under the motion limits. The rollout controller's supervision: test_rollout_navigation.py."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mrexplore.config import NavConfig, RobotConfig
from mrexplore.grid import OCCUPIED, UNKNOWN, Point, Pose
from mrexplore.robot.navigation import Navigator
from mrexplore.robot.planning import costmap
from mrexplore.sim.kinematics import disc_hits_cells, integrate, limit_velocity
from mrexplore.strategies.base import GoalStatus

ROBOT = RobotConfig()
NAV = NavConfig(controller="follower")  # these pin the follower; the rollout: test_rollout_navigation
DT = 0.1


class FakeRobot:
    """Follows a Navigator's commands like the simulation's move phase: velocity limits, exact
    unicycle motion, moves into a truth wall refused."""

    def __init__(self, grid, spec, pose: Pose):
        self.blocked = grid == OCCUPIED
        self.spec = spec
        self.pose = pose
        self.v = self.w = 0.0
        self.refused = 0

    def move(self, command) -> None:
        v = 0.0 if command.stop else self.v
        v, w = limit_velocity(v, self.w, command.v, command.w, ROBOT, DT)
        if command.stop:
            v = 0.0
        new = integrate(self.pose, v, w, DT)
        if disc_hits_cells(self.blocked, self.spec, new.x, new.y, ROBOT.radius):
            self.refused += 1
            self.v, self.w = 0.0, w
            self.pose = Pose(self.pose.x, self.pose.y, new.yaw)
            return
        self.pose, self.v, self.w = new, v, w


def drive(navigator: Navigator, robot: FakeRobot, t0: float, seconds: float):
    """Step navigator and robot until the goal is no longer PENDING / ACTIVE; the statuses seen
    (without repeats) and the end time."""
    seen = [navigator.status]
    t = t0
    for k in range(int(round(seconds / DT))):
        t = t0 + k * DT
        command = navigator.step(robot.pose, t, [], False, False, robot.v, robot.w)
        if navigator.status != seen[-1]:
            seen.append(navigator.status)
        if navigator.status not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
            assert command.stop and command.v == 0.0 and command.w == 0.0
            break
        robot.move(command)
    return seen, t


START = Pose(0.5, 0.5, 0.0)


def make(room, pose=START, nav=NAV):
    grid, spec = room
    navigator = Navigator(spec, ROBOT, nav)
    navigator.update_map(grid)
    return navigator, FakeRobot(grid, spec, pose)


def test_a_goal_in_the_open_is_reached(room):
    navigator, robot = make(room)
    assert navigator.status == GoalStatus.NONE
    goal = Point(3.2, 2.3)
    navigator.send_goal(goal, robot.pose, 0.0)
    assert navigator.status == GoalStatus.PENDING
    seen, t = drive(navigator, robot, 0.0, 120.0)
    assert seen == [GoalStatus.PENDING, GoalStatus.ACTIVE, GoalStatus.SUCCEEDED]
    distance = np.hypot(robot.pose.x - goal.x, robot.pose.y - goal.y)
    assert distance <= NAV.goal_tolerance
    assert distance > NAV.goal_tolerance - 0.1  # it stopped on arrival, not somewhere past it
    assert robot.refused == 0  # the plan kept the disc off the walls
    assert navigator.plans == 1
    # once there, the robot is told to stay
    command = navigator.step(robot.pose, t + DT, [], False)
    assert command.stop and navigator.status == GoalStatus.SUCCEEDED


def test_a_goal_within_tolerance_succeeds_at_once(room):
    navigator, robot = make(room)
    navigator.send_goal(Point(0.7, 0.6), robot.pose, 0.0)
    assert navigator.step(robot.pose, 0.0, [], False).stop
    assert navigator.status == GoalStatus.SUCCEEDED
    assert navigator.plans == 0


@pytest.mark.parametrize("goal", [Point(2.0, 0.05), Point(2.0, 0.15), Point(0.05, 1.5)])
def test_a_goal_in_a_wall_or_its_lethal_zone_is_aborted(room, goal):
    # (2.0, 0.05) lies in the south wall; (2.0, 0.15) is 0.05 m from it, inside the 0.18 m radius
    navigator, robot = make(room, pose=Pose(2.0, 1.5, 0.0))
    navigator.send_goal(goal, robot.pose, 0.0)
    command = navigator.step(robot.pose, 0.0, [], False)
    assert command.stop
    assert navigator.status == GoalStatus.ABORTED
    assert navigator.plans == 1


def test_a_goal_walled_off_is_aborted(room):
    grid, spec = room
    grid = grid.copy()
    grid[:, 25] = OCCUPIED  # a wall across the room
    navigator, robot = make((grid, spec))
    navigator.send_goal(Point(3.5, 1.5), robot.pose, 0.0)
    navigator.step(robot.pose, 0.0, [], False)
    assert navigator.status == GoalStatus.ABORTED


def test_no_progress_for_the_timeout_aborts(room):
    nav = dataclasses.replace(NAV, oscillation_timeout=5.0)
    navigator, robot = make(room, nav=nav)
    navigator.send_goal(Point(3.2, 2.3), robot.pose, 10.0)
    # the robot never moves (say, it is stuck): ACTIVE until 5 s after the goal, then ABORTED
    for k in range(50):
        navigator.step(robot.pose, 10.0 + k * DT, [], False)
        assert navigator.status == GoalStatus.ACTIVE, k
    command = navigator.step(robot.pose, 15.0, [], False)
    assert command.stop and navigator.status == GoalStatus.ABORTED


def test_progress_resets_the_timeout(room):
    nav = dataclasses.replace(NAV, oscillation_timeout=5.0)
    navigator, robot = make(room, nav=nav)
    navigator.send_goal(Point(3.2, 2.3), robot.pose, 0.0)
    navigator.step(robot.pose, 0.0, [], False)
    # 0.6 m moved at t = 4 s restarts the clock: still ACTIVE at 8 s, ABORTED at 9 s
    moved = Pose(robot.pose.x + 0.6, robot.pose.y, 0.0)
    navigator.step(moved, 4.0, [], False)
    navigator.step(moved, 8.0, [], False)
    assert navigator.status == GoalStatus.ACTIVE
    navigator.step(moved, 9.0, [], False)
    assert navigator.status == GoalStatus.ABORTED


def test_the_same_goal_resent_keeps_the_plan(room):
    navigator, robot = make(room)
    goal = Point(3.2, 2.3)
    navigator.send_goal(goal, robot.pose, 0.0)
    for k in range(30):
        robot.move(navigator.step(robot.pose, k * DT, [], False, False, robot.v, robot.w))
    path, index = navigator.path, navigator.index
    assert navigator.status == GoalStatus.ACTIVE and navigator.plans == 1 and index > 0
    navigator.send_goal(Point(3.2, 2.3), robot.pose, 3.0)
    assert navigator.status == GoalStatus.ACTIVE
    assert navigator.path is path and navigator.index == index
    navigator.step(robot.pose, 3.0, [], False)
    assert navigator.plans == 1
    # a different goal is planned anew
    navigator.send_goal(Point(1.0, 2.5), robot.pose, 3.1)
    assert navigator.status == GoalStatus.PENDING
    navigator.step(robot.pose, 3.1, [], False)
    assert navigator.status == GoalStatus.ACTIVE and navigator.plans == 2


def test_an_aborted_goal_resent_is_tried_again(room):
    navigator, robot = make(room)
    navigator.send_goal(Point(2.0, 0.05), robot.pose, 0.0)
    navigator.step(robot.pose, 0.0, [], False)
    assert navigator.status == GoalStatus.ABORTED
    navigator.send_goal(Point(2.0, 0.05), robot.pose, 1.0)
    assert navigator.status == GoalStatus.PENDING


def test_cancel_clears_the_goal(room):
    navigator, robot = make(room)
    navigator.send_goal(Point(3.2, 2.3), robot.pose, 0.0)
    navigator.step(robot.pose, 0.0, [], False)
    navigator.cancel()
    assert navigator.status == GoalStatus.NONE and navigator.goal is None
    command = navigator.step(robot.pose, 0.1, [], False)
    assert command.stop and command.v == 0.0 and command.w == 0.0
    assert navigator.status == GoalStatus.NONE


def test_a_newly_mapped_wall_on_the_path_triggers_a_replan(room):
    grid, spec = room
    navigator, robot = make(room)
    navigator.send_goal(Point(3.2, 0.5), robot.pose, 0.0)
    navigator.step(robot.pose, 0.0, [], False)
    assert navigator.plans == 1
    # a new wall across the path's middle, leaving a way round to the north
    blocked = grid.copy()
    blocked[1:20, 20] = OCCUPIED
    navigator.update_map(blocked)
    navigator.step(robot.pose, 0.1, [], False)
    assert navigator.plans == 2 and navigator.status == GoalStatus.ACTIVE
    cells = navigator.path_cells[1:]
    assert np.isfinite(costmap(blocked, spec.resolution, ROBOT.radius, NAV)[cells[:, 0],
                                                                           cells[:, 1]]).all()
    # the same map again, which the new path avoids, causes no replan
    navigator.update_map(blocked)
    navigator.step(robot.pose, 0.2, [], False)
    assert navigator.plans == 2


def test_unknown_space_is_traversable(room):
    grid, spec = room
    unknown = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    navigator = Navigator(spec, ROBOT, NAV)
    navigator.update_map(unknown)
    navigator.send_goal(Point(3.2, 2.3), Pose(0.5, 0.5, 0.0), 0.0)
    navigator.step(Pose(0.5, 0.5, 0.0), 0.0, [], False)
    assert navigator.status == GoalStatus.ACTIVE


@pytest.mark.parametrize("seed", range(6))
def test_the_global_costmap_kept_up_to_date_by_scans_equals_one_built_anew(seed):
    # scans mark and clear the laser layer near the robot; the navigator then recomputes its
    # global costmap only near them: it must equal the costmap of a navigator building it whole
    from mrexplore.grid import GridSpec

    rng = np.random.default_rng(seed)
    spec = GridSpec(rows=240, cols=260, resolution=0.05, origin_x=-6.0, origin_y=-5.0)
    grid = np.where(rng.random(spec.shape) < 0.003, OCCUPIED, 0).astype(np.int8)
    grid[rng.random(spec.shape) < 0.05] = UNKNOWN
    kept = Navigator(spec, ROBOT, NAV)
    kept.update_map(grid)
    kept._costmap(spec)  # built whole once
    for _ in range(int(rng.integers(1, 5))):
        sensor = (float(rng.uniform(-6.0, 7.0)), float(rng.uniform(-5.0, 7.0)))
        angles = rng.uniform(-np.pi, np.pi, 200)
        ranges = rng.uniform(0.2, 5.0, 200)
        points = np.stack([sensor[0] + ranges * np.cos(angles), sensor[1] + ranges * np.sin(angles)], 1)
        kept.observe(Pose(*sensor, 0.0), sensor, points, np.ones(200, dtype=bool))
        if rng.random() < 0.5:
            kept._costmap(spec)  # sometimes a plan in between
    anew = Navigator(spec, ROBOT, NAV)
    anew.update_map(grid)
    anew.laser[...] = kept.laser
    got, want = kept._costmap(spec), anew._costmap(spec)
    assert np.array_equal(got, want)
    assert np.any(kept.laser)  # the scans marked something


@pytest.mark.parametrize("seed", range(6))
def test_the_global_costmap_kept_across_new_maps_and_plans_equals_one_built_anew(seed):
    # new static maps (changed in a few boxes, or not at all), scans and plans from inside a
    # lethal zone in any order: the costmap brought up to date where the grids differ, and put
    # back after each plan's footprint edit, must equal the costmap of a navigator building it whole
    from mrexplore.grid import GridSpec

    rng = np.random.default_rng(seed)
    spec = GridSpec(rows=200, cols=230, resolution=0.05, origin_x=-5.0, origin_y=-4.0)
    grid = np.where(rng.random(spec.shape) < 0.003, OCCUPIED, 0).astype(np.int8)
    grid[rng.random(spec.shape) < 0.05] = UNKNOWN
    kept = Navigator(spec, ROBOT, dataclasses.replace(NAV, controller="rollout"))
    kept.update_map(grid)
    kept._costmap(spec)
    for _ in range(int(rng.integers(3, 8))):
        event = rng.integers(0, 3)
        if event == 0:  # a new map: the old one edited in up to 3 boxes (maybe none)
            grid = grid.copy()
            for _ in range(int(rng.integers(0, 4))):
                r, c = int(rng.integers(0, spec.rows)), int(rng.integers(0, spec.cols))
                h, w = int(rng.integers(1, 30)), int(rng.integers(1, 30))
                grid[r:r + h, c:c + w] = rng.choice(np.array([0, OCCUPIED, UNKNOWN], dtype=np.int8))
            kept.update_map(grid)
        elif event == 1:  # a scan
            sensor = (float(rng.uniform(-5.0, 6.0)), float(rng.uniform(-4.0, 6.0)))
            angles = rng.uniform(-np.pi, np.pi, 100)
            ranges = rng.uniform(0.2, 4.0, 100)
            points = np.stack([sensor[0] + ranges * np.cos(angles),
                               sensor[1] + ranges * np.sin(angles)], 1)
            kept.observe(Pose(*sensor, 0.0), sensor, points, np.ones(100, dtype=bool))
        else:  # a plan from beside a wall (its footprint window holds lethal cells)
            r, c = map(int, np.argwhere(grid == OCCUPIED)[int(rng.integers(0, (grid == OCCUPIED).sum()))])
            x, y = spec.point_of(r, min(c + 2, spec.cols - 1))
            kept.send_goal(Point(float(rng.uniform(-4.0, 6.0)), float(rng.uniform(-3.0, 5.0))),
                           Pose(float(x), float(y), 0.0), 0.0)
            kept._plan(Pose(float(x), float(y), 0.0), [])
        anew = Navigator(spec, ROBOT, NAV)
        anew.update_map(grid)
        anew.laser[...] = kept.laser
        assert np.array_equal(kept._costmap(spec), anew._costmap(spec))
