"""Scenario configuration: the fidelity defaults of the seed's Gazebo set-up, in one place.

A :class:`Scenario` is everything that decides a run: world, starts, team, robot / sensor / mapping /
navigation / evaluation parameters, strategy and its parameters, seed. Sections are frozen
dataclasses; ``--set section.key=value`` and scenario YAML files change them through
:func:`apply_settings`, which refuses unknown keys with a "did you mean".
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mrexplore.params import ParameterError, check_range, check_ranges, did_you_mean, param

# costmap_common_params.yaml footprint (Kobuki octagon) [m], robot frame
KOBUKI_FOOTPRINT = ((-0.127, -0.127), (-0.18, 0.0), (-0.127, 0.127), (0.0, 0.18), (0.127, 0.127),
                    (0.18, 0.0), (0.127, -0.127), (0.0, -0.18))


@dataclasses.dataclass(frozen=True)
class RobotConfig:
    """Kobuki disc robot under move_base's limits."""

    radius: float = param(0.18, "robot disc radius [m] (Kobuki collision cylinder)", gt=0.0)
    v_max: float = param(0.3, "max forward speed [m/s] (max_vel_x)", gt=0.0)
    v_min: float = param(0.05, "min forward speed when driving [m/s] (min_vel_x)", ge=0.0)
    w_max: float = param(0.9, "max turn rate [rad/s] (max_vel_theta)", gt=0.0)
    w_min_in_place: float = param(0.7, "min turn rate when turning in place [rad/s]", ge=0.0)
    # Gazebo's kobuki plugin sets the wheel speeds of a command at once (gazebo_ros_kobuki.cpp
    # propagateVelocityCommands), so the body does not bind; the planner's window does (local.*)
    acc_lin: float = param(100.0, "body linear acceleration limit [m/s^2]; 100 does not bind at dt 0.1 "
                           "(source: kobuki_desktop gazebo_ros_kobuki_updates.cpp, SetVelocity at once)",
                           gt=0.0)
    acc_ang: float = param(1000.0, "body angular acceleration limit [rad/s^2]; does not bind "
                           "(source: as acc_lin)", gt=0.0)


@dataclasses.dataclass(frozen=True)
class LidarConfig:
    """Hokuyo-style planar lidar of the seed's URDF."""

    beams: int = param(720, "number of beams", ge=1)
    fov_deg: float = param(180.0, "field of view [deg], centred on the heading", gt=0.0, le=360.0)
    range_min: float = param(0.1, "minimum range [m]", ge=0.0)
    range_max: float = param(60.0, "maximum range [m]; farther returns are 'no hit'", gt=0.0)
    noise_sigma: float = param(0.01, "Gaussian range noise [m]", ge=0.0)
    offset_x: float = param(0.115, "sensor position ahead of the robot centre [m]", ge=-1.0, le=1.0)


MAP_EXTENTS = ("gmapping", "world")  # mapping.extent values


@dataclasses.dataclass(frozen=True)
class MappingConfig:
    """Per-robot log-odds occupancy mapping on gmapping-like triggers."""

    max_range: float = param(50.0, "readings beyond this are skipped [m] (gmapping maxRange, "
                             "navigation.launch)", gt=0.0)
    used_range: float = param(50.0, "readings beyond this are cut to it and only free cells [m] "
                              "(gmapping maxUrange, navigation.launch)", gt=0.0)
    linear_update: float = param(0.01, "integrate a scan after moving this far [m]", ge=0.0)
    angular_update: float = param(0.01, "integrate a scan after turning this much [rad]", ge=0.0)
    temporal_update: float = param(0.1, "at most one integrated scan per this period [s]", ge=0.0)
    map_update_interval: float = param(2.0, "published map refresh period [s]", gt=0.0)
    hit_extension: float = param(0.02, "a cell the beam enters this far beyond its range [m] "
                                 "takes the hit (2 x noise sigma; 0 = gmapping's rule)", ge=0.0)
    l_hit: float = param(1.2, "log-odds added to the cell of a beam's end point", gt=0.0)
    l_miss: float = param(0.4, "log-odds removed from each cell a beam passes through "
                          "(l_hit = 3 l_miss: occupied when hits / visits > 0.25, like gmapping)", gt=0.0)
    l_clamp: float = param(20.0, "log-odds are clamped to [-l_clamp, l_clamp]", gt=0.0)
    extent: str = param("gmapping", "extent of each robot's published map: 'gmapping' (starts at "
                        "xmin..ymax around the robot's start and grows as gmapping's map does) or "
                        "'world' (the world grid)", choices=MAP_EXTENTS)
    xmin: float = param(-5.0, "initial map edge west of the start [m] (gmapping xmin, "
                        "navigation.launch)", ge=-1000.0, lt=0.0)
    ymin: float = param(-5.0, "initial map edge south of the start [m] (gmapping ymin)",
                        ge=-1000.0, lt=0.0)
    xmax: float = param(5.0, "initial map edge east of the start [m] (gmapping xmax)", gt=0.0, le=1000.0)
    ymax: float = param(5.0, "initial map edge north of the start [m] (gmapping ymax)", gt=0.0, le=1000.0)
    enlarge_step: float = param(10.0, "a side the scan reaches past is moved to the farthest end "
                                "point plus this [m] (openslam_gmapping ScanMatcher m_enlargeStep, "
                                "scanmatcher.cpp:27, 154-157)", ge=0.0, le=1000.0)
    patch_cells: int = param(32, "map growth rounds outward to patches of this many cells "
                             "(HierarchicalArray2D patch magnitude 5, map.h resize)", ge=1, le=4096)


CONTROLLERS = ("rollout", "follower")  # nav.controller values


@dataclasses.dataclass(frozen=True)
class NavConfig:
    """move_base with NavFn on the robot's own published map plus laser obstacles, and a local
    controller: TrajectoryPlannerROS (``rollout``, section ``local``) or a path follower."""

    controller: str = param("rollout", "local controller: 'rollout' (TrajectoryPlannerROS, as the seed's "
                            "move_base ran) or 'follower' (a pure-pursuit path follower, for speed studies)",
                            choices=CONTROLLERS)
    planner_frequency: float = param(
        0.0, "global replanning rate [Hz]; 0 = plan once per goal and again only when the controller "
        "fails (source: move_base default; navigation.launch does not set it)", ge=0.0)
    planner_patience: float = param(
        1.0, "abort after failing to plan this long [s] (source: navigation.launch planner_patience)", ge=0.0)
    controller_patience: float = param(
        1.0, "abort after no valid velocity command this long [s] (source: navigation.launch "
        "controller_patience, given twice, the last value 1 wins)", ge=0.0)

    inflation_radius: float = param(0.55, "costmap inflation radius [m]", ge=0.0)
    cost_scaling: float = param(10.0, "inflation cost decay rate [1/m] (cost_scaling_factor)", ge=0.0)
    unknown_cost: float = param(
        50.0, "navfn cost of an unknown cell, at least what a free cell there costs; default = "
        "neutral_cost: unknown costs like free (source: the seed's global costmap, static_map + "
        "obstacle layer with track_unknown_space unset: the obstacle layer's FREE replaces the "
        "static layer's NO_INFORMATION by updateWithMax; 253 = navfn allow_unknown on "
        "NO_INFORMATION)", gt=0.0)
    neutral_cost: float = param(50.0, "navfn cost of a free cell far from obstacles", gt=0.0)
    goal_tolerance: float = param(0.5, "follower: distance at which a goal is reached [m]; strategies "
                                  "are told it (rollout: local.xy_goal_tolerance)", gt=0.0)
    lookahead: float = param(0.6, "follower: carrot distance [m]", gt=0.0)
    turn_in_place: float = param(0.6, "follower: heading error above which it turns in place [rad]",
                                 gt=0.0, le=math.pi)
    oscillation_timeout: float = param(
        30.0, "abort when the robot moved < oscillation_distance in this [s] (recoveries off) "
        "(source: navigation.launch oscillation_timeout, recovery_behavior_enabled false)", ge=0.0)
    oscillation_distance: float = param(
        0.5, "see oscillation_timeout [m] (source: navigation.launch oscillation_distance)", ge=0.0)
    blocked_replan: float = param(2.0, "follower: replan around teammates after being blocked this long [s]",
                                  ge=0.0)
    blocked_memory: float = param(10.0, "follower: after that, keep planning around teammates this long [s]",
                                  ge=0.0)
    escape_vel: float = param(-0.1, "follower: speed of backing off after bumping into a wall [m/s]", le=0.0)
    escape_time: float = param(2.0, "follower: how long the robot backs off after a bump [s]", ge=0.0)

    def __post_init__(self) -> None:
        if self.controller not in CONTROLLERS:
            raise ParameterError(f"unknown controller 'nav.controller={self.controller}'"
                                 f"{did_you_mean(self.controller, CONTROLLERS)}; "
                                 f"known: {', '.join(CONTROLLERS)}")


@dataclasses.dataclass(frozen=True)
class LocalPlannerConfig:
    """TrajectoryPlannerROS and the local costmap (``nav.controller: rollout``), under their ROS
    names; each help text names its source (``docs/fidelity.md``, ``docs/local_planner.md``)."""

    controller_frequency: float = param(
        5.0, "rate of velocity commands [Hz] (source: navigation.launch move_base controller_frequency)",
        gt=0.0)
    acc_lim_x: float = param(0.05, "x acceleration limit [m/s^2] (source: base_local_planner_params.yaml)",
                             gt=0.0)
    acc_lim_theta: float = param(
        2.0, "rotational acceleration limit [rad/s^2] (source: base_local_planner_params.yaml)", gt=0.0)
    max_vel_x: float = param(0.3, "largest forward sample [m/s] (source: base_local_planner_params.yaml)",
                             gt=0.0)
    min_vel_x: float = param(0.05, "smallest forward sample [m/s] (source: base_local_planner_params.yaml)",
                             ge=0.0)
    max_vel_theta: float = param(
        0.9, "largest rotational sample [rad/s] (source: base_local_planner_params.yaml)", gt=0.0)
    min_vel_theta: float = param(
        -1.0, "smallest rotational sample [rad/s] (source: BaseLocalPlanner.cfg default; not in yaml)",
        le=0.0)
    max_rotational_vel: float = param(
        1.0, "bound of rotate-to-goal turns [rad/s] (source: trajectory_planner_ros.cpp initialize "
        "default; not in yaml, not reconfigurable)", gt=0.0)
    min_in_place_vel_theta: float = param(
        0.7, "smallest in-place turn [rad/s] (source: base_local_planner_params.yaml)", ge=0.0)
    escape_vel: float = param(-0.1, "backing-up speed [m/s] (source: BaseLocalPlanner.cfg default)", le=0.0)
    holonomic_robot: bool = param(
        False, "strafing samples; only False (source: base_local_planner_params.yaml)")
    dwa: bool = param(
        False, "window acc * sim_period instead of acc * sim_time (source: BaseLocalPlanner.cfg default; "
        "initialize's default True is overridden)")
    sim_time: float = param(1.7, "rollout horizon [s] (source: BaseLocalPlanner.cfg default)", gt=0.0)
    sim_granularity: float = param(
        0.025, "step between rollout points [m] (source: BaseLocalPlanner.cfg default)", gt=0.0)
    angular_sim_granularity: float = param(
        0.025, "rotational step between rollout points [rad] (source: BaseLocalPlanner.cfg default)", gt=0.0)
    vx_samples: int = param(
        20, "forward velocity samples (source: BaseLocalPlanner.cfg default; initialize's 3 is overridden)",
        ge=1)
    vtheta_samples: int = param(20, "rotational velocity samples (source: BaseLocalPlanner.cfg default)",
                                ge=1)
    path_distance_bias: float = param(
        0.6, "weight of the distance to the path (pdist_scale) (source: BaseLocalPlanner.cfg default)",
        ge=0.0)
    goal_distance_bias: float = param(
        0.8, "weight of the distance to the local goal (gdist_scale) (source: BaseLocalPlanner.cfg default)",
        ge=0.0)
    occdist_scale: float = param(0.01, "weight of the obstacle cost (source: BaseLocalPlanner.cfg default)",
                                 ge=0.0)
    meter_scoring: bool = param(
        True, "biases times the costmap resolution (source: base_local_planner_params.yaml)")
    heading_lookahead: float = param(
        0.325, "look-ahead of in-place rotations [m] (source: BaseLocalPlanner.cfg default)", ge=0.0)
    heading_scoring: bool = param(
        False, "heading scoring; only False (source: BaseLocalPlanner.cfg default)")
    simple_attractor: bool = param(
        False, "simple attractor; only False (source: BaseLocalPlanner.cfg default)")
    oscillation_reset_dist: float = param(
        0.05, "travel that clears the oscillation flags [m] (source: BaseLocalPlanner.cfg default)", ge=0.0)
    escape_reset_dist: float = param(
        0.10, "travel that ends an escape [m] (source: BaseLocalPlanner.cfg default)", ge=0.0)
    escape_reset_theta: float = param(
        math.pi / 2, "turn that ends an escape [rad] (source: BaseLocalPlanner.cfg default)", ge=0.0)
    xy_goal_tolerance: float = param(
        0.5, "goal position tolerance [m] (source: base_local_planner_params.yaml)", gt=0.0)
    yaw_goal_tolerance: float = param(
        3.0, "goal yaw tolerance [rad] (source: base_local_planner_params.yaml)", ge=0.0)
    latch_xy_goal_tolerance: bool = param(
        False, "once within xy tolerance, only rotate (source: trajectory_planner_ros.cpp default)")
    prune_plan: bool = param(True, "drop passed plan points (source: trajectory_planner_ros.cpp default)")
    width: float = param(1.5, "local costmap width [m] (source: local_costmap_params.yaml)", gt=0.0)
    height: float = param(1.5, "local costmap height [m] (source: local_costmap_params.yaml)", gt=0.0)
    resolution: float = param(0.01, "local costmap cell size [m] (source: local_costmap_params.yaml)", gt=0.0)
    update_frequency: float = param(
        5.0, "local costmap update rate [Hz] (source: local_costmap_params.yaml)", gt=0.0)
    obstacle_range: float = param(3.5, "marking range [m] (source: costmap_common_params.yaml)", ge=0.0)
    raytrace_range: float = param(4.0, "clearing range [m] (source: costmap_common_params.yaml)", ge=0.0)
    inflation_radius: float = param(0.55, "inflation radius [m] (source: costmap_common_params.yaml)", ge=0.0)
    cost_scaling_factor: float = param(
        10.0, "inflation decay [1/m] (source: costmap_common_params.yaml)", ge=0.0)
    footprint_padding: float = param(
        0.01, "footprint padding [m] (source: navigation.launch; costmap_2d default 0.01 too)", ge=0.0)
    footprint_clearing_enabled: bool = param(
        True, "free the obstacle layer under the footprint (source: ObstacleLayer default)")
    footprint: tuple[tuple[float, float], ...] = dataclasses.field(
        default=KOBUKI_FOOTPRINT,
        metadata={"help": "robot outline [m], robot frame (source: costmap_common_params.yaml footprint)"})

    def __post_init__(self) -> None:
        for name in ("holonomic_robot", "heading_scoring", "simple_attractor"):
            if getattr(self, name):
                raise ParameterError(f"local.{name}=True is not implemented (the thesis runs it False)")
        if self.vx_samples < 1 or self.vtheta_samples < 1:
            raise ParameterError("local.vx_samples and local.vtheta_samples must be at least 1")
        if not self.controller_frequency > 0:
            raise ParameterError(
                f"local.controller_frequency must be positive, got {self.controller_frequency}")
        # a footprint read back from YAML / JSON comes as lists: keep the value hashable
        object.__setattr__(self, "footprint", tuple((float(x), float(y)) for x, y in self.footprint))

    @property
    def sim_period(self) -> float:
        """[s] between controller calls (TrajectoryPlannerROS::sim_period_)."""
        return 1.0 / self.controller_frequency


@dataclasses.dataclass(frozen=True)
class TimingConfig:
    """Run-to-run variation of a Gazebo run, drawn from the run's seed (docs/calibration.md)."""

    vary: bool = param(True, "draw the variation below from the run's seed; false: every node "
                       "ticks exactly from t = 0 and robots start exactly at their poses "
                       "(deterministic debugging)")
    wake_sd: float = param(0.075, "[s] standard deviation of each firing of a periodic node "
                           "(strategy, each robot's map publication, merge, evaluator) around "
                           "its fixed schedule (ros::Rate wake-up noise; fitted to the logs)",
                           ge=0.0, le=1.0)
    random_phase: bool = param(True, "each periodic node's first firing uniform in [0, period): "
                               "nodes come up at different times")
    message_delay: float = param(0.0, "[s] delay of a goal (strategy -> navigation) and of a "
                                 "published map (mapping -> merge) before it is used", ge=0.0,
                                 le=10.0)
    settle_xy: float = param(0.0009, "[m] standard deviation, per axis, of where a spawned robot "
                             "settles around its start pose (fitted to the logs)", ge=0.0,
                             le=0.1)
    settle_yaw: float = param(0.0, "[rad] standard deviation of a spawned robot's heading "
                              "change while it settles (not observable in the logs)", ge=0.0,
                              le=0.5)


@dataclasses.dataclass(frozen=True)
class SimConfig:
    """The loop: physics step, rates, stop rule."""

    dt: float = param(0.1, "physics step [s] of simulated time", gt=0.0, le=1.0)
    sensor: str = param("lidar", "sensor model of every robot (mrexplore.sim.sensors.SENSORS)")
    merge_hz: float = param(2.0, "merged map refresh rate [Hz]", gt=0.0)
    eval_hz: float = param(2.0, "evaluator rate [Hz]", gt=0.0)
    stop_at: float = param(0.95, "completeness at which the run ends as 'explored'", gt=0.0, le=1.0)
    max_time: float = param(1800.0, "simulated time limit [s] ('time_limit')", gt=0.0)
    stall_time: float = param(120.0, "'stalled' after this long [s] without a newly known cell "
                              "while no robot has an active goal, or 3x this long in any case", gt=0.0)


@dataclasses.dataclass(frozen=True)
class CommsConfig:
    """Limited communication (``docs/conditions.md``): off by default, the thesis' set-up, where
    every node reads every topic; ``radius > 0`` or ``line_of_sight`` turns the radio model on."""

    radius: float = param(0.0, "radio range [m] between robot centres; 0: unlimited and no radio "
                          "model (the thesis' set-up; CFE's comm_radius 900 is in effect unlimited)",
                          ge=0.0)
    line_of_sight: bool = param(False, "a link also needs a straight line clear of the truth walls "
                                "(turns the radio model on, with radius 0 meaning no range limit)")
    relay: bool = param(True, "multi-hop: robots in one connected component of the link graph reach "
                        "each other (false: only direct links)")

    @property
    def enabled(self) -> bool:
        return self.radius > 0 or self.line_of_sight


@dataclasses.dataclass(frozen=True)
class FailuresConfig:
    """Robot failures (``docs/conditions.md``): off by default; a schedule or a rate turns them on."""

    schedule: str = param("", "scheduled failures 'robot@time;...' [1-based robot, s], e.g. '2@60'")
    rate: float = param(0.0, "failure rate of each robot [1/s] (exponential time to failure, "
                        "seeded from the run seed); 0: none", ge=0.0)

    def __post_init__(self) -> None:
        self.scheduled()  # a malformed schedule is refused when the scenario is built

    @property
    def enabled(self) -> bool:
        return bool(self.schedule.strip()) or self.rate > 0

    def scheduled(self) -> dict[int, float]:
        """``{robot index (0-based): failure time [s]}`` of ``schedule`` (the earliest per robot).

        >>> FailuresConfig(schedule="2@60; 3@12.5").scheduled()
        {1: 60.0, 2: 12.5}
        """
        out: dict[int, float] = {}
        for item in filter(None, (part.strip() for part in self.schedule.split(";"))):
            robot, at, time_s = item.partition("@")
            try:
                index, when = int(robot) - 1, float(time_s)
            except ValueError:
                index, when = -1, math.nan
            if not at or index < 0 or not math.isfinite(when) or when < 0:
                raise ParameterError(f"failures.schedule: {item!r} is not 'robot@time' (robot 1, 2, ..., "
                                     "time >= 0 [s])")
            out[index] = min(when, out.get(index, math.inf))
        return out
FEATURES = ("orb", "sift", "akaze")  # merge.feature values


@dataclasses.dataclass(frozen=True)
class OdometryConfig:
    """Pose drift (off by default: exact poses, the thesis' set-up). With ``drift`` each robot
    believes an odometry pose with gmapping's motion-model noise and maps and navigates with it;
    ``correction`` matches each scan against the robot's own map, the role of gmapping's scan
    matcher (``docs/conditions.md``)."""

    drift: bool = param(False, "robots believe a noisy odometry pose (off: exact poses, the thesis' set-up)")
    srr: float = param(0.01, "translation noise per translation [m/m] (source: navigation.launch srr; "
                       "openslam_gmapping motionmodel.cpp drawFromMotion)", ge=0.0, le=1.0)
    srt: float = param(0.02, "heading noise per translation [rad/m] (source: navigation.launch srt)",
                       ge=0.0, le=1.0)
    str: float = param(0.01, "translation noise per rotation [m/rad] (source: navigation.launch str)",
                       ge=0.0, le=1.0)
    stt: float = param(0.02, "heading noise per rotation [rad/rad] (source: navigation.launch stt)",
                       ge=0.0, le=1.0)
    correction: bool = param(True, "scan-to-map correction of the believed pose (off: raw drift)")
    lstep: float = param(0.05, "matcher: first translation step [m] (source: navigation.launch lstep)",
                         gt=0.0, le=1.0)
    astep: float = param(0.05, "matcher: first rotation step [rad] (source: navigation.launch astep)",
                         gt=0.0, le=1.0)
    iterations: int = param(5, "matcher: step halvings (source: navigation.launch iterations)", ge=1, le=20)
    sigma: float = param(0.05, "matcher: end-point likelihood width [m] (source: navigation.launch sigma)",
                         gt=0.0, le=1.0)
    beam_skip: int = param(4, "matcher: use every this-many-th beam (gmapping lskip 0 uses all; "
                           "a speed choice)", ge=1, le=100)
    max_correction: float = param(0.3, "matcher: a correction farther than this from odometry [m] is "
                                  "refused (hill climbing cannot go farther than ~2 lstep per iteration)",
                                  gt=0.0, le=10.0)


@dataclasses.dataclass(frozen=True)
class MergeConfig:
    """Map merging: with the start transforms known (default, the thesis' set-up) or estimated from
    the maps themselves, as multirobot_map_merge does without ``known_init_poses``."""

    known_starts: bool = param(True, "the start transforms are known (off: each robot maps in its own "
                               "frame and the merger estimates the transforms; source: map_merge "
                               "known_init_poses)")
    confidence: float = param(1.0, "a match is used when inliers / (8 + 0.3 matches) exceeds this "
                              "(source: map_merge.cpp estimation_confidence default 1.0; the seed's "
                              "map_merge.launch sets 0.5 but runs known_init_poses)", ge=0.0, le=100.0)
    feature: str = param("orb", "feature detector (map_merge uses AKAZE, which OpenCV 5 moved to "
                         "opencv-contrib; ORB is map_merge's other choice, FeatureType::ORB)",
                         choices=FEATURES)
    match_conf: float = param(0.3, "ratio test: nearest < (1 - match_conf) x second nearest (source: "
                              "OpenCV BestOf2NearestMatcher match_conf default 0.3)", gt=0.0, lt=1.0)
    ransac_px: float = param(3.0, "RANSAC inlier distance [cells] (source: OpenCV "
                             "estimateAffinePartial2D ransacReprojThreshold default 3)", gt=0.0, le=100.0)
    max_scale_error: float = param(0.05, "refuse a match whose scale is off by more than this (maps of "
                                   "one resolution: a rigid transform; not in map_merge)", gt=0.0, le=1.0)
    estimation_hz: float = param(0.5, "how often the transforms are estimated [Hz] (source: map_merge.cpp "
                                 "estimation_rate default 0.5)", gt=0.0, le=100.0)


SECTIONS: dict[str, type] = {
    "robot": RobotConfig,
    "lidar": LidarConfig,
    "mapping": MappingConfig,
    "nav": NavConfig,
    "local": LocalPlannerConfig,
    "sim": SimConfig,
    "timing": TimingConfig,
    "comms": CommsConfig,
    "failures": FailuresConfig,
    "odometry": OdometryConfig,
    "merge": MergeConfig,
}


@dataclasses.dataclass(frozen=True)
class Scenario:
    """Everything that decides one run. Same scenario + same seed = same result."""

    world: str = param("office", "built-in world name or a map_server .yaml file")
    start: str = param("near", "'near', 'far', or explicit poses 'x,y,yaw;x,y,yaw;...' [m, m, rad]")
    robots: int = param(3, "team size", ge=1)
    strategy: str = param("cfe", "strategy name (mrexplore strategies)")
    seed: int = param(1, "random seed of the run (numpy SeedSequence: non-negative)", ge=0)
    strategy_params: tuple[tuple[str, Any], ...] = ()
    robot: RobotConfig = RobotConfig()
    lidar: LidarConfig = LidarConfig()
    mapping: MappingConfig = MappingConfig()
    nav: NavConfig = NavConfig()
    local: LocalPlannerConfig = LocalPlannerConfig()
    sim: SimConfig = SimConfig()
    timing: TimingConfig = TimingConfig()
    comms: CommsConfig = CommsConfig()
    failures: FailuresConfig = FailuresConfig()
    odometry: OdometryConfig = OdometryConfig()
    merge: MergeConfig = MergeConfig()
    run_name: str = param("", "run folder name; empty: [WORLD]_[TYPE]_[CODE]_[RUN]")

    def check(self) -> Scenario:
        """Refuse a scenario that no run should start from; returns it unchanged.

        Checks every value against its declared range (top-level keys and every section) and the
        rules between two keys (:data:`CROSS_RULES`). Strategy parameters are checked when the
        strategy is built (:func:`mrexplore.strategies.strategy_params`).

        Raises:
            ParameterError: one line naming the key (both keys for a rule between two), the value
            and what it must be.
        """
        for name in ("robots", "seed"):
            check_range(self, name, getattr(self, name), name)
        for name in SECTIONS:
            check_ranges(getattr(self, name), name)
        for first, second, holds, rule in CROSS_RULES:
            a, b = _value(self, first), _value(self, second)
            if not holds(a, b):
                raise ParameterError(f"{first} = {a!r} and {second} = {b!r}: {rule}")
        return self

    def name(self) -> str:
        """``[WORLD]_[TYPE]_[CODE]_[RUN]`` like the seed (RUN is the seed), unless ``run_name``."""
        if self.run_name:
            return self.run_name
        world = Path(self.world).stem if self.world.endswith((".yaml", ".yml")) else self.world
        start = self.start if self.start in ("near", "far") else "custom"
        return f"{world}_{start}_{self.strategy}_{self.seed}"

    def strategy_overrides(self) -> dict[str, Any]:
        return dict(self.strategy_params)

    def to_dict(self) -> dict[str, Any]:
        """A plain, YAML/JSON-ready view (the inverse of :func:`scenario_from_dict`)."""
        out: dict[str, Any] = {
            "world": self.world,
            "start": self.start,
            "robots": self.robots,
            "strategy": self.strategy,
            "seed": self.seed,
            "strategy_params": dict(self.strategy_params),
        }
        for name in SECTIONS:
            out[name] = dataclasses.asdict(getattr(self, name))
        return out


TOP_KEYS = ("world", "start", "robots", "strategy", "seed", "run_name")


def _value(scenario: Scenario, key: str) -> Any:
    section, name = key.split(".")
    return getattr(getattr(scenario, section), name)


# Rules between two keys: (key, other key, holds(value, other value), the rule as the user reads it).
CROSS_RULES: tuple[tuple[str, str, Callable[[Any, Any], bool], str], ...] = (
    ("lidar.range_min", "lidar.range_max", lambda a, b: a < b,
     "need lidar.range_min < lidar.range_max"),
    # only beams between range_min and used_range mark a cell occupied
    ("mapping.used_range", "lidar.range_min", lambda a, b: a > b,
     "need mapping.used_range > lidar.range_min"),
    ("robot.v_min", "robot.v_max", lambda a, b: a <= b, "need robot.v_min <= robot.v_max"),
    ("robot.w_min_in_place", "robot.w_max", lambda a, b: a <= b,
     "need robot.w_min_in_place <= robot.w_max"),
    # farther out, the lidar could scan from inside a wall that the robot's disc touches
    ("lidar.offset_x", "robot.radius", lambda a, b: abs(a) <= b,
     "need |lidar.offset_x| <= robot.radius (the lidar sits on the robot)"),
    ("local.min_vel_x", "local.max_vel_x", lambda a, b: a <= b,
     "need local.min_vel_x <= local.max_vel_x"),
)
