"""Local planner like ROS base_local_planner's TrajectoryPlannerROS (trajectory rollout, no DWA)
on a rolling-window local costmap like costmap_2d's (obstacle layer + inflation layer).

Method: Gerkey & Konolige, "Planning and Control in Unstructured Terrain" (2008) trajectory
rollout, as implemented in ``base_local_planner/src/trajectory_planner.cpp`` and
``trajectory_planner_ros.cpp`` (ros-planning/navigation, noetic). Every default is the seed
thesis' set-up (mrs_env_simulator ``config/param/*.yaml``, ``launch/includes/navigation.launch``),
with the values that the YAML leaves out taken from ``cfg/BaseLocalPlanner.cfg``: the
dynamic_reconfigure server applies its defaults at start-up over what ``initialize`` read.
Its costmap is :mod:`mrexplore.robot.local_costmap`. ``docs/local_planner.md`` lists each
value's source and what is simplified.

Frames: world frame (metres, yaw counter-clockwise from +x), as :mod:`mrexplore.grid`. Costmap
values are costmap_2d's: 0 free, 1..252 inflated, 253 inscribed, 254 lethal.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from mrexplore import _rollout
from mrexplore.config import LocalPlannerConfig
from mrexplore.grid import Pose
from mrexplore.robot.local_costmap import LocalCostmap

# TrajectoryPlannerROS::initialize: rot_stopped_velocity_ / trans_stopped_velocity_ (hard-coded)
STOPPED_ROT = 1e-2  # [rad/s]
STOPPED_TRANS = 1e-2  # [m/s]
# transformGlobalPlan keeps plan points within half the window; prunePlan drops points >= 1 m
_PRUNE_DIST_SQ = 1.0  # [m^2] (goal_functions.cpp: prunePlan, "fixed error bound")


class VelocityCommand(NamedTuple):
    """What computeVelocityCommands gives move_base: ``v`` [m/s], ``w`` [rad/s], and ``ok``
    (False: "no valid velocity command"; move_base publishes zero and counts controller_patience)."""

    v: float
    w: float
    ok: bool


def _wrap(angle: float) -> float:
    """angles::normalize_angle."""
    a = math.fmod(angle + math.pi, 2.0 * math.pi)
    if a < 0:
        a += 2.0 * math.pi
    return a - math.pi


def _f32(value: float) -> float:
    """findBestPath holds pose and velocity in Eigen::Vector3f."""
    return float(np.float32(value))


def densify(points: np.ndarray, resolution: float) -> np.ndarray:
    """MapGrid::adjustPlanResolution: points added on straight lines so that consecutive points
    are at most ``resolution`` [m] apart. ``points``: (n, 2) [m]."""
    if len(points) < 2:
        return points
    gaps = np.hypot(*np.diff(points, axis=0).T)
    steps = np.where(gaps ** 2 > resolution * resolution, np.ceil(gaps / resolution), 1).astype(np.int64)
    if np.all(steps == 1):
        return points
    starts = np.repeat(points[:-1], steps, axis=0)
    deltas = np.repeat(np.diff(points, axis=0) / steps[:, None], steps, axis=0)
    j = np.arange(int(steps.sum())) - np.repeat(np.cumsum(steps) - steps, steps)
    out = starts + j[:, None] * deltas
    return np.concatenate([out, points[-1:]], axis=0)


class TrajectoryPlanner:
    """TrajectoryPlannerROS (set_plan / compute_velocity_commands / is_goal_reached) with its
    TrajectoryPlanner, for a non-holonomic robot. Holds the plan and the oscillation and escape
    state between calls, as the original does."""

    def __init__(self, config: LocalPlannerConfig | None = None, exact: bool = False):
        """``exact``: roll out and walk every sample in full (no bounds, no pruning), the path
        that tests and ``benchmarks/bench_local_planner.py`` hold the fast one against. Same
        results."""
        self.config = config or LocalPlannerConfig()
        self.exact = exact
        cfg = self.config
        self._plan = np.zeros((0, 2))
        self._goal_yaw = 0.0
        self._scale = cfg.resolution if cfg.meter_scoring else 1.0
        self.reached_goal = False
        self.rotating_to_goal = False
        self.xy_tolerance_latch = False
        self.stuck_left = self.stuck_right = False
        self.rotating_left = self.rotating_right = False
        self.escaping = False
        self.prev = (0.0, 0.0)
        self.escape_pose = (0.0, 0.0, 0.0)
        self.path_dist = np.zeros((0, 0))
        self.goal_dist = np.zeros((0, 0))
        self._no_cells = np.zeros((0, 0), dtype=np.uint8)  # "no robot cells" for the grids

    def set_plan(self, plan: np.ndarray, goal_yaw: float = 0.0) -> None:
        """A new global plan: (n, 2) points [m] from the start to the goal; ``goal_yaw`` [rad] is
        the last pose's yaw (navfn gives the other poses yaw 0). Clears the latch and the flag."""
        self._plan = np.asarray(plan, dtype=np.float64).reshape(-1, 2).copy()
        self._goal_yaw = float(goal_yaw)
        self.xy_tolerance_latch = False
        self.reached_goal = False

    def is_goal_reached(self) -> bool:
        return self.reached_goal

    # -- computeVelocityCommands ---------------------------------------------------------------
    def compute_velocity_commands(self, pose: Pose, v: float, w: float,
                                  costmap: LocalCostmap) -> VelocityCommand:
        """One controller cycle.

        Args:
            pose: the robot's pose (world frame).
            v, w: the measured (odometry) velocities [m/s], [rad/s].
            costmap: the local costmap, already updated this cycle.
        """
        cfg = self.config
        window, yaws = self._transformed_plan(pose, costmap)
        if window is None or len(window) == 0:
            return VelocityCommand(0.0, 0.0, False)
        goal_x, goal_y = window[-1]
        goal_th = yaws[-1]
        if self.xy_tolerance_latch or math.hypot(goal_x - pose.x, goal_y - pose.y) <= cfg.xy_goal_tolerance:
            if cfg.latch_xy_goal_tolerance:
                self.xy_tolerance_latch = True
            if abs(_wrap(goal_th - pose.yaw)) <= cfg.yaw_goal_tolerance:
                self.rotating_to_goal = False
                self.xy_tolerance_latch = False
                self.reached_goal = True
                return VelocityCommand(0.0, 0.0, True)
            self._find_best_path(pose, v, w, window, costmap)  # updates the grids (and the flags)
            stopped = abs(w) <= STOPPED_ROT and abs(v) <= STOPPED_TRANS
            if not self.rotating_to_goal and not stopped:
                return self._stop_with_acc_limits(pose, v, w, costmap)
            self.rotating_to_goal = True
            return self._rotate_to_goal(pose, v, w, goal_th, costmap)
        vx, vth, cost = self._find_best_path(pose, v, w, window, costmap)
        if cost < 0:
            return VelocityCommand(0.0, 0.0, False)
        return VelocityCommand(vx, vth, True)

    def _transformed_plan(self, pose: Pose, costmap: LocalCostmap
                          ) -> tuple[np.ndarray | None, np.ndarray]:
        """transformGlobalPlan (the plan from its first point within half the window, up to and
        including the first point beyond it) and prunePlan."""
        plan = self._plan
        if len(plan) == 0:
            return None, np.zeros(0)
        thr = max(costmap.cols * costmap.resolution / 2.0, costmap.rows * costmap.resolution / 2.0)
        if self.exact:
            i, j = self._window_exact(plan, pose, thr)
        else:  # the same bounds, in one compiled pass that stops at the window's end
            i, j = _rollout.plan_window(plan, pose.x, pose.y, thr)
        if i < 0:
            return plan[:0], np.zeros(0)
        window = plan[i:j]
        if self.config.prune_plan:
            # prunePlan walks the window and the *whole* plan from their starts together
            drop = 0
            while drop < len(window) and (pose.x - window[drop, 0]) ** 2 + (
                    pose.y - window[drop, 1]) ** 2 >= _PRUNE_DIST_SQ:
                drop += 1
            if drop:
                self._plan = plan = plan[drop:]
                window = window[drop:]
                i, j = i - drop, j - drop
        yaws = np.zeros(len(window))
        if j == len(plan) and len(window):
            yaws[-1] = self._goal_yaw
        return window, yaws

    @staticmethod
    def _window_exact(plan: np.ndarray, pose: Pose, thr: float) -> tuple[int, int]:
        """The window's bounds ``(i, j)`` (``(-1, -1)``: no point within ``thr``), with numpy."""
        d2 = (pose.x - plan[:, 0]) ** 2 + (pose.y - plan[:, 1]) ** 2
        near = np.nonzero(d2 <= thr * thr)[0]
        if near.size == 0:
            return -1, -1
        i = int(near[0])
        beyond = np.nonzero(d2[i:] > thr * thr)[0]
        return i, (i + int(beyond[0]) + 1 if beyond.size else len(plan))

    def _scoring(self, costmap: LocalCostmap) -> tuple[float, ...]:
        cfg = self.config
        return (cfg.acc_lim_x, cfg.acc_lim_theta, cfg.sim_time, cfg.sim_granularity,
                cfg.angular_sim_granularity, cfg.path_distance_bias * self._scale,
                cfg.goal_distance_bias * self._scale, cfg.occdist_scale,
                float(costmap.rows * costmap.cols))

    # -- TrajectoryPlanner::findBestPath -------------------------------------------------------
    def _find_best_path(self, pose: Pose, v: float, w: float, window: np.ndarray,
                        costmap: LocalCostmap) -> tuple[float, float, float]:
        """Map grids from the plan window, then createTrajectories; ``(vx, vth, cost)``."""
        x, y, th, vx, vth = _f32(pose.x), _f32(pose.y), _f32(pose.yaw), _f32(v), _f32(w)
        self._update_grids(Pose(x, y, th), window, costmap)
        return self._create_trajectories(x, y, th, vx, vth, window, costmap)

    def _update_grids(self, pose: Pose, window: np.ndarray, costmap: LocalCostmap) -> None:
        """MapGrid::setTargetCells (path_dist) and setLocalGoal (goal_dist) on the plan window at
        the costmap's resolution; only path_dist spares the cells under the robot."""
        shape = (costmap.rows, costmap.cols)
        if self.path_dist.shape != shape:
            self.path_dist = np.empty(shape)
            self.goal_dist = np.empty(shape)
        if self.exact:
            path_seeds = self._seeds_exact(window, costmap)
        else:  # the same cells, in one compiled pass
            path_seeds = _rollout.plan_seeds(np.ascontiguousarray(window, dtype=np.float64),
                                             costmap.resolution, costmap.origin_x, costmap.origin_y,
                                             costmap.rows, costmap.cols)
        if not self.exact:  # both searches in one compiled call, the footprint as corners
            _rollout.target_distances(costmap.cost, costmap.footprint_corners(pose), path_seeds,
                                      self.path_dist, self.goal_dist)
            return
        goal_seed = np.ascontiguousarray(path_seeds[-1:])
        if self._no_cells.shape != shape:
            self._no_cells = np.zeros(shape, dtype=np.uint8)
        within = costmap.footprint_cells(pose)
        within_u8 = self._no_cells if within is None else within.view(np.uint8)
        _rollout.target_distance(costmap.cost, within_u8, path_seeds, self.path_dist)
        _rollout.target_distance(costmap.cost, self._no_cells, goal_seed, self.goal_dist)

    @staticmethod
    def _seeds_exact(window: np.ndarray, costmap: LocalCostmap) -> np.ndarray:
        """The path seeds (k, 2) ``(row, col)`` as first written, with numpy (the exact path)."""
        dense = densify(window, costmap.resolution)
        ox, oy, res = costmap.origin_x, costmap.origin_y, costmap.resolution
        inside = (dense[:, 0] >= ox) & (dense[:, 1] >= oy)
        mx = np.where(inside, (dense[:, 0] - ox) / res, -1).astype(np.int64)
        my = np.where(inside, (dense[:, 1] - oy) / res, -1).astype(np.int64)
        inside &= (mx < costmap.cols) & (my < costmap.rows)
        first = np.nonzero(inside)[0]
        if first.size:
            s = int(first[0])
            gap = np.nonzero(~inside[s:])[0]
            e = s + int(gap[0]) if gap.size else len(dense)
            return np.ascontiguousarray(np.stack([my[s:e], mx[s:e]], axis=1))
        # "None of the points of the global plan were in the local costmap"
        return np.zeros((0, 2), dtype=np.int64)

    def _create_trajectories(self, x: float, y: float, th: float, vx: float, vth: float,
                             window: np.ndarray, costmap: LocalCostmap) -> tuple[float, float, float]:
        """TrajectoryPlanner::createTrajectories: sampling (compiled), oscillation flags, escape."""
        cfg = self.config
        max_vel_x = cfg.max_vel_x
        if len(window):  # final_goal_position_valid_: the last point of the window
            max_vel_x = min(max_vel_x, math.hypot(window[-1, 0] - x, window[-1, 1] - y) / cfg.sim_time)
        span = cfg.sim_period if cfg.dwa else cfg.sim_time
        max_vel_x = max(min(max_vel_x, vx + cfg.acc_lim_x * span), cfg.min_vel_x)
        min_vel_x = max(cfg.min_vel_x, vx - cfg.acc_lim_x * span)
        max_vel_theta = min(cfg.max_vel_theta, vth + cfg.acc_lim_theta * span)
        min_vel_theta = max(cfg.min_vel_theta, vth - cfg.acc_lim_theta * span)
        grids = (costmap.cost, self.path_dist, self.goal_dist, costmap.origin_x, costmap.origin_y,
                 costmap.resolution, costmap.footprint, self._scoring(costmap))
        xv, thv, cost = _rollout.create_trajectories(
            *grids, x, y, th, vx, vth, min_vel_x, max_vel_x, min_vel_theta, max_vel_theta,
            cfg.vx_samples, cfg.vtheta_samples, cfg.min_in_place_vel_theta, cfg.heading_lookahead,
            self.escaping, self.stuck_left, self.stuck_right,
            None if self.exact else costmap.outline_bound, self.exact)
        if cost >= 0:
            if not xv > 0:
                if thv < 0:
                    if self.rotating_right:
                        self.stuck_right = True
                    self.rotating_right = True
                elif thv > 0:
                    if self.rotating_left:
                        self.stuck_left = True
                    self.rotating_left = True
                self.prev = (x, y)
            self._reset_flags(x, y, th)
            return xv, thv, cost
        cost = _rollout.score_trajectory(*grids, x, y, th, vx, vth, cfg.escape_vel, 0.0)[0]
        if math.hypot(x - self.prev[0], y - self.prev[1]) > cfg.oscillation_reset_dist:
            self._clear_oscillation()
        if not self.escaping and cost > -2.0:
            self.escape_pose = (x, y, th)
            self.escaping = True
        self._reset_escape(x, y, th)
        if cost == -1.0:
            cost = 1.0  # the original backs up even when the backing trajectory collides
        return cfg.escape_vel, 0.0, cost

    def _reset_flags(self, x: float, y: float, th: float) -> None:
        if math.hypot(x - self.prev[0], y - self.prev[1]) > self.config.oscillation_reset_dist:
            self._clear_oscillation()
        self._reset_escape(x, y, th)

    def _clear_oscillation(self) -> None:
        self.rotating_left = self.rotating_right = False
        self.stuck_left = self.stuck_right = False

    def _reset_escape(self, x: float, y: float, th: float) -> None:
        ex, ey, eth = self.escape_pose
        if (math.hypot(x - ex, y - ey) > self.config.escape_reset_dist
                or abs(_wrap(th - eth)) > self.config.escape_reset_theta):
            self.escaping = False

    # -- goal behaviour ------------------------------------------------------------------------
    def _check(self, pose: Pose, v: float, w: float, vx_samp: float, vth_samp: float,
               costmap: LocalCostmap) -> bool:
        """TrajectoryPlanner::checkTrajectory (scoreTrajectory >= 0) on the current grids."""
        grids = (costmap.cost, self.path_dist, self.goal_dist, costmap.origin_x, costmap.origin_y,
                 costmap.resolution, costmap.footprint, self._scoring(costmap))
        return _rollout.score_trajectory(*grids, pose.x, pose.y, pose.yaw, v, w, vx_samp, vth_samp)[0] >= 0

    def _stop_with_acc_limits(self, pose: Pose, v: float, w: float,
                              costmap: LocalCostmap) -> VelocityCommand:
        """TrajectoryPlannerROS::stopWithAccLimits: slow down by acc * sim_period, if legal."""
        cfg = self.config
        vx = math.copysign(max(0.0, abs(v) - cfg.acc_lim_x * cfg.sim_period), v) if v else 0.0
        vth = math.copysign(max(0.0, abs(w) - cfg.acc_lim_theta * cfg.sim_period), w) if w else 0.0
        if self._check(pose, v, w, vx, vth, costmap):
            return VelocityCommand(vx, vth, True)
        return VelocityCommand(0.0, 0.0, False)

    def _rotate_to_goal(self, pose: Pose, v: float, w: float, goal_th: float,
                        costmap: LocalCostmap) -> VelocityCommand:
        """TrajectoryPlannerROS::rotateToGoal: an in-place turn within its limits, if legal."""
        cfg = self.config
        hi, lo, floor_ = cfg.max_rotational_vel, -cfg.max_rotational_vel, cfg.min_in_place_vel_theta
        diff = _wrap(goal_th - pose.yaw)
        samp = min(hi, max(floor_, diff)) if diff > 0 else max(lo, min(-floor_, diff))
        max_acc = abs(w) + cfg.acc_lim_theta * cfg.sim_period
        min_acc = abs(w) - cfg.acc_lim_theta * cfg.sim_period
        samp = math.copysign(min(max(abs(samp), min_acc), max_acc), samp)
        samp = math.copysign(min(math.sqrt(2 * cfg.acc_lim_theta * abs(diff)), abs(samp)), samp)
        samp = min(hi, max(floor_, samp)) if samp > 0 else max(lo, min(-floor_, samp))
        if self._check(pose, v, w, 0.0, samp, costmap):
            return VelocityCommand(0.0, samp, True)
        return VelocityCommand(0.0, 0.0, False)
