"""RRT exploration (Umari & Mukhopadhyay, "Autonomous robotic exploration based on multiple
rapidly-exploring randomized trees", IROS 2017), faithful to ``hasauino/rrt_exploration``.

One strategy step is one simulated period of the whole ROS pipeline of ``three_robots.launch``:

1. detect  one global RRT on the merged map (never reset) and one local RRT per robot on that
           robot's own map (reset at the robot after each detection) run ``rrt_hz`` iterations
           per simulated second each;
2. filter  mean-shift clustering of the stored and new points, store replaced by the centres,
           costmap and information-gain validity tests (:mod:`rrt_filter`);
3. assign  the sequential greedy auction with its 0.5 s cool-down (:mod:`rrt_assign`).

Nothing runs before the operator's five clicks (``clicked_point_delay``); with
``compute_time`` the filter's and assigner's cycles take the simulated time their work took in
the original, and points arriving during a MeanShift are lost (:mod:`timing`).

The strategy never declares exploration finished. Parameters keep the launch file's names
(``Geta`` the global tree's eta, ``eta`` the local trees'); switches from the reference notes'
section 6.1 default to the faithful value.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mrexplore.grid import FREE, GridSpec, Point
from mrexplore.params import ParameterError, param
from mrexplore.strategies.base import Observation, StrategySpec, TeamInfo
from mrexplore.strategies.rrt.assign import Assigner
from mrexplore.strategies.rrt.filter import (
    FOOTPRINT,
    FOOTPRINT_RADIUS,
    FrontierFilter,
    costmap_margin,
    padded_inscribed_radius,
)
from mrexplore.strategies.rrt.timing import AssignerClock, ComputeTime, FilterClock
from mrexplore.strategies.rrt.tree import RRTDetector

if TYPE_CHECKING:
    from mrexplore.strategies.rrt.debug import RRTDebugWriter


@dataclasses.dataclass(frozen=True)
class RRTParams:
    """Parameters of ``three_robots.launch`` (master) plus the fidelity switches."""

    Geta: float = param(1.0, "global RRT steering step [m] (launch arg Geta)", gt=0.0)
    eta: float = param(1.0, "local RRT steering step [m] (launch arg eta)", gt=0.0)
    info_radius: float = param(1.0, "information-gain radius [m]; the filter uses half of it", gt=0.0)
    info_multiplier: float = param(3.0, "weight of the gain [m^2] against the distance [m]", ge=0.0)
    hysteresis_radius: float = param(3.0, "gain bonus radius around the robot [m]", ge=0.0)
    hysteresis_gain: float = param(2.0, "gain factor within hysteresis_radius [-]", ge=0.0)
    delay_after_assignement: float = param(0.5, "assigner sleep after each goal [s, simulated]", ge=0.0)
    costmap_clearing_threshold: float = param(70.0, "a centre where any robot's costmap is "
                                              "above this is not published (kinetic: 50)", ge=0.0, le=100.0)
    rate: float = param(10.0, "filter and assigner loops per simulated second [Hz]; the launch "
                        "file's 100 Hz was nominal, one loop is one simulator step here", gt=0.0)
    rrt_hz: float = param(100.0, "iterations per simulated second of every RRT (hard-coded)", gt=0.0)
    discount_unit: str = param("cell", "discount per unknown cell: 'cell' subtracts 1 "
                               "(faithful bug), 'area' subtracts res^2", choices=("cell", "area"))
    keep_invalid_in_store: bool = param(True, "invalid centres stay in the filter's store "
                                        "(faithful); False prunes them")
    oob_value: int = param(100, "map value the trees read outside the grid (100 or -1)", choices=(100, -1))
    local_tree_map: str = param("own", "local trees check edges on the robot's 'own' map "
                                "or the 'merged' map", choices=("own", "merged"))
    local_initial_root: str = param("shared", "first root of the local trees: 'shared' "
                                    "(robot 1's start, click 5) or 'pose' (own start)",
                                    choices=("shared", "pose"))
    ros_float32_resolution: bool = param(True, "gain windows use int(r / float32(res)) like "
                                         "the Python nodes reading MapMetaData")
    footprint_padding: float = param(0.01, "costmap footprint padding [m] (navigation.launch); "
                                     "the costmap test's inscribed radius is that of the padded "
                                     "octagon footprint (0.1772 m for robot.radius 0.18)", ge=0.0, lt=1.0)
    cost_scaling_factor: float = param(10.0, "costmap inflation decay [1/m]", ge=0.0)
    inflation_radius: float = param(0.55, "costmap inflation radius [m]", ge=0.0)
    root_on_free: bool = param(True, "click 5 is a user's click in known space: when robot 1's "
                               "start cell is not free on the first map, the root moves to the "
                               "nearest free cell centre (False: exactly robot 1's start)")
    clicked_point_delay: float = param(
        8.6, "mean simulated time [s] until the operator has clicked the 5 boundary points the "
        "detectors wait for (global_rrt_detector.cpp:132): the thesis logs' earliest robot "
        "movement per run (10.28 s, 13 runs) minus our own latency after the clicks (1.69 s)",
        ge=0.0)
    clicked_point_spread: float = param(
        2.2, "half width [s] of the uniform spread of clicked_point_delay, drawn per run: the "
        "logs' 1.76 s standard deviation of the earliest movement, less our own 1.24 s after "
        "the clicks", ge=0.0)
    compute_time: bool = param(True, "the filter's and assigner's work takes simulated time "
                               "(faithful); False: one loop of each per strategy step, no loss")
    node_rate: float = param(100.0, "the filter's and assigner's loop 'rate' [Hz] "
                             "(three_robots.launch), used with compute_time", gt=0.0)
    meanshift_s_per_point: float = param(1.05e-3, "filter MeanShift time per input point [s] "
                                         "(measured, see docs/fidelity.md)", ge=0.0)
    filter_s_per_centroid: float = param(0.18e-3, "filter check time per centre at 0.1 m "
                                         "cells [s] (measured)", ge=0.0)
    assign_s_base: float = param(2.0e-3, "assigner cycle time without centroids [s] "
                                 "(measured)", ge=0.0)
    assign_s_per_centroid: float = param(0.55e-3, "assigner time per centroid at 0.1 m cells "
                                         "[s] (measured)", ge=0.0)
    gain_s_per_cell: float = param(1.0e-6, "informationGain time per window cell [s]: scales "
                                   "the per-centroid times to other resolutions (measured)", ge=0.0)
    kd_rebuild_every: int = param(1000, "rebuild a tree's KD index after this many inserts", ge=1)
    debug_every: float = param(10.0, "simulated seconds between debug snapshots [s]", gt=0.0)

    def __post_init__(self) -> None:
        choices = {"discount_unit": ("cell", "area"), "local_tree_map": ("own", "merged"),
                   "local_initial_root": ("shared", "pose")}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ParameterError(f"rrt.{name}: {getattr(self, name)!r} is not one of "
                                     f"{', '.join(map(repr, allowed))}")
        for name in ("Geta", "eta", "info_radius", "rate", "rrt_hz", "debug_every"):
            if not getattr(self, name) > 0:
                raise ParameterError(f"rrt.{name} must be positive, got {getattr(self, name)}")
        if self.kd_rebuild_every < 1:
            raise ParameterError("rrt.kd_rebuild_every must be at least 1")


class RRTExploration:
    """The rrt_exploration pipeline as one strategy (see the module docstring)."""

    def __init__(self, params: RRTParams | None = None) -> None:
        self.params = params if params is not None else RRTParams()
        self.rate_hz = self.params.rate
        self.team: TeamInfo | None = None
        self.global_tree: RRTDetector | None = None
        self.local_trees: list[RRTDetector] = []
        # robot index -> (its published map, its spec, the merged spec, the map pasted on it)
        self._on_merged: dict[int, tuple[np.ndarray, GridSpec, GridSpec, np.ndarray]] = {}
        self.filter: FrontierFilter | None = None
        self.assigner: Assigner | None = None
        self.detections = np.zeros((0, 2))  # points detected in the last decide
        self._detected_at = np.zeros(0, dtype=np.int64)
        self._period_begin = 0.0  # [s] start of the detectors' last period
        self._budget = 0.0
        self._last_time: float | None = None
        self._debug: RRTDebugWriter | None = None
        self._rngs: list[np.random.Generator] = []
        self.start_time = 0.0  # [s] the detectors start once the 5 points are clicked
        self.filter_clock: FilterClock | None = None
        self.assigner_clock: AssignerClock | None = None

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        """New run: empty store, assigner waiting; trees are planted at the first map."""
        p = self.params
        self.team = team
        # one independent stream per detector, the last one for the start-up draw
        self._rngs = rng.spawn(team.n_robots + 2)
        self.global_tree = None
        self.local_trees = []
        self._on_merged = {}
        spread = p.clicked_point_spread if team.vary else 0.0
        self.start_time = p.clicked_point_delay + spread * (
            2.0 * float(self._rngs[-1].random()) - 1.0)
        self.start_time = max(self.start_time, 0.0)
        scale = team.robot_radius / FOOTPRINT_RADIUS
        footprint = [(x * scale, y * scale) for x, y in FOOTPRINT]
        margin = costmap_margin(p.costmap_clearing_threshold,
                                padded_inscribed_radius(footprint, p.footprint_padding),
                                p.cost_scaling_factor, p.inflation_radius)
        self.filter = FrontierFilter(team.n_robots, p.info_radius, margin,
                                     p.keep_invalid_in_store, p.ros_float32_resolution)
        self.assigner = Assigner(team.n_robots, p.info_radius, p.info_multiplier,
                                 p.hysteresis_radius, p.hysteresis_gain,
                                 p.delay_after_assignement, p.discount_unit,
                                 p.ros_float32_resolution)
        self.filter_clock = self.assigner_clock = None
        if p.compute_time:
            cost = ComputeTime(p.meanshift_s_per_point, p.filter_s_per_centroid, p.assign_s_base,
                               p.assign_s_per_centroid, p.gain_s_per_cell, 1.0 / p.node_rate,
                               p.info_radius, p.ros_float32_resolution)
            self.filter_clock = FilterClock(self.filter, cost)
            self.assigner_clock = AssignerClock(self.assigner, cost, p.delay_after_assignement)
        self.detections = np.zeros((0, 2))
        self._budget = 0.0
        self._last_time = None
        if self._debug is not None:
            self._debug.reset()

    def _plant(self, obs: Observation) -> None:
        """Create the trees once the first maps arrived (the detectors wait for a map)."""
        assert self.team is not None
        p, team = self.params, self.team
        region = team.region if team.region is not None else obs.spec.bounds  # the clicked area
        root = self._root(obs.merged, obs.spec, team.start_poses[0])
        self.global_tree = RRTDetector(root, p.Geta, region, self._rngs[0], local=False,
                                       rebuild_every=p.kd_rebuild_every)
        self.local_trees = []
        for i in range(team.n_robots):
            start = root
            if p.local_initial_root == "pose":
                start = self._root(*self._tree_map(obs, i), team.start_poses[i])
            self.local_trees.append(RRTDetector(start, p.eta, region, self._rngs[i + 1],
                                                local=True, rebuild_every=p.kd_rebuild_every))

    def _root(self, grid: np.ndarray, spec: GridSpec, pose) -> np.ndarray:
        """The start point itself, or the nearest free cell centre when ``root_on_free``."""
        point = np.array([pose[0], pose[1]], dtype=float)
        if not self.params.root_on_free:
            return point
        cell = spec.cell_of(point[0], point[1])
        if not spec.contains_cell(*cell) or grid[cell] == FREE or not (grid == FREE).any():
            return point
        from scipy import ndimage  # here: a start off the free cells is rare, the import is 0.2 s

        _, (rows, cols) = ndimage.distance_transform_edt(grid != FREE, return_indices=True)
        return np.array(spec.point_of(rows[cell], cols[cell]), dtype=float)

    def _tree_map(self, obs: Observation, i: int) -> tuple[np.ndarray, GridSpec]:
        """The map robot ``i``'s local tree grows on, with its own geometry."""
        if self.params.local_tree_map == "own":
            return obs.robot_maps[i], obs.robot_spec(i)
        return obs.merged, obs.spec

    def _robot_maps_on_merged(self, obs: Observation) -> tuple[np.ndarray, ...]:
        """Each robot map on the merged map's cells (the filter tests them with its geometry;
        the merged map covers every robot map, so nothing is lost). A robot's map is pasted
        again only when it or the merged map's geometry changed (published maps are new
        read-only arrays; the filter only reads the pasted ones)."""
        if not obs.robot_specs or all(s == obs.spec for s in obs.robot_specs):
            return obs.robot_maps
        out = []
        for i, grid in enumerate(obs.robot_maps):
            kept = self._on_merged.get(i)
            if kept is None or kept[0] is not grid or kept[1] != obs.robot_spec(i) or kept[2] != obs.spec:
                pasted = obs.robot_map_on(i)
                pasted.flags.writeable = False
                kept = self._on_merged[i] = (grid, obs.robot_spec(i), obs.spec, pasted)
            out.append(kept[3])
        return tuple(out)

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        """Detect, filter and assign for one period; returns the goals sent in it."""
        if self.filter is None or self.assigner is None:
            raise RuntimeError("RRTExploration.decide() called before reset()")
        if obs.time + 1e-9 < self.start_time:
            return {}  # the detectors wait for the clicks, every other node for a point
        if self.global_tree is None:
            self._plant(obs)
        n_iter = self._iterations(obs.time)
        self.detections = self._detect(obs, n_iter)
        if self.filter_clock is None or self.assigner_clock is None:
            self.filter.add(self.detections)
            published = self.filter.cycle(obs.merged, self._robot_maps_on_merged(obs), obs.spec,
                                          obs.map_stamp)
            goals = self.assigner.tick(obs, published)
        else:
            begin = self._period_begin
            step = (obs.time - begin) / n_iter if n_iter else 0.0
            # each detector loops at 100 Hz with its own phase and jitter: a point falls
            # anywhere within its iteration's slot (without it the detectors' and the
            # filter's 100 Hz phases lock, and a cycle loses all points or none)
            times = begin + (self._detected_at + self._rngs[-1].random(len(self.detections))) * step
            order = np.argsort(times, kind="stable")
            self.filter_clock.add(self.detections[order], times[order])
            self.filter_clock.advance(obs.time, obs.merged, self._robot_maps_on_merged(obs),
                                      obs.spec, obs.map_stamp)
            goals = self.assigner_clock.advance(obs, self.filter_clock)
        if self._debug is not None:
            self._debug.observe(self, obs, goals)
        return dict(goals)

    def enable_debug(self, out_dir: Path) -> None:
        """Write trees, points, centres and assignments under ``out_dir`` (data and pictures)."""
        from mrexplore.strategies.rrt.debug import RRTDebugWriter

        self._debug = RRTDebugWriter(Path(out_dir), self.params.debug_every)

    def _iterations(self, time: float) -> int:
        """RRT iterations per tree for this period: ``rrt_hz * elapsed``, fraction carried."""
        # before the first call the detectors ran for one period, but not before the clicks
        first = time - 1.0 / self.rate_hz
        if self.start_time > 0:
            first = max(first, self.start_time)
        last = first if self._last_time is None else self._last_time
        self._period_begin = last
        elapsed = max(time - last, 0.0)
        self._last_time = time
        self._budget += self.params.rrt_hz * elapsed
        n = int(round(self._budget))
        self._budget -= n
        return n

    def _detect(self, obs: Observation, n_iter: int) -> np.ndarray:
        """Run every detector; their points in the order global, robot 1, robot 2, ...

        ``_detected_at`` receives the iteration of each point within this period.
        """
        assert self.global_tree is not None
        p = self.params
        trees = [self.global_tree, *self.local_trees]
        found = [self.global_tree.run(obs.merged, obs.spec, n_iter, (0.0, 0.0), p.oob_value)]
        for i, tree in enumerate(self.local_trees):
            grid, spec = self._tree_map(obs, i)
            home = (obs.poses[i].x, obs.poses[i].y)
            found.append(tree.run(grid, spec, n_iter, home, p.oob_value))
        self._detected_at = np.concatenate([t.detected_at for t in trees])
        return np.concatenate(found)


SPEC = StrategySpec(
    "rrt", "rrt_exploration (Umari & Mukhopadhyay 2017): global + local RRT frontier "
    "detectors, mean-shift filter, greedy auction; faithful", RRTParams, RRTExploration,
    hooks=("debug",))
