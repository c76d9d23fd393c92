"""Scenario configuration: the fidelity defaults of the seed's Gazebo set-up, in one place.

A :class:`Scenario` is everything that decides a run: world, starts, team, robot / sensor / mapping /
navigation / evaluation parameters, strategy and its parameters, seed. Sections are frozen
dataclasses; ``--set section.key=value`` and scenario YAML files change them through
:func:`apply_settings`, which refuses unknown keys with a "did you mean".
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from mrexplore.params import param


@dataclasses.dataclass(frozen=True)
class RobotConfig:
    """Kobuki disc robot under move_base's limits."""

    radius: float = param(0.18, "robot disc radius [m] (Kobuki collision cylinder)")
    v_max: float = param(0.3, "max forward speed [m/s] (max_vel_x)")
    v_min: float = param(0.05, "min forward speed when driving [m/s] (min_vel_x)")
    w_max: float = param(0.9, "max turn rate [rad/s] (max_vel_theta)")
    w_min_in_place: float = param(0.7, "min turn rate when turning in place [rad/s]")
    acc_lin: float = param(0.05, "linear acceleration limit [m/s^2] (acc_lim_x)")
    acc_ang: float = param(2.0, "angular acceleration limit [rad/s^2] (acc_lim_theta)")


@dataclasses.dataclass(frozen=True)
class LidarConfig:
    """Hokuyo-style planar lidar of the seed's URDF."""

    beams: int = param(720, "number of beams")
    fov_deg: float = param(180.0, "field of view [deg], centred on the heading")
    range_min: float = param(0.1, "minimum range [m]")
    range_max: float = param(60.0, "maximum range [m]; farther returns are 'no hit'")
    noise_sigma: float = param(0.01, "Gaussian range noise [m]")
    offset_x: float = param(0.115, "sensor position ahead of the robot centre [m]")


@dataclasses.dataclass(frozen=True)
class MappingConfig:
    """Per-robot log-odds occupancy mapping on gmapping-like triggers."""

    used_range: float = param(50.0, "ranges beyond this are not integrated [m] (maxUrange)")
    linear_update: float = param(0.01, "integrate a scan after moving this far [m]")
    angular_update: float = param(0.01, "integrate a scan after turning this much [rad]")
    temporal_update: float = param(0.1, "at most one integrated scan per this period [s]")
    map_update_interval: float = param(2.0, "published map refresh period [s]")
    hit_extension: float = param(0.02, "a cell the beam enters this far beyond its range [m] "
                                 "takes the hit (2 x noise sigma; 0 = gmapping's rule)")
    l_hit: float = param(1.2, "log-odds added to the cell of a beam's end point")
    l_miss: float = param(0.4, "log-odds removed from each cell a beam passes through "
                          "(l_hit = 3 l_miss: occupied when hits / visits > 0.25, like gmapping)")
    l_clamp: float = param(20.0, "log-odds are clamped to [-l_clamp, l_clamp]")


@dataclasses.dataclass(frozen=True)
class NavConfig:
    """move_base with NavFn on the robot's own published map, and a path follower."""

    inflation_radius: float = param(0.55, "costmap inflation radius [m]")
    cost_scaling: float = param(10.0, "inflation cost decay rate [1/m] (cost_scaling_factor)")
    unknown_cost: float = param(253.0, "navfn cost of an unknown cell (allow_unknown)")
    neutral_cost: float = param(50.0, "navfn cost of a free cell far from obstacles")
    goal_tolerance: float = param(0.5, "distance at which a goal is reached [m]")
    lookahead: float = param(0.6, "path follower carrot distance [m]")
    turn_in_place: float = param(0.6, "heading error above which the robot turns in place [rad]")
    progress_timeout: float = param(30.0, "abort when the robot moved < progress_distance in this [s]")
    progress_distance: float = param(0.5, "see progress_timeout [m] (oscillation_distance)")
    blocked_replan: float = param(2.0, "replan around teammates after being blocked this long [s]")
    blocked_memory: float = param(10.0, "after that, keep planning around teammates this long [s]")
    escape_vel: float = param(-0.1, "speed of backing off after bumping into a wall [m/s]")
    escape_time: float = param(2.0, "how long the robot backs off after a bump [s]")


@dataclasses.dataclass(frozen=True)
class SimConfig:
    """The loop: physics step, rates, stop rule."""

    dt: float = param(0.1, "physics step [s] of simulated time")
    sensor: str = param("lidar", "sensor model of every robot (mrexplore.sim.sensors.SENSORS)")
    merge_hz: float = param(2.0, "merged map refresh rate [Hz]")
    eval_hz: float = param(2.0, "evaluator rate [Hz]")
    stop_at: float = param(0.95, "completeness at which the run ends as 'explored'")
    max_time: float = param(1800.0, "simulated time limit [s] ('time_limit')")
    stall_time: float = param(120.0, "'stalled' after this long [s] without a newly known cell "
                              "while no robot has an active goal, or 3x this long in any case")


SECTIONS: dict[str, type] = {
    "robot": RobotConfig,
    "lidar": LidarConfig,
    "mapping": MappingConfig,
    "nav": NavConfig,
    "sim": SimConfig,
}


@dataclasses.dataclass(frozen=True)
class Scenario:
    """Everything that decides one run. Same scenario + same seed = same result."""

    world: str = "office"
    start: str = "near"
    robots: int = 3
    strategy: str = "cfe"
    seed: int = 1
    strategy_params: tuple[tuple[str, Any], ...] = ()
    robot: RobotConfig = RobotConfig()
    lidar: LidarConfig = LidarConfig()
    mapping: MappingConfig = MappingConfig()
    nav: NavConfig = NavConfig()
    sim: SimConfig = SimConfig()
    run_name: str = ""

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
