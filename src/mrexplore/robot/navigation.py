"""Per-robot navigation, like move_base: a global plan on the robot's own map, a path follower, and
goal statuses that strategies read.

Status life cycle: a new goal is PENDING until the next navigation step plans it; with a path it is
ACTIVE; within ``goal_tolerance`` it is SUCCEEDED and the robot stops; with no plan, or with less than
``progress_distance`` moved in ``progress_timeout`` (move_base's oscillation timeout, recoveries off),
it is ABORTED and the robot stops. The plan is redone when the goal changes and when a newly
published map blocks the remaining path. A robot held up by a teammate for ``blocked_replan``
seconds replans with the teammates' discs marked lethal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mrexplore.config import NavConfig, RobotConfig
from mrexplore.grid import OCCUPIED, GridSpec, Point, Pose
from mrexplore.robot.planning import costmap, plan
from mrexplore.robot.status import GoalStatus

_TURN_GAIN = 1.5  # [1/s] heading error -> turn rate while driving
_TIGHT_TIME = 1.0  # [s] of cell-by-cell path following after a refused move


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


class Navigator:
    """One robot's navigation stack."""

    def __init__(self, spec: GridSpec, robot: RobotConfig, nav: NavConfig):
        self.spec = spec
        self.robot = robot
        self.nav = nav
        self.goal: Point | None = None
        self.status = GoalStatus.NONE
        self.map: np.ndarray | None = None
        self.cost: np.ndarray | None = None
        # cells whose centre lies within (radius + res / 2) of a cell centre: a wall there is lethal
        reach = int(math.ceil(robot.radius / spec.resolution + 0.5))
        dr, dc = np.mgrid[-reach:reach + 1, -reach:reach + 1]
        near = np.hypot(dr, dc) * spec.resolution < robot.radius + spec.resolution / 2.0
        self._lethal_offsets = np.stack([dr[near], dc[near]], axis=1)
        self.path: np.ndarray | None = None  # (n, 2) points [m]
        self.path_cells: np.ndarray | None = None  # (n, 2) cells
        self.index = 0
        self.needs_plan = False
        self.anchor: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y, t of progress check
        self.blocked_since: float | None = None
        self.avoid_until = -math.inf  # plan around teammates until then (after a hold-up)
        self.tight_until = -math.inf  # follow the path cell by cell until then (after a bump)
        self.escape_until = -math.inf  # back off until then (after a bump)
        self._escaping = False
        self.plans = 0  # plans made so far (a count for tests and diagnostics)
        self.unreachable = 0  # goals aborted because no plan reached them

    # -- goals -------------------------------------------------------------------------------
    def send_goal(self, goal: Point, pose: Pose, t: float) -> None:
        """Take a new goal; the same goal again keeps the current plan."""
        if goal == self.goal and self.status in (GoalStatus.PENDING, GoalStatus.ACTIVE,
                                                  GoalStatus.SUCCEEDED):
            return
        if self.status not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
            self.anchor = (pose.x, pose.y, t)  # a goal changed under way keeps the clock
        self.goal = goal
        self.status = GoalStatus.PENDING
        self.path = None
        self.needs_plan = True

    def cancel(self) -> None:
        self.goal = None
        self.status = GoalStatus.NONE
        self.path = None
        self.needs_plan = False

    # -- maps --------------------------------------------------------------------------------
    def update_map(self, published: np.ndarray) -> None:
        """A newly published own map; replan if it makes the remaining path lethal.

        The full costmap is built only when a plan is needed.
        """
        self.map = published
        self.cost = None
        if (self.status == GoalStatus.ACTIVE and self.path_cells is not None
                and self._lethal_on(self.path_cells[self.index:])):
            self.needs_plan = True

    def _lethal_on(self, cells: np.ndarray) -> bool:
        """True if any of ``cells`` (n, 2) lies closer than the robot radius to a mapped wall."""
        assert self.map is not None
        rows = cells[:, :1] + self._lethal_offsets[:, 0]
        cols = cells[:, 1:] + self._lethal_offsets[:, 1]
        inside = (rows >= 0) & (rows < self.spec.rows) & (cols >= 0) & (cols < self.spec.cols)
        values = self.map[np.where(inside, rows, 0), np.where(inside, cols, 0)]
        return bool(np.any(inside & (values == OCCUPIED)))

    def _costmap(self) -> np.ndarray:
        if self.cost is None:
            assert self.map is not None
            self.cost = costmap(self.map, self.spec.resolution, self.robot.radius, self.nav)
        return self.cost

    def _plan(self, pose: Pose, teammates: list[tuple[float, float]]) -> bool:
        assert self.goal is not None
        spec = self.spec
        start = spec.cell_of(pose.x, pose.y)
        goal = spec.cell_of(self.goal.x, self.goal.y)
        cost = self._costmap()
        reach = int(math.ceil((self.robot.radius + spec.resolution) / spec.resolution))
        window = cost[max(start[0] - reach, 0):start[0] + reach + 1,
                      max(start[1] - reach, 0):start[1] + reach + 1]
        if teammates or not np.all(np.isfinite(window)):
            cost = cost.copy()
            self._free_footprint(cost, start, reach)
            for x, y in teammates:
                self._mark_disc(cost, x, y, 2.0 * self.robot.radius)
        self.plans += 1
        cells = plan(cost, start, goal)
        if cells is None:
            return False
        xs, ys = spec.point_of(cells[:, 0], cells[:, 1])
        path = np.stack([xs, ys], axis=1)
        path[-1] = (self.goal.x, self.goal.y)
        self.path, self.path_cells, self.index = path, cells, 0
        return True

    def _free_footprint(self, cost: np.ndarray, start: tuple[int, int], reach: int) -> None:
        """Let the robot leave the lethal zone it stands in (costmap_2d clears the footprint)."""
        r0, c0 = max(start[0] - reach, 0), max(start[1] - reach, 0)
        window = cost[r0:start[0] + reach + 1, c0:start[1] + reach + 1]
        window[~np.isfinite(window)] = self.nav.unknown_cost

    def _mark_disc(self, cost: np.ndarray, x: float, y: float, radius: float) -> None:
        spec = self.spec
        r_lo, c_lo = spec.cell_of(x - radius, y - radius)
        r_hi, c_hi = spec.cell_of(x + radius, y + radius)
        r_lo, c_lo = max(r_lo, 0), max(c_lo, 0)
        r_hi, c_hi = min(r_hi, spec.rows - 1), min(c_hi, spec.cols - 1)
        if r_hi < r_lo or c_hi < c_lo:
            return
        rows, cols = np.mgrid[r_lo:r_hi + 1, c_lo:c_hi + 1]
        px, py = spec.point_of(rows, cols)
        window = cost[r_lo:r_hi + 1, c_lo:c_hi + 1]
        window[(px - x) ** 2 + (py - y) ** 2 <= radius**2] = np.inf

    # -- control -----------------------------------------------------------------------------
    def step(self, pose: Pose, t: float, teammates: list[tuple[float, float]],
             blocked_by_robot: bool, bumped: bool = False) -> Command:
        """The velocity command for this step; updates the goal status.

        ``blocked_by_robot``: the last move was refused because of a teammate; ``bumped``: it was
        refused because of a wall (the robot then follows its path cell by cell for a second).
        """
        if bumped or blocked_by_robot:
            self.tight_until = t + _TIGHT_TIME
        if bumped:
            # base_local_planner's escape: back off at escape_vel, unless backing off bumped too
            self.escape_until = t if self._escaping else t + self.nav.escape_time
        if self.status not in (GoalStatus.PENDING, GoalStatus.ACTIVE) or self.goal is None:
            return STOP
        if math.hypot(self.goal.x - pose.x, self.goal.y - pose.y) <= self.nav.goal_tolerance:
            self.status = GoalStatus.SUCCEEDED
            return STOP
        if self._timed_out(pose, t):
            self.status = GoalStatus.ABORTED
            return STOP
        replan_around = self._held_up(t, blocked_by_robot)
        if self.needs_plan or replan_around:
            self.needs_plan = False
            avoid = replan_around or t < self.avoid_until
            if not self._plan(pose, teammates if avoid else []):
                self.status = GoalStatus.ABORTED
                self.unreachable += 1
                return STOP
            self.status = GoalStatus.ACTIVE
        self._escaping = t < self.escape_until
        if self._escaping:
            return Command(self.nav.escape_vel, 0.0, False)
        return self._follow(pose, t < self.tight_until)

    def _held_up(self, t: float, blocked_by_robot: bool) -> bool:
        if not blocked_by_robot:
            self.blocked_since = None
            return False
        if self.blocked_since is None:
            self.blocked_since = t
        if t - self.blocked_since >= self.nav.blocked_replan:
            self.blocked_since = t
            self.avoid_until = t + self.nav.blocked_memory
            return True
        return False

    def _timed_out(self, pose: Pose, t: float) -> bool:
        ax, ay, at = self.anchor
        if math.hypot(pose.x - ax, pose.y - ay) >= self.nav.progress_distance:
            self.anchor = (pose.x, pose.y, t)
            return False
        return t - at >= self.nav.progress_timeout

    def _follow(self, pose: Pose, tight: bool) -> Command:
        assert self.path is not None
        path = self.path
        # 1. advance along the path to the point nearest the robot (never backwards)
        ahead = path[self.index:self.index + 30]
        d2 = (ahead[:, 0] - pose.x) ** 2 + (ahead[:, 1] - pose.y) ** 2
        self.index += int(np.argmin(d2))
        # 2. carrot: the first point at least `lookahead` away (the next cell after a bump, so
        #    the robot does not cut the corner it just hit), else the path's end
        rest = path[self.index:]
        lookahead = self.spec.resolution if tight else self.nav.lookahead
        far = np.nonzero(np.hypot(rest[:, 0] - pose.x, rest[:, 1] - pose.y) >= lookahead)[0]
        carrot = rest[far[0]] if far.size else rest[-1]
        error = wrap(math.atan2(carrot[1] - pose.y, carrot[0] - pose.x) - pose.yaw)
        robot = self.robot
        if abs(error) > self.nav.turn_in_place:
            w = math.copysign(min(robot.w_max, max(robot.w_min_in_place, _TURN_GAIN * abs(error))),
                              error)
            return Command(0.0, w, True)
        w = max(-robot.w_max, min(robot.w_max, _TURN_GAIN * error))
        assert self.goal is not None
        to_goal = math.hypot(self.goal.x - pose.x, self.goal.y - pose.y) - self.nav.goal_tolerance
        brake = math.sqrt(2.0 * robot.acc_lin * max(to_goal, 0.0))
        v = robot.v_max * (1.0 - abs(error) / self.nav.turn_in_place)
        v = max(robot.v_min, min(v, brake + robot.v_min))
        return Command(v, w, False)
