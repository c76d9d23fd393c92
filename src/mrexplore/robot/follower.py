"""A pure-pursuit path follower (``nav.controller: follower``): the controller mrexplore used before
the trajectory rollout, kept for speed studies. It is not the seed's: it couples speed to the heading
error and turns on the spot for large errors, which no ROS local planner does.

Its speed ramps at the rollout's effective acceleration (``acc_lim_x * sim_time`` per controller
cycle, :func:`effective_acceleration`), since the body applies commands at once (Gazebo's kobuki).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mrexplore.config import LocalPlannerConfig, NavConfig, RobotConfig
from mrexplore.grid import Point, Pose

_TURN_GAIN = 1.5  # [1/s] heading error -> turn rate while driving
_WINDOW = 30  # path points searched ahead for the nearest one (bounded work per step)


@dataclass(frozen=True)
class Command:
    """Velocity command [m/s], [rad/s]; ``stop`` zeroes the robot's speed at once (move_base's
    zero twist when it has no valid trajectory or has arrived)."""

    v: float
    w: float
    stop: bool = False


STOP = Command(0.0, 0.0, True)


def wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def effective_acceleration(local: LocalPlannerConfig) -> float:
    """[m/s^2] TrajectoryPlanner without DWA widens the vx window by ``acc_lim_x * sim_time`` every
    controller cycle (createTrajectories), so in effect ``acc_lim_x * sim_time * frequency``."""
    span = local.sim_period if local.dwa else local.sim_time
    return local.acc_lim_x * span * local.controller_frequency


def follow(path: np.ndarray, index: int, pose: Pose, goal: Point, v_now: float, dt: float,
           robot: RobotConfig, nav: NavConfig, accel: float, lookahead: float) -> tuple[Command, int]:
    """One follower command toward a carrot on ``path`` (n, 2) [m]; returns it and the new index.

    Args:
        path: the plan's points [m]; ``index``: the point reached so far (never goes back).
        pose: the robot's pose; ``goal``: the plan's goal; ``v_now``: its speed [m/s].
        dt: [s] until the next command; ``accel``: [m/s^2] speed ramp.
        lookahead: carrot distance [m] (one cell after a bump, so it does not cut the corner).
    """
    # 1. advance along the path to the point nearest the robot (never backwards)
    ahead = path[index:index + _WINDOW]
    d2 = (ahead[:, 0] - pose.x) ** 2 + (ahead[:, 1] - pose.y) ** 2
    index += int(np.argmin(d2))
    # 2. carrot: the first point at least `lookahead` away, else the path's end
    rest = path[index:]
    far = np.nonzero(np.hypot(rest[:, 0] - pose.x, rest[:, 1] - pose.y) >= lookahead)[0]
    carrot = rest[far[0]] if far.size else rest[-1]
    error = wrap(math.atan2(carrot[1] - pose.y, carrot[0] - pose.x) - pose.yaw)
    if abs(error) > nav.turn_in_place:
        w = math.copysign(min(robot.w_max, max(robot.w_min_in_place, _TURN_GAIN * abs(error))), error)
        return Command(0.0, w, True), index
    w = max(-robot.w_max, min(robot.w_max, _TURN_GAIN * error))
    to_goal = math.hypot(goal.x - pose.x, goal.y - pose.y) - nav.goal_tolerance
    brake = math.sqrt(2.0 * accel * max(to_goal, 0.0))
    v = robot.v_max * (1.0 - abs(error) / nav.turn_in_place)
    v = max(robot.v_min, min(v, brake + robot.v_min, max(v_now, 0.0) + accel * dt))
    return Command(v, w, False), index
