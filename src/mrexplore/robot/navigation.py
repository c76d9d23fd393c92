"""Per-robot navigation, like the seed's move_base: a global plan (navfn-like Dijkstra) on the robot's
own published map plus the laser obstacles of its global costmap, a local controller, move_base's
supervision and the goal statuses an action client sees.

Controllers (``nav.controller``): ``rollout``, TrajectoryPlannerROS on a rolling local costmap from
the robot's own scans (:mod:`mrexplore.robot.local_planner`), as the seed ran; ``follower``, the
earlier pure-pursuit follower (:mod:`mrexplore.robot.follower`), kept for speed studies.

Supervision with ``rollout`` (move_base.cpp ``executeCycle`` / ``planThread``, recoveries off):
a new goal is PENDING until the next navigation step, then ACTIVE. The controller runs at
``local.controller_frequency``; between cycles the last command holds. PLANNING: a failed plan is
retried every cycle and the goal ABORTED once ``planner_patience`` has passed since planning began.
CONTROLLING: goal reached -> SUCCEEDED; no ``oscillation_distance`` moved in ``oscillation_timeout``
-> ABORTED; no valid velocity command -> zero velocity and a new plan, or ABORTED once
``controller_patience`` has passed since the last valid command. With ``planner_frequency`` 0 (the
seed's) the plan is made once per goal and again only when the controller fails. A goal replaced by
another or cancelled while under way ends PREEMPTED (kept in :attr:`Navigator.results`). A goal
sent again while the robot has it is a new goal on the same action, as move_base takes every
``sendGoal`` (SimpleActionServer preempts the current goal for it, executeCb starts over): the
previous one ends PREEMPTED, the plan is made anew and the planner patience, controller patience
and oscillation clocks restart. The seed's CFE re-sends its goal every iteration (Planner.cpp:
117-124) and rrt_exploration's assigner sends each assignment (functions.py:68), so a robot that
keeps getting its goal never reaches the oscillation abort, and an aborted goal sent again is
tried again.

The global plan runs on the robot's own published map (its own extent and origin, a sub-grid of
the world lattice) grown to cover the robot and the goal with a margin: the seed's global
costmap is a 100 m x 100 m rolling window (global_costmap_params.yaml) in which cells beyond the
map are unknown, and unknown costs like free (``nav.unknown_cost``). The laser obstacle layer is
kept on the canvas the robot's scans can reach (the world grid given to :class:`Navigator`).

With ``follower`` the earlier rules hold: replan when a newly published map blocks the path, replan
around teammates after ``blocked_replan`` s held up, back off after a bump, ABORTED without a plan or
without progress (the oscillation rule, its clock kept across goal changes).
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore import _rollout
from mrexplore.config import LocalPlannerConfig, NavConfig, RobotConfig
from mrexplore.grid import OCCUPIED, UNKNOWN, GridSpec, Point, Pose
from mrexplore.robot.follower import STOP, Command, effective_acceleration, follow, wrap
from mrexplore.robot.local_costmap import LETHAL, LocalCostmap
from mrexplore.robot.local_planner import TrajectoryPlanner
from mrexplore.robot.mapping import snapped_box
from mrexplore.robot.merge import lattice_offset, overlap, paste, union_spec
from mrexplore.robot.planning import changed_box, costmap, plan, update_costmap
from mrexplore.robot.status import GoalStatus

__all__ = ["STOP", "Command", "Navigator", "wrap"]

_TIGHT_TIME = 1.0  # [s] of cell-by-cell path following after a refused move (follower)
_EPS = 1e-9  # [s] slack on rate comparisons of sums of dt
UNDER_WAY = (GoalStatus.PENDING, GoalStatus.ACTIVE)


class Navigator:
    """One robot's navigation stack (move_base with its two costmaps and a local controller)."""

    def __init__(self, spec: GridSpec, robot: RobotConfig, nav: NavConfig,
                 local: LocalPlannerConfig | None = None, dt: float = 0.1):
        """``spec``: the canvas of the laser obstacle layer (every cell the laser can reach) and
        the lattice of the robot's maps; a published map may have any extent on it."""
        self.spec = spec
        self.robot = robot
        self.nav = nav
        self.local = local or LocalPlannerConfig()
        self.dt = dt
        self.goal: Point | None = None
        self.status = GoalStatus.NONE
        self.results: list[tuple[Point, GoalStatus]] = []  # each finished goal's final status
        self.map: np.ndarray | None = None
        self.map_spec: GridSpec = spec  # geometry of ``map``
        self.cost: np.ndarray | None = None
        self.cost_spec: GridSpec | None = None  # geometry of ``cost``
        # the box (x0, y0, x1, y1) [m] where laser scans changed the obstacle layer since ``cost``
        # was built (None: nowhere); after a new static map (``map_changed``) the grid ``cost``
        # was built from (``cost_grid``) is compared with the new one instead
        self.cost_dirty: tuple[float, float, float, float] | None = None
        self.map_changed = False
        self.cost_grid: np.ndarray | None = None
        self.plan_spec: GridSpec = spec  # geometry of ``path_cells``
        # cells whose centre lies within (radius + res / 2) of a cell centre: a wall there is lethal
        reach = int(math.ceil(robot.radius / spec.resolution + 0.5))
        dr, dc = np.mgrid[-reach:reach + 1, -reach:reach + 1]
        near = np.hypot(dr, dc) * spec.resolution < robot.radius + spec.resolution / 2.0
        self._lethal_offsets = np.stack([dr[near], dc[near]], axis=1)
        # the global costmap's obstacle layer (laser marks and clears over the static map)
        self.laser = np.zeros(spec.shape, dtype=np.uint8)
        self.local_costmap = LocalCostmap(self.local)
        self.planner = TrajectoryPlanner(self.local)
        self.path: np.ndarray | None = None  # (n, 2) points [m]
        self.path_cells: np.ndarray | None = None  # (n, 2) cells
        self.index = 0
        self.needs_plan = False
        self.anchor: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y, t of the oscillation check
        self.planning = False  # move_base state PLANNING (else CONTROLLING) while under way
        self.last_plan = 0.0  # [s] move_base last_valid_plan_
        self.last_control = 0.0  # [s] move_base last_valid_control_
        self.next_cycle = -math.inf  # [s] next controller cycle
        self.next_replan = math.inf  # [s] next periodic replan (planner_frequency > 0)
        self.command = STOP  # held between controller cycles
        self.blocked_since: float | None = None
        self.avoid_until = -math.inf  # plan around teammates until then (follower, after a hold-up)
        self.tight_until = -math.inf  # follow the path cell by cell until then (follower, after a bump)
        self.escape_until = -math.inf  # back off until then (follower, after a bump)
        self._escaping = False
        self.plans = 0  # plans made so far (a count for tests and diagnostics)
        self.unreachable = 0  # goals aborted because no plan reached them

    @property
    def rollout(self) -> bool:
        return self.nav.controller == "rollout"

    # -- goals -------------------------------------------------------------------------------
    def send_goal(self, goal: Point, pose: Pose, t: float) -> None:
        """Take a new goal (the one under way ends PREEMPTED).

        With ``rollout`` (move_base) the goal the robot already has, sent again, is a new goal
        too: it starts over (replan, patience and oscillation clocks reset). With ``follower``
        the same goal again keeps the plan.
        """
        if (not self.rollout and goal == self.goal
                and self.status in (*UNDER_WAY, GoalStatus.SUCCEEDED)):
            return
        under_way = self.status in UNDER_WAY
        if under_way and self.goal is not None:
            self.results.append((self.goal, GoalStatus.PREEMPTED))
        if self.rollout or not under_way:
            self.anchor = (pose.x, pose.y, t)  # move_base resets the oscillation clock per goal
        self.goal = goal
        self.status = GoalStatus.PENDING
        self.path = None
        self.needs_plan = True

    def cancel(self) -> None:
        if self.status in UNDER_WAY and self.goal is not None:
            self.results.append((self.goal, GoalStatus.PREEMPTED))
        self.goal = None
        self.status = GoalStatus.NONE
        self.path = None
        self.needs_plan = False
        self.command = STOP

    def _finish(self, status: GoalStatus) -> Command:
        assert self.goal is not None
        self.status = status
        self.results.append((self.goal, status))
        self.command = STOP
        return STOP

    # -- maps and scans ----------------------------------------------------------------------
    def update_map(self, published: np.ndarray, spec: GridSpec | None = None) -> None:
        """A newly published own map (the global costmap's static layer) of geometry ``spec``
        (default: the canvas). The follower replans if it makes the remaining path lethal;
        move_base (planner_frequency 0) does not."""
        self.map = published
        self.map_spec = self.spec if spec is None else spec
        self.map_changed = True  # the costmap is brought up to date where the grid changed
        if (not self.rollout and self.status == GoalStatus.ACTIVE and self.path_cells is not None
                and self._lethal_on(self.path_cells[self.index:])):
            self.needs_plan = True

    def observe(self, pose: Pose, sensor: tuple[float, float], points: np.ndarray,
                valid: np.ndarray) -> None:
        """One laser scan for both costmaps' obstacle layers (marking within obstacle_range,
        clearing along each beam within raytrace_range), as costmap_2d's ObstacleLayer.

        Args:
            pose: the robot's pose; ``sensor``: the laser's origin (x, y) [m].
            points: float64 (n, 2) beam end points [m]; ``valid``: bool (n,), False for no return.
        """
        pts = np.ascontiguousarray(np.compress(valid, points, axis=0), dtype=np.float64)  # = points[valid]
        if self.rollout:
            self.local_costmap.update(pose, sensor, pts)
        s, cfg = self.spec, self.local
        _rollout.update_obstacles(self.laser, s.origin_x, s.origin_y, s.resolution, float(sensor[0]),
                                  float(sensor[1]), pts, cfg.obstacle_range, cfg.raytrace_range)
        if self.cost is not None:  # marking and clearing stay within their ranges of the sensor
            reach = max(cfg.obstacle_range, cfg.raytrace_range) + 2.0 * s.resolution
            box = (sensor[0] - reach, sensor[1] - reach, sensor[0] + reach, sensor[1] + reach)
            d = self.cost_dirty
            self.cost_dirty = box if d is None else (min(d[0], box[0]), min(d[1], box[1]),
                                                     max(d[2], box[2]), max(d[3], box[3]))

    def _lethal_on(self, cells: np.ndarray) -> bool:
        """True if any of ``cells`` (n, 2) of the plan's grid lies closer than the robot radius to
        a mapped wall."""
        assert self.map is not None
        shift = lattice_offset(self.plan_spec, self.map_spec)
        assert shift is not None
        rows = cells[:, :1] + shift[0] + self._lethal_offsets[:, 0]
        cols = cells[:, 1:] + shift[1] + self._lethal_offsets[:, 1]
        m = self.map_spec
        inside = (rows >= 0) & (rows < m.rows) & (cols >= 0) & (cols < m.cols)
        values = self.map[np.where(inside, rows, 0), np.where(inside, cols, 0)]
        return bool(np.any(inside & (values == OCCUPIED)))

    def _plan_grid(self, pose: Pose) -> GridSpec:
        """The planner's grid: the own map's extent, grown to hold the robot and the goal with
        the inflation margin around them (the rolling window reaches past the map)."""
        assert self.goal is not None
        pad = (self.nav.inflation_radius + self.robot.radius) + 2.0 * self.spec.resolution
        boxes = [self.map_spec]
        for x, y in ((pose.x, pose.y), (self.goal.x, self.goal.y)):
            if not self.map_spec.contains_point(x, y):
                boxes.append(snapped_box(self.map_spec, x - pad, y - pad, x + pad, y + pad))
        return boxes[0] if len(boxes) == 1 else union_spec(boxes)

    def _costmap(self, spec: GridSpec) -> np.ndarray:
        """The global costmap on ``spec``: static layer (own map, unknown beyond it) with the laser
        obstacle layer, inflated. On the grid it was last built on, only the cells within the
        inflation's reach of what changed since are computed again: the box that laser scans
        changed, or after a new static map the box where the two grids differ
        (:func:`mrexplore.robot.planning.update_costmap`: the same values)."""
        kept = self.cost is not None and self.cost_spec == spec
        if kept and self.cost_dirty is None and not self.map_changed:
            assert self.cost is not None
            return self.cost
        assert self.map is not None
        grid = self.map if spec == self.map_spec else paste(self.map, self.map_spec, spec, UNKNOWN)
        shared = overlap(self.spec, spec)
        if shared is not None:
            marked = self.laser[shared[1]] == LETHAL
            if marked.any():
                grid = grid.copy() if grid is self.map else grid
                grid[shared[0]][marked] = OCCUPIED
        if kept:
            assert self.cost is not None
            box = self._changed_box(spec, grid)
            if box is not None:  # (nobody else holds ``cost``: _plan edits copies)
                self.cost = update_costmap(self.cost, grid, spec.resolution, self.robot.radius,
                                           self.nav, *box, in_place=True)
        else:
            self.cost = costmap(grid, spec.resolution, self.robot.radius, self.nav)
            self.cost_spec = spec
        self.cost_grid = grid.copy() if grid is self.map else grid  # the map may be edited later
        self.cost_dirty = None
        self.map_changed = False
        return self.cost

    def _changed_box(self, spec: GridSpec, grid: np.ndarray
                     ) -> tuple[tuple[int, int], tuple[int, int]] | None:
        """The cells (rows, cols) of ``grid`` on ``spec`` that may differ from ``cost_grid``."""
        if self.map_changed:
            assert self.cost_grid is not None
            return changed_box(self.cost_grid, grid)
        assert self.cost_dirty is not None
        x0, y0, x1, y1 = self.cost_dirty
        r0, c0 = spec.cell_of(x0, y0)
        r1, c1 = spec.cell_of(x1, y1)
        return (r0, r1), (c0, c1)

    def _plan(self, pose: Pose, teammates: list[tuple[float, float]]) -> bool:
        assert self.goal is not None
        spec = self._plan_grid(pose)
        start = spec.cell_of(pose.x, pose.y)
        goal = spec.cell_of(self.goal.x, self.goal.y)
        cost = self._costmap(spec)
        reach = int(math.ceil((self.robot.radius + spec.resolution) / spec.resolution))
        window = cost[max(start[0] - reach, 0):start[0] + reach + 1,
                      max(start[1] - reach, 0):start[1] + reach + 1]
        kept = None  # the kept costmap's footprint window, while this plan edits it in place
        if teammates:
            cost = cost.copy()
            self._free_footprint(cost, start, reach)
            for x, y in teammates:
                self._mark_disc(cost, spec, x, y, 2.0 * self.robot.radius)
        elif not np.all(np.isfinite(window)):
            kept = window.copy()
            self._free_footprint(cost, start, reach)
        self.plans += 1
        try:
            cells = plan(cost, start, goal)
        finally:
            if kept is not None:
                window[...] = kept
        if cells is None:
            return False
        xs, ys = spec.point_of(cells[:, 0], cells[:, 1])
        path = np.stack([xs, ys], axis=1)
        path[-1] = (self.goal.x, self.goal.y)
        self.path, self.path_cells, self.index, self.plan_spec = path, cells, 0, spec
        return True

    def _free_footprint(self, cost: np.ndarray, start: tuple[int, int], reach: int) -> None:
        """Let the robot leave the lethal zone it stands in (costmap_2d clears the footprint)."""
        r0, c0 = max(start[0] - reach, 0), max(start[1] - reach, 0)
        window = cost[r0:start[0] + reach + 1, c0:start[1] + reach + 1]
        window[~np.isfinite(window)] = self.nav.unknown_cost

    @staticmethod
    def _mark_disc(cost: np.ndarray, spec: GridSpec, x: float, y: float, radius: float) -> None:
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
             blocked_by_robot: bool, bumped: bool = False, v: float = 0.0, w: float = 0.0) -> Command:
        """The velocity command for this step; updates the goal status.

        Args:
            pose: the robot's pose; ``t``: simulated time [s].
            teammates: the other robots' positions (x, y) [m] (the follower plans around them).
            blocked_by_robot / bumped: the last move was refused because of a teammate / a wall.
            v, w: the robot's measured velocities [m/s], [rad/s] (odometry).
        """
        if self.rollout:
            return self._step_rollout(pose, t, v, w)
        return self._step_follower(pose, t, teammates, blocked_by_robot, bumped, v)

    def _step_rollout(self, pose: Pose, t: float, v: float, w: float) -> Command:
        if self.status not in UNDER_WAY or self.goal is None:
            return STOP
        if self.status == GoalStatus.PENDING:  # executeCb: the goal is taken, state PLANNING
            self.status = GoalStatus.ACTIVE
            self.planning = True
            self.last_plan = self.last_control = t
            self.next_cycle = t
        if t + _EPS < self.next_cycle:
            return self.command
        self.next_cycle = t + self.local.sim_period
        self.command = self._cycle(pose, t, v, w)
        return self.command

    def _cycle(self, pose: Pose, t: float, v: float, w: float) -> Command:
        """One move_base control cycle (executeCycle with an immediate planner thread)."""
        nav = self.nav
        ax, ay, _ = self.anchor
        if math.hypot(pose.x - ax, pose.y - ay) >= nav.oscillation_distance:
            self.anchor = (pose.x, pose.y, t)
        if not self.planning and t >= self.next_replan - _EPS:
            self.planning, self.last_plan = True, t
        if self.planning:
            if not self._plan(pose, []):
                if t - self.last_plan > nav.planner_patience:
                    self.unreachable += 1
                    return self._finish(GoalStatus.ABORTED)
                return STOP
            assert self.path is not None
            self.planning = False
            self.planner.set_plan(self.path)
            self.next_replan = t + 1.0 / nav.planner_frequency if nav.planner_frequency > 0 else math.inf
        if self.planner.is_goal_reached():
            return self._finish(GoalStatus.SUCCEEDED)
        if nav.oscillation_timeout > 0 and t - self.anchor[2] > nav.oscillation_timeout:
            return self._finish(GoalStatus.ABORTED)
        cmd = self.planner.compute_velocity_commands(pose, v, w, self.local_costmap)
        if cmd.ok:
            self.last_control = t
            return Command(cmd.v, cmd.w, False)
        if t - self.last_control > nav.controller_patience:
            return self._finish(GoalStatus.ABORTED)
        self.planning, self.last_plan = True, t  # zero velocity and a new plan
        return STOP

    def _step_follower(self, pose: Pose, t: float, teammates: list[tuple[float, float]],
                       blocked_by_robot: bool, bumped: bool, v: float) -> Command:
        if bumped or blocked_by_robot:
            self.tight_until = t + _TIGHT_TIME
        if bumped:
            # base_local_planner's escape: back off at escape_vel, unless backing off bumped too
            self.escape_until = t if self._escaping else t + self.nav.escape_time
        if self.status not in UNDER_WAY or self.goal is None:
            return STOP
        if math.hypot(self.goal.x - pose.x, self.goal.y - pose.y) <= self.nav.goal_tolerance:
            return self._finish(GoalStatus.SUCCEEDED)
        if self._timed_out(pose, t):
            return self._finish(GoalStatus.ABORTED)
        replan_around = self._held_up(t, blocked_by_robot)
        if self.needs_plan or replan_around:
            self.needs_plan = False
            avoid = replan_around or t < self.avoid_until
            if not self._plan(pose, teammates if avoid else []):
                self.unreachable += 1
                return self._finish(GoalStatus.ABORTED)
            self.status = GoalStatus.ACTIVE
        self._escaping = t < self.escape_until
        if self._escaping:
            return Command(self.nav.escape_vel, 0.0, False)
        assert self.path is not None
        lookahead = self.spec.resolution if t < self.tight_until else self.nav.lookahead
        command, self.index = follow(self.path, self.index, pose, self.goal, v, self.dt, self.robot,
                                     self.nav, effective_acceleration(self.local), lookahead)
        return command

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
        if math.hypot(pose.x - ax, pose.y - ay) >= self.nav.oscillation_distance:
            self.anchor = (pose.x, pose.y, t)
            return False
        return t - at >= self.nav.oscillation_timeout
