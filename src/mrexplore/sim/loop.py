"""The simulation loop: one :class:`Simulation` owns all mutable state of a run.

Each physics step of ``dt`` simulated seconds: (1) move every robot under its limits, refusing moves
into walls or teammates; (2) sense and map where the scan trigger fires; (3) publish robot maps every
``map_update_interval``; (4) merge at ``merge_hz``; (5) let the strategy decide at its ``rate_hz``;
(6) navigate: plan, follow, update goal statuses; (7) evaluate at ``eval_hz`` and apply the stop rule
(:mod:`mrexplore.sim.stop`). A periodic phase fires at the first step at or after each multiple
of its period (:mod:`mrexplore.sim.schedule`): nothing is rounded. Time is simulated time; wall
time is measured apart and reported only. Each robot's published map has its own geometry (its
gmapping extent, :mod:`mrexplore.robot.mapping`), all on the world grid's lattice; the merged map
is their union over the bounding box (``merged_spec``), and the evaluator reads it on the truth's
cells.

Extension points (``docs/extending.md``): the sensor (:mod:`mrexplore.sim.sensors`), the
observation model (:mod:`mrexplore.sim.observe`), per-robot liveness (:meth:`Simulation.take_out`:
a robot out of the run neither moves, senses, publishes nor receives goals, and the stop rule
counts only live robots), the strategy's declared hooks, the run's output writers
(:mod:`mrexplore.io.runfolder`), and step observers (:attr:`Simulation.observers`: called after
every step with the simulation and the time, to record it; they must not change it).
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mrexplore import __version__
from mrexplore.config import Scenario
from mrexplore.errors import InputError, StrategyError
from mrexplore.evaluation.metrics import Explorable, Trace
from mrexplore.evaluation.record import CommsCount, Evidence, run_record
from mrexplore.grid import FREE, OCCUPIED, GridSpec, OccupancyMap, Point, Pose
from mrexplore.robot.frames import IDENTITY
from mrexplore.robot.mapping import RobotMap
from mrexplore.robot.merge import merge_aligned, overlap
from mrexplore.robot.navigation import STOP, Command, Navigator
from mrexplore.robot.status import GoalStatus
from mrexplore.sim.drift import Drift
from mrexplore.sim.failures import failure_times
from mrexplore.sim.kinematics import disc_hits_cells, discs_overlap, integrate, limit_velocity
from mrexplore.sim.lidar import Lidar
from mrexplore.sim.observe import FullKnowledge, ObservationModel
from mrexplore.sim.placement import PlacementModel
from mrexplore.sim.radio import RadioModel
from mrexplore.sim.raycast import RayCaster
from mrexplore.sim.scan import Scan
from mrexplore.sim.schedule import Periodic
from mrexplore.sim.sensors import make_sensor
from mrexplore.sim.stop import StopRule
from mrexplore.strategies import Strategy, TeamInfo, get_spec, make_strategy
from mrexplore.world import World, load_world, resolve_starts

ProgressFn = Callable[[float, float], None]
# called after every step with the simulation and the step's time [s]; reads, never writes
StepObserver = Callable[["Simulation", float], None]


@dataclass
class RobotState:
    """The simulator's view of one robot (true pose, velocities, travelled distance)."""

    pose: Pose
    belief: RobotMap
    nav: Navigator
    v: float = 0.0
    w: float = 0.0
    distance: float = 0.0
    command: Command = STOP
    scan_pose: Pose | None = None
    scan_time: float = -math.inf
    blocked_by_robot: bool = False
    bumped: bool = False
    alive: bool = True
    scan: Scan | None = None  # the last scan, and when it was taken
    scan_at: float = -math.inf
    # np.cos and np.sin of the last scan's angles (the costmaps' and the mapper's end points)
    scan_directions: tuple[np.ndarray, np.ndarray] | None = None
    failed_at: float | None = None  # [s] when take_out stopped it


@dataclass
class RunResult:
    """What a run produced: metrics (the metrics.json content), trace and final maps."""

    scenario: Scenario
    metrics: dict
    trace: Trace
    truth: OccupancyMap
    robot_maps: list[np.ndarray] = field(default_factory=list)
    merged: np.ndarray | None = None
    start_poses: tuple[Pose, ...] = ()
    robot_specs: list[GridSpec] = field(default_factory=list)  # geometry of each robot map
    merged_spec: GridSpec | None = None  # geometry of ``merged`` (None: the truth's)


_TIMING_STREAMS = 0x71A1  # the second entropy word of the variation's streams


def _settle(starts: tuple[Pose, ...], timing, rng: np.random.Generator, blocked: np.ndarray,
            spec: GridSpec, radius: float) -> tuple[Pose, ...]:
    """Where spawned robots come to rest: each start moved by Gaussian ``settle_xy`` [m] per axis
    and turned by ``settle_yaw`` [rad]; a robot that would touch a wall stays where it was put."""
    settled = []
    for p in starts:
        dx, dy, dyaw = rng.normal(0.0, 1.0, 3) * (timing.settle_xy, timing.settle_xy, timing.settle_yaw)
        q = Pose(p.x + float(dx), p.y + float(dy), math.remainder(p.yaw + float(dyaw), math.tau))
        settled.append(p if disc_hits_cells(blocked, spec, q.x, q.y, radius) else q)
    return tuple(settled)


def _period(rate_hz: float) -> float:
    """[s] of a rate [Hz] (a rate that is not positive gives a period Periodic refuses)."""
    return 1.0 / rate_hz if rate_hz > 0 else math.nan


class Simulation:
    """A run of ``scenario``; call :meth:`run` once."""

    def __init__(self, scenario: Scenario, world: World | None = None,
                 strategy: Strategy | None = None, debug_dir: Path | None = None,
                 observation_model: ObservationModel | None = None):
        self.wall_start = time.perf_counter()
        self.scenario = scenario
        self.world = world if world is not None else load_world(scenario.world)
        truth = self.world.truth
        self.spec = spec = truth.spec
        self.blocked = truth.data != FREE  # walls, and unknown truth cells of imported maps
        self.caster = RayCaster(self.blocked, spec)
        self.starts = resolve_starts(self.world, scenario.start, scenario.robots,
                                     scenario.robot.radius, scenario.seed)
        # the variation of a Gazebo run (scenario.timing), from its own streams: switching it off
        # leaves every other stream of the run as it was
        timing = scenario.timing
        vary = timing.vary
        streams = iter(np.random.SeedSequence([scenario.seed, _TIMING_STREAMS]).spawn(scenario.robots + 5))
        self.settled = _settle(self.starts, timing, np.random.default_rng(next(streams)),
                               self.blocked, spec, scenario.robot.radius) if vary else self.starts
        self.strategy = strategy if strategy is not None else make_strategy(
            scenario.strategy, scenario.strategy_overrides())
        if debug_dir is not None:
            if "debug" not in get_spec(scenario.strategy).hooks:
                raise InputError(f"strategy '{scenario.strategy}' has no debug output")
            Path(debug_dir).mkdir(parents=True, exist_ok=True)
            self.strategy.enable_debug(Path(debug_dir))  # type: ignore[attr-defined]
        self.observation_model = observation_model or FullKnowledge()
        seeds = np.random.SeedSequence(scenario.seed).spawn(scenario.robots + 1)
        self.strategy_rng = np.random.default_rng(seeds[0])
        self.noise_rngs = [np.random.default_rng(s) for s in seeds[1:]]
        self.sensor = make_sensor(scenario, self.caster)
        # the built-in lidar also returns its beams' directions (a plugin sensor need not)
        self.lidar = self.sensor if type(self.sensor) is Lidar else None
        # robot maps are held in the world frame (the start transforms are known and poses exact),
        # each with its own gmapping extent on the world grid's lattice: merging is slicing
        self.robots = [
            RobotState(pose=q, belief=RobotMap.empty(spec, (p.x, p.y), scenario.mapping),
                       nav=Navigator(spec, scenario.robot, scenario.nav, scenario.local, scenario.sim.dt))
            for p, q in zip(self.starts, self.settled, strict=True)
        ]
        n = scenario.robots
        self.explorable = Explorable.of(truth.data, [spec.cell_of(p.x, p.y) for p in self.starts])
        truth_known = np.count_nonzero((truth.data == FREE) | (truth.data == OCCUPIED))
        self.thesis_total_m2 = float(truth_known) * spec.resolution**2
        sim = scenario.sim
        self.dt = sim.dt
        if not sim.dt > 0:
            raise InputError(f"sim.dt must be positive, got {sim.dt}")

        def node(period: float, what: str) -> Periodic:
            """A periodic node, with its phase and wake-up noise when the run varies."""
            rng = np.random.default_rng(next(streams))  # drawn either way: streams stay in step
            exact = Periodic(period, what)  # refuses a period that is not positive, before any draw
            if not vary:
                return exact
            phase = float(rng.uniform(0.0, period)) if timing.random_phase else 0.0
            return Periodic(period, what, phase, timing.wake_sd, rng)

        # each robot's gmapping publishes on its own clock
        self.publishers = [node(scenario.mapping.map_update_interval, "mapping.map_update_interval")
                           for _ in range(scenario.robots)]
        self.merge = node(_period(sim.merge_hz), "sim.merge_hz")
        self.evaluate = node(_period(sim.eval_hz), "sim.eval_hz")
        rate = float(getattr(self.strategy, "rate_hz", 0.0))
        self.decide = node(_period(rate), f"strategy '{scenario.strategy}' rate_hz")
        self.delay = timing.message_delay if vary else 0.0
        self._goals_on_the_way: list[tuple[float, int, Point | None]] = []  # (arrival, robot, goal)
        self._maps_on_the_way: list[tuple[float, int, np.ndarray, GridSpec]] = []
        # what the other nodes have received of each robot's map (its publication after the delay)
        self.received = [(r.belief.published, r.belief.published_spec) for r in self.robots]
        # both costmaps take the laser at the controller's rate (local_costmap update_frequency 5 Hz)
        self.observe = Periodic(scenario.local.sim_period, "local.controller_frequency")
        self.merged, self.merged_spec = merge_aligned(self.published_maps(), self.published_specs())
        self.map_stamp = 0
        self.trace = Trace(n_robots=n)
        self.stop_rule = StopRule(sim)
        self.truth_data = truth.data
        self.goals_in_walls = 0
        self.now = 0.0  # simulated time of the step under way [s]
        # pose drift (docs/conditions.md): None when poses are exact, the thesis' set-up
        self.drift = Drift.of(scenario.odometry, scenario.seed, [IDENTITY] * n) \
            if scenario.odometry.drift else None
        # conditions (docs/conditions.md), each off by default: failures and limited communication
        self.failures = failure_times(scenario.failures, n, scenario.seed)
        self.radio: RadioModel | None = None
        if scenario.comms.enabled:
            if observation_model is not None or debug_dir is not None:
                raise InputError("comms: the radio model builds each robot's observation itself; "
                                 "it takes no other observation model and no --debug")
            self.radio = RadioModel(scenario.comms, self.caster, self,
                                    [r.belief.anchor for r in self.robots])
        # without known starts (docs/conditions.md): maps placed from the maps themselves
        self.placement: PlacementModel | None = None
        if not scenario.merge.known_starts:
            self.placement = self._placement(observation_model, debug_dir)
            self.estimation = node(_period(scenario.merge.estimation_hz), "merge.estimation_hz")
        self.team_strategies: list[Strategy] = []  # with comms or placement: one instance per robot
        per_robot = self.radio is not None or self.placement is not None
        self.team_rngs = [np.random.default_rng(s) for s in seeds[0].spawn(n)] if per_robot else []
        self.observers: list[StepObserver] = []  # recorders (animation, MCAP log): read only

    def _placement(self, observation_model: ObservationModel | None,
                   debug_dir: Path | None) -> PlacementModel:
        sc = self.scenario
        if sc.comms.enabled or sc.odometry.drift:
            raise InputError("merge.known_starts=false cannot be combined with comms (comms.radius, "
                             "comms.line_of_sight) or odometry.drift yet (docs/conditions.md)")
        if observation_model is not None or debug_dir is not None:
            raise InputError("merge.known_starts=false: the placement model builds each robot's "
                             "observation itself; it takes no other observation model and no --debug")
        return PlacementModel(sc.merge, self.settled, [r.belief.anchor for r in self.robots], self,
                              (self.spec.origin_x, self.spec.origin_y))

    # -- the team as the observation model sees it (TeamView) --------------------------------
    def published_maps(self) -> list[np.ndarray]:
        """Each robot's map as the other nodes have it (its last publication that arrived)."""
        return [m for m, _ in self.received]

    def published_specs(self) -> list[GridSpec]:
        return [spec for _, spec in self.received]

    def poses(self) -> list[Pose]:
        return [self.believed(i) for i in range(len(self.robots))]

    def believed(self, i: int) -> Pose:
        """Robot ``i``'s pose as it believes it (its true pose unless poses drift)."""
        pose = self.robots[i].pose
        return pose if self.drift is None else self.drift.believed(i, pose)

    def goals(self) -> list[Point | None]:
        return [r.nav.goal for r in self.robots]

    def statuses(self) -> list[GoalStatus]:
        return [r.nav.status for r in self.robots]

    def alive(self) -> list[bool]:
        return [r.alive for r in self.robots]

    def take_out(self, index: int) -> None:
        """Take robot ``index`` out of the run: it stops where it is and stays an obstacle; its
        last published map stays in the merge; it is given no goals and senses nothing."""
        robot = self.robots[index]
        if robot.alive:
            robot.failed_at = self.now
        robot.alive = False
        robot.v = robot.w = 0.0
        robot.command = STOP
        robot.nav.cancel()

    # -- phases ------------------------------------------------------------------------------
    def _move(self) -> None:
        cfg = self.scenario.robot
        for i, robot in enumerate(self.robots):
            if not robot.alive:
                continue
            cmd = robot.command
            v, w = (0.0, robot.w) if cmd.stop else (robot.v, robot.w)
            v, w = limit_velocity(v, w, cmd.v, cmd.w, cfg, self.dt)
            if cmd.stop:
                v = 0.0
            new = integrate(robot.pose, v, w, self.dt)
            others = [(r.pose.x, r.pose.y) for j, r in enumerate(self.robots) if j != i]
            robot.blocked_by_robot = robot.bumped = False
            if disc_hits_cells(self.blocked, self.spec, new.x, new.y, cfg.radius):
                robot.bumped = True
            elif discs_overlap(new.x, new.y, others, cfg.radius):
                robot.blocked_by_robot = True
            if robot.bumped or robot.blocked_by_robot:
                # the move is refused; turning on the spot is always possible for a disc
                robot.pose = Pose(robot.pose.x, robot.pose.y, new.yaw)
                robot.v = 0.0
                robot.w = w
                continue
            robot.distance += math.hypot(new.x - robot.pose.x, new.y - robot.pose.y)
            robot.pose, robot.v, robot.w = new, v, w

    def _sense(self, t: float) -> None:
        m = self.scenario.mapping
        for i, robot in enumerate(self.robots):
            if not robot.alive:
                continue
            last = robot.scan_pose
            if last is not None:
                if t - robot.scan_time < m.temporal_update - 1e-9:
                    continue
                moved = math.hypot(robot.pose.x - last.x, robot.pose.y - last.y)
                turned = abs(math.remainder(robot.pose.yaw - last.yaw, math.tau))
                if moved < m.linear_update and turned < m.angular_update:
                    continue
            scan = self._scan(i, t)
            sx, sy, angles = scan.x, scan.y, scan.angles
            directions = robot.scan_directions
            if self.drift is not None:  # the scan goes in at the pose the robot believes
                pose = self.drift.scan_pose(i, robot.pose, scan, m)
                sx, sy = (float(v) for v in self.drift.odometry[i].to_map(sx, sy))
                angles = angles + (pose.yaw - robot.pose.yaw)
                directions = None
            robot.belief.integrate(sx, sy, angles, scan.ranges, m,
                                   self.scenario.lidar.range_max, directions)
            robot.scan_pose, robot.scan_time = robot.pose, t

    def _scan(self, i: int, t: float) -> Scan:
        """Robot ``i``'s scan of the truth and of its teammates' discs (Gazebo's laser sees them)."""
        robot = self.robots[i]
        if robot.scan is not None and robot.scan_at == t:
            return robot.scan
        radius = self.scenario.robot.radius
        discs = np.array([(r.pose.x, r.pose.y, radius) for j, r in enumerate(self.robots) if j != i],
                         dtype=np.float64).reshape(-1, 3)
        if self.lidar is not None:
            scan, directions = self.lidar.scan_with_directions(robot.pose, self.noise_rngs[i], discs)
        else:
            scan = self.sensor.scan(robot.pose, self.noise_rngs[i], discs)
            directions = (np.cos(scan.angles), np.sin(scan.angles))
        robot.scan, robot.scan_at, robot.scan_directions = scan, t, directions
        return scan

    def _observe(self, t: float) -> None:
        """Each live robot's costmaps take its latest laser scan."""
        for i, robot in enumerate(self.robots):
            if not robot.alive:
                continue
            scan = self._scan(i, t)
            valid = np.isfinite(scan.ranges)
            r = np.where(valid, scan.ranges, 0.0)
            assert robot.scan_directions is not None
            dx, dy = robot.scan_directions
            points = np.stack([scan.x + r * dx, scan.y + r * dy], axis=1)
            sx, sy = scan.x, scan.y
            if self.drift is not None:  # the costmaps hold the laser in the robot's map frame
                odometry = self.drift.odometry[i]
                points = np.stack(odometry.to_map(points[:, 0], points[:, 1]), axis=1)
                sx, sy = (float(v) for v in odometry.to_map(sx, sy))
            robot.nav.observe(self.believed(i), (sx, sy), points, valid)

    def _publish(self, t: float) -> None:
        """Robots whose publication is due refresh their maps; their own navigation takes the map
        at once, the other nodes after ``timing.message_delay`` (the first map at once: a node
        starts once it has its first maps)."""
        published = False
        for i, robot in enumerate(self.robots):
            # every gmapping publishes at its first scan (t = 0: the robots' nodes are up before
            # exploration starts), then on its own clock
            due = self.publishers[i].due(t)
            if not (due or t == 0.0) or not robot.alive:
                continue
            robot.nav.update_map(robot.belief.publish(), robot.belief.published_spec)
            if self.drift is not None:
                self.drift.refresh(i, robot.belief.logodds, robot.belief.spec)
            self._maps_on_the_way.append((t + (self.delay if t > 0 else 0.0), i, robot.belief.published,
                                          robot.belief.published_spec))
            published = True
        if published:
            self.map_stamp += 1
        self._deliver_maps(t)

    def _deliver_maps(self, t: float) -> None:
        waiting = []
        for arrival, i, grid, spec in self._maps_on_the_way:
            if arrival <= t + 1e-9:
                self.received[i] = (grid, spec)
            else:
                waiting.append((arrival, i, grid, spec))
        self._maps_on_the_way = waiting

    def _merge(self, t: float) -> None:
        merged, self.merged_spec = merge_aligned(self.published_maps(), self.published_specs())
        merged.flags.writeable = False
        self.merged = merged
        self.map_stamp += 1
        if self.radio is not None:  # the robots exchange what they have at the merge period
            self.radio.exchange(self, t)
        if self.placement is not None:  # the team map with the latest placements
            self.placement.merge(self)

    def _decide(self, t: float) -> None:
        if self.radio is None and self.placement is None:
            self._send(self._ask(self.strategy, self.observation_model.observe(self, t)), t)
            return
        # limited communication or no known starts: each live robot's own instance decides on
        # what that robot knows, and only its own goal is used (docs/conditions.md)
        for i, strategy in enumerate(self.team_strategies):
            if not self.robots[i].alive:
                continue
            if self.placement is None:
                assert self.radio is not None
                goals = self._ask(strategy, self.radio.observe(self, t, i))
                self._send({i: goals[i]} if i in goals else {}, t)
                continue
            obs = self.placement.observe(self, t, i)
            goals = self._ask(strategy, obs)
            if i in goals:  # a goal on the robot's map (the team's when placed), driven to in the world
                goal = goals[i]
                point = None if goal is None else self.placement.to_world(
                    i, self._check_goal(self.scenario.strategy, i, goal, obs.spec))
                self._send({i: point}, t, checked=True)

    def _ask(self, strategy: Strategy, obs) -> dict:
        name = self.scenario.strategy
        try:
            goals = strategy.decide(obs)
        except Exception as exc:  # a user strategy may raise anything: the run records it
            raise StrategyError(f"strategy '{name}' raised {type(exc).__name__}: {exc}") from exc
        if not isinstance(goals, dict):
            raise StrategyError(f"strategy '{name}' returned {type(goals).__name__}, not a dict")
        for index in goals:
            if not isinstance(index, (int, np.integer)) or not 0 <= index < len(self.robots):
                raise StrategyError(f"strategy '{name}' returned a goal for unknown robot {index!r}")
        return {int(index): goal for index, goal in goals.items()}

    def _send(self, goals: dict, t: float, checked: bool = False) -> None:
        """Goals are checked (unless ``checked``) and sent; they reach navigation after
        ``timing.message_delay``."""
        name = self.scenario.strategy
        for index, goal in goals.items():
            if not self.robots[index].alive:
                continue
            point = goal if goal is None or checked else self._check_goal(name, index, goal)
            self._goals_on_the_way.append((t + self.delay, index, point))
        self._deliver_goals(t)

    def _deliver_goals(self, t: float) -> None:
        """Goals whose message has arrived reach their robot's navigation, in the order sent."""
        if not self._goals_on_the_way:
            return
        waiting = []
        for arrival, index, point in self._goals_on_the_way:
            if arrival > t + 1e-9:
                waiting.append((arrival, index, point))
                continue
            robot = self.robots[index]
            if not robot.alive:
                continue
            if point is None:
                robot.nav.cancel()
                continue
            cell = self.spec.cell_of(*point)
            if point != robot.nav.goal and (not self.spec.contains_cell(*cell)
                                            or self.truth_data[cell] != FREE):
                self.goals_in_walls += 1  # still sent: navigation aborts it, as move_base would
            robot.nav.send_goal(point, self.believed(index), t)
        self._goals_on_the_way = waiting

    def _check_goal(self, name: str, index: int, goal, spec: GridSpec | None = None) -> Point:
        """``goal`` as a point on ``spec`` (default: the merged map's), or a StrategyError."""
        try:
            x, y = float(goal[0]), float(goal[1])
        except (TypeError, ValueError, IndexError):
            raise StrategyError(f"strategy '{name}' returned {goal!r} for robot {index + 1}, "
                                "not a point (x, y)") from None
        # the strategy sees the merged map: a goal on it (even beyond the world's outer wall,
        # where gmapping's map reaches) is sent, as any goal on /map is
        spec = self.merged_spec if spec is None else spec
        if not (math.isfinite(x) and math.isfinite(y)) or not spec.contains_point(x, y):
            x0, x1, y0, y1 = spec.bounds
            raise StrategyError(f"strategy '{name}' returned goal ({x:.2f}, {y:.2f}) for robot "
                                f"{index + 1}, off the map (x {x0:g}..{x1:g}, y {y0:g}..{y1:g})")
        return Point(x, y)

    def _navigate(self, t: float) -> None:
        for i, robot in enumerate(self.robots):
            if not robot.alive:
                continue
            believed = self.poses()
            mates = [(p.x, p.y) for j, p in enumerate(believed) if j != i]
            robot.command = robot.nav.step(believed[i], t, mates, robot.blocked_by_robot,
                                           robot.bumped, robot.v, robot.w)

    def _evaluate(self, t: float, progress: ProgressFn | None) -> str | None:
        # the merged map's cells on the truth's grid, compared where they are (cells it does not
        # reach are unknown there, never an explorable cell's value)
        shared = overlap(self.merged_spec, self.spec)
        correct = 0 if shared is None else self.explorable.correct_part(self.merged[shared[1]],
                                                                        *shared[0])
        n = max(self.explorable.count, 1)
        completeness = correct / n
        known = int(np.count_nonzero(self.merged != -1))
        area = known * self.spec.resolution**2
        poses = [(r.pose.x, r.pose.y, r.pose.yaw) for r in self.robots]
        self.trace.add(t, completeness, area, area / self.thesis_total_m2, poses,
                       [r.distance for r in self.robots])
        if self.drift is not None:
            self.trace.add_extra(self.drift.errors([r.pose for r in self.robots]))
        if progress is not None:
            progress(t, completeness)
        live = [r.nav.status for r in self.robots if r.alive]
        return self.stop_rule.check(t, completeness, correct, live)

    def step(self, step: int, progress: ProgressFn | None = None) -> str | None:
        """Simulation step ``step`` (0, 1, ...) through every phase, in order; the stop reason of
        the evaluation if one ran and ended the run, else None. :meth:`run` calls it in a loop."""
        t = self.begin_step(step)
        if self.decide.due(t):
            self._decide(t)
        return self.end_step(t, progress)

    def begin_step(self, step: int) -> float:
        """The phases of step ``step`` before the decision (failures, move, sense, publish,
        merge); returns the step's time [s]. With :meth:`end_step` it lets a caller that must
        answer the decision itself (the RL environment, ``mrexplore.env``) stop between the two
        halves of a step."""
        t = self.now = step * self.dt
        for index, at in self.failures.items():
            if t >= at - 1e-9 and self.robots[index].alive:
                self.take_out(index)
        if step > 0:
            self._move()
        self._sense(t)
        self._publish(t)
        if self.merge.due(t):
            self._merge(t)
        if self.placement is not None and self.estimation.due(t):
            self.placement.estimate(self, t)
        return t

    def end_step(self, t: float, progress: ProgressFn | None = None) -> str | None:
        """The phases of the step at time ``t`` [s] after the decision (goals that arrive,
        observe, navigate, evaluate); the stop reason as :meth:`step` returns it."""
        self._deliver_goals(t)
        if self.observe.due(t):
            self._observe(t)
        self._navigate(t)
        # the evaluator's own clock, and once more at the time limit so that no run overshoots it
        due = self.evaluate.due(t) or abs(t - self.scenario.sim.max_time) < self.dt / 2
        reason = self._evaluate(t, progress) if due else None
        for observer in self.observers:
            observer(self, t)
        return reason

    def _goal_tolerance(self) -> float:
        """What the active controller counts as reached: TrajectoryPlannerROS's
        xy_goal_tolerance, or the follower's nav.goal_tolerance."""
        sc = self.scenario
        return sc.local.xy_goal_tolerance if sc.nav.controller == "rollout" else sc.nav.goal_tolerance

    def team_info(self) -> TeamInfo:
        """What the strategy is told before the run: what a ROS node knows before the maps
        arrive (the resolution, the launch file's initial map boxes, and, for rrt_exploration,
        the region its operator clicks)."""
        return TeamInfo(n_robots=len(self.robots), start_poses=tuple(self.starts),
                        resolution=self.spec.resolution, robot_radius=self.scenario.robot.radius,
                        sensor_range=min(self.scenario.mapping.used_range,
                                         self.scenario.lidar.range_max),
                        goal_tolerance=self._goal_tolerance(),
                        initial_specs=tuple(r.belief.anchor for r in self.robots),
                        region=self.spec.bounds, vary=self.scenario.timing.vary)

    # -- the loop ----------------------------------------------------------------------------
    def run(self, progress: ProgressFn | None = None) -> RunResult:
        """Run to a stop reason and return the result."""
        error = None
        reason = None
        step = 0
        try:
            team = self.team_info()
            if self.radio is None and self.placement is None:
                self.strategy.reset(team, self.strategy_rng)
            else:  # each robot runs a copy of the strategy as it is now (a wrapper included)
                self.team_strategies = [copy.deepcopy(self.strategy) for _ in self.robots]
                for strategy, rng in zip(self.team_strategies, self.team_rngs, strict=True):
                    strategy.reset(team, rng)
            while reason is None:
                reason = self.step(step, progress)
                step += 1
        except StrategyError as exc:
            reason, error = "error", str(exc)
            if not self.trace.time or self.trace.time[-1] != step * self.dt:
                self._evaluate(step * self.dt, None)
        return self._result(reason, error)

    def _result(self, reason: str, error: str | None) -> RunResult:
        sc = self.scenario
        robot_maps = [r.belief.published for r in self.robots]  # as published, arrived or not
        evidence = Evidence(
            trace=self.trace, stop_at=sc.sim.stop_at,
            distances=tuple(r.distance for r in self.robots), merged=self.merged,
            robot_maps=tuple(robot_maps), truth=self.world.truth.data,
            merged_spec=self.merged_spec,
            robot_specs=tuple(r.belief.published_spec for r in self.robots),
            truth_spec=self.spec,
            resolution=self.spec.resolution, explorable_cells=self.explorable.count,
            thesis_total_m2=self.thesis_total_m2,
            goals_in_walls=self.goals_in_walls,
            goals_unreachable=sum(r.nav.unreachable for r in self.robots),
            failed_at=tuple(r.failed_at for r in self.robots),
            comms=None if self.radio is None else CommsCount(
                self.radio.messages, self.radio.bytes, tuple(self.radio.out_of_contact)),
            placement=None if self.placement is None else self.placement.count(),
            wall_time_s=time.perf_counter() - self.wall_start)
        identity = {"world": self.world.name, "start": sc.start, "strategy": sc.strategy,
                    "robots": sc.robots, "seed": sc.seed, "run_name": sc.name()}
        provenance = {"version": __version__, "start_poses": [list(p) for p in self.starts],
                      "settled_poses": [list(p) for p in self.settled],
                      "scenario": sc.to_dict()}
        metrics = run_record(identity, reason, error, evidence, provenance)
        return RunResult(scenario=sc, metrics=metrics, trace=self.trace, truth=self.world.truth,
                         robot_maps=robot_maps, merged=self.merged, start_poses=self.starts,
                         robot_specs=[r.belief.published_spec for r in self.robots],
                         merged_spec=self.merged_spec)


def run(scenario: Scenario, *, progress: ProgressFn | None = None,
        debug_dir: Path | None = None) -> RunResult:
    """Run ``scenario`` once (InputError for bad input before the run starts)."""
    return Simulation(scenario, debug_dir=debug_dir).run(progress)
