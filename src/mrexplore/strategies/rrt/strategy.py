"""RRT exploration (Umari & Mukhopadhyay, "Autonomous robotic exploration based on multiple
rapidly-exploring randomized trees", IROS 2017), faithful to ``hasauino/rrt_exploration``.

One strategy step is one simulated period of the whole ROS pipeline of ``three_robots.launch``:

1. detect  one global RRT on the merged map (never reset) and one local RRT per robot on that
           robot's own map (reset at the robot after each detection) run ``rrt_hz`` iterations
           per simulated second each;
2. filter  mean-shift clustering of the stored and new points, store replaced by the centres,
           costmap and information-gain validity tests (:mod:`rrt_filter`);
3. assign  the sequential greedy auction with its 0.5 s cool-down (:mod:`rrt_assign`).

The strategy never declares exploration finished. Parameters keep the launch file's names
(``Geta`` the global tree's eta, ``eta`` the local trees'); switches from the reference notes'
section 6.1 default to the faithful value.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from scipy import ndimage

from mrexplore.grid import FREE, Point
from mrexplore.params import ParameterError, param
from mrexplore.strategies.base import Observation, StrategySpec, TeamInfo
from mrexplore.strategies.rrt.assign import Assigner
from mrexplore.strategies.rrt.filter import FrontierFilter, costmap_margin
from mrexplore.strategies.rrt.tree import RRTDetector

if TYPE_CHECKING:
    from mrexplore.strategies.rrt.debug import RRTDebugWriter


@dataclasses.dataclass(frozen=True)
class RRTParams:
    """Parameters of ``three_robots.launch`` (master) plus the fidelity switches."""

    Geta: float = param(1.0, "global RRT steering step [m] (launch arg Geta)")
    eta: float = param(1.0, "local RRT steering step [m] (launch arg eta)")
    info_radius: float = param(1.0, "information-gain radius [m]; the filter uses half of it")
    info_multiplier: float = param(3.0, "weight of the gain [m^2] against the distance [m]")
    hysteresis_radius: float = param(3.0, "gain bonus radius around the robot [m]")
    hysteresis_gain: float = param(2.0, "gain factor within hysteresis_radius [-]")
    delay_after_assignement: float = param(0.5, "assigner sleep after each goal [s, simulated]")
    costmap_clearing_threshold: float = param(70.0, "a centre where any robot's costmap is "
                                              "above this is not published (kinetic: 50)")
    rate: float = param(10.0, "filter and assigner loops per simulated second [Hz]; the launch "
                        "file's 100 Hz was nominal, one loop is one simulator step here")
    rrt_hz: float = param(100.0, "iterations per simulated second of every RRT (hard-coded)")
    discount_unit: str = param("cell", "discount per unknown cell: 'cell' subtracts 1 "
                               "(faithful bug), 'area' subtracts res^2")
    keep_invalid_in_store: bool = param(True, "invalid centres stay in the filter's store "
                                        "(faithful); False prunes them")
    oob_value: int = param(100, "map value the trees read outside the grid (100 or -1)")
    local_tree_map: str = param("own", "local trees check edges on the robot's 'own' map "
                                "or the 'merged' map")
    local_initial_root: str = param("shared", "first root of the local trees: 'shared' "
                                    "(robot 1's start, click 5) or 'pose' (own start)")
    ros_float32_resolution: bool = param(True, "gain windows use int(r / float32(res)) like "
                                         "the Python nodes reading MapMetaData")
    footprint_padding: float = param(0.03, "costmap footprint padding [m]; inscribed radius "
                                     "= robot radius + padding")
    cost_scaling_factor: float = param(10.0, "costmap inflation decay [1/m]")
    inflation_radius: float = param(0.55, "costmap inflation radius [m]")
    root_on_free: bool = param(True, "click 5 is a user's click in known space: when robot 1's "
                               "start cell is not free on the first map, the root moves to the "
                               "nearest free cell centre (False: exactly robot 1's start)")
    kd_rebuild_every: int = param(1000, "rebuild a tree's KD index after this many inserts")
    debug_every: float = param(10.0, "simulated seconds between debug snapshots [s]")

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
        self.filter: FrontierFilter | None = None
        self.assigner: Assigner | None = None
        self.detections = np.zeros((0, 2))  # points detected in the last decide
        self._budget = 0.0
        self._last_time: float | None = None
        self._debug: RRTDebugWriter | None = None
        self._rngs: list[np.random.Generator] = []

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        """New run: empty store, assigner waiting; trees are planted at the first map."""
        p = self.params
        self.team = team
        self._rngs = rng.spawn(team.n_robots + 1)  # one independent stream per detector
        self.global_tree = None
        self.local_trees = []
        margin = costmap_margin(p.costmap_clearing_threshold,
                                team.robot_radius + p.footprint_padding,
                                p.cost_scaling_factor, p.inflation_radius)
        self.filter = FrontierFilter(team.n_robots, p.info_radius, margin,
                                     p.keep_invalid_in_store, p.ros_float32_resolution)
        self.assigner = Assigner(team.n_robots, p.info_radius, p.info_multiplier,
                                 p.hysteresis_radius, p.hysteresis_gain,
                                 p.delay_after_assignement, p.discount_unit,
                                 p.ros_float32_resolution)
        self.detections = np.zeros((0, 2))
        self._budget = 0.0
        self._last_time = None
        if self._debug is not None:
            self._debug.reset()

    def _plant(self, obs: Observation) -> None:
        """Create the trees once the first maps arrived (the detectors wait for a map)."""
        assert self.team is not None
        p, team = self.params, self.team
        region = team.spec.bounds
        root = self._root(obs.merged, obs, team.start_poses[0])
        self.global_tree = RRTDetector(root, p.Geta, region, self._rngs[0], local=False,
                                       rebuild_every=p.kd_rebuild_every)
        self.local_trees = []
        for i in range(team.n_robots):
            start = root
            if p.local_initial_root == "pose":
                start = self._root(self._tree_map(obs, i), obs, team.start_poses[i])
            self.local_trees.append(RRTDetector(start, p.eta, region, self._rngs[i + 1],
                                                local=True, rebuild_every=p.kd_rebuild_every))

    def _root(self, grid: np.ndarray, obs: Observation, pose) -> np.ndarray:
        """The start point itself, or the nearest free cell centre when ``root_on_free``."""
        point = np.array([pose[0], pose[1]], dtype=float)
        if not self.params.root_on_free:
            return point
        cell = obs.spec.cell_of(point[0], point[1])
        if not obs.spec.contains_cell(*cell) or grid[cell] == FREE or not (grid == FREE).any():
            return point
        _, (rows, cols) = ndimage.distance_transform_edt(grid != FREE, return_indices=True)
        return np.array(obs.spec.point_of(rows[cell], cols[cell]), dtype=float)

    def _tree_map(self, obs: Observation, i: int) -> np.ndarray:
        return obs.robot_maps[i] if self.params.local_tree_map == "own" else obs.merged

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        """Detect, filter and assign for one period; returns the goals sent in it."""
        if self.filter is None or self.assigner is None:
            raise RuntimeError("RRTExploration.decide() called before reset()")
        if self.global_tree is None:
            self._plant(obs)
        self.detections = self._detect(obs, self._iterations(obs.time))
        self.filter.add(self.detections)
        published = self.filter.cycle(obs.merged, obs.robot_maps, obs.spec, obs.map_stamp)
        goals = self.assigner.tick(obs, published)
        if self._debug is not None:
            self._debug.observe(self, obs, goals)
        return dict(goals)

    def enable_debug(self, out_dir: Path) -> None:
        """Write trees, points, centres and assignments under ``out_dir`` (data and pictures)."""
        from mrexplore.strategies.rrt.debug import RRTDebugWriter

        self._debug = RRTDebugWriter(Path(out_dir), self.params.debug_every)

    def _iterations(self, time: float) -> int:
        """RRT iterations per tree for this period: ``rrt_hz * elapsed``, fraction carried."""
        # before the first call the detectors ran for one period
        last = time - 1.0 / self.rate_hz if self._last_time is None else self._last_time
        elapsed = max(time - last, 0.0)
        self._last_time = time
        self._budget += self.params.rrt_hz * elapsed
        n = int(round(self._budget))
        self._budget -= n
        return n

    def _detect(self, obs: Observation, n_iter: int) -> np.ndarray:
        """Run every detector; their points in the order global, robot 1, robot 2, ..."""
        assert self.global_tree is not None
        p = self.params
        found = [self.global_tree.run(obs.merged, obs.spec, n_iter, (0.0, 0.0), p.oob_value)]
        for i, tree in enumerate(self.local_trees):
            grid = self._tree_map(obs, i)
            home = (obs.poses[i].x, obs.poses[i].y)
            found.append(tree.run(grid, obs.spec, n_iter, home, p.oob_value))
        return np.concatenate(found)


SPEC = StrategySpec(
    "rrt", "rrt_exploration (Umari & Mukhopadhyay 2017): global + local RRT frontier "
    "detectors, mean-shift filter, greedy auction; faithful", RRTParams, RRTExploration,
    hooks=("debug",))
