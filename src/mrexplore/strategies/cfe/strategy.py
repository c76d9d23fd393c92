"""CFE: Coordinated Frontier Exploration, the seed thesis' exploration module (sections 4.1-4.3).

Faithful to the seed's public code (``cfe_module``, package ``fyp_api``) where it differs from the
thesis text; see ``reference/cfe_as_implemented.md`` section 4. Per decision (``iter_freq``):

1. **Detector** (:mod:`.cfe_detect`) on the *merged* map: Sobel frontier cells, radius clustering,
   centroids pushed into the unknown, ``ig`` = size / largest size. Every robot's detector sees the
   same merged map, so their lists are identical and the filter's point-keyed map collapses them:
   it runs once per decision.
2. **Filter** (:mod:`.cfe_filter`) against each robot's own *published* map: gradient walk,
   ``exclude``, metric clustering. The last non-empty result is kept (the assigner publishes only
   non-empty lists); until one exists, robots fall back to their own centroids.
3. **Allocator** (:mod:`.cfe_allocate`) per robot: validation on the merged map, straight-line
   path cost, goal and pose discounts from the teammates, utility ranking.
4. **Goal management** per robot (``Robot::explore`` / ``setNewGoal``): a new goal is taken from
   the ranking only if the robot has none, its counter reached ``goal_horizon``, or it is in
   recovery. Every ``distrate`` iterations the distance travelled in the window is checked; under
   ``stuck_dist`` the robot skips re-ranking that iteration and re-selects at once from the previous
   ranking (no blacklist). Taking a goal *pops* it from the ranking, and an empty new ranking keeps
   the old one. Robot ``k`` (0-based) starts once it has seen at least ``k`` teammates' goals
   (``goalReceived``, robot.h:71, is never initialised and read at robot.cpp:312: modelled as the
   common outcome, false, so the wait applies; the seed's logs show the stagger r1 < r2 < r3). No
   explicit goal-reached test: the goal is re-sent every iteration (``resend_goals``;
   Planner.cpp:117-124 calls ``sendGoal`` at every iteration that has a goal, and move_base
   restarts it each time), and it changes at the next re-selection.

Teammates' goals are the last goal each teammate published (``obs.goals``, remembered when the
navigation drops one, as the original's ``teamGoalPose`` never forgets); they and the poses come
from the observation, so a goal chosen in this decision is seen by the others at the next one. That
one-iteration latency is the original's message flow, deliberately not "asynchronous robots
deciding in turn": each node's loop is ``spinOnce`` (teammates' ``/frontier/goal`` callbacks), then
``execute`` (poses and ``teamGoalPose`` snapshot, ranking, and only at its end ``sendGoal`` +
publish), and ``execute`` fills the iteration (1.2-1.5 s against the 1 Hz rate). Every teammate
goal a robot ranks against was therefore chosen from a snapshot at least one ``execute`` older than
the robot's own snapshot; no robot ever reacts to a choice made from the same snapshot, which is
what deciding in turn within one call (or at sub-iteration phase offsets without that delay) would
add. The staggered start likewise offsets the robots by whole iterations (robot k starts after
robot k-1's first goal arrived), so their ``goal_horizon`` re-selections fall in different
iterations, as here (robot 0 at decisions 4, 8, ..., robot 1 at 5, 9, ..., robot 2 at 6, 10, ...);
only a recovery re-selection can coincide with a teammate's. Goal sharing is allowed: a robot takes
a teammate's goal when its utility, discounted by that goal (``d = 1``), still ranks first, and the
robot that held it sees it discounted at its own next re-selection and may leave it (no
exclusivity, no bonus for keeping a goal; a robot's own goal and pose are not in its own discount).
Robots standing where those two rankings flip swap goals back and forth.

With ``ros_int_params`` the original's C++ ``int`` fields are reproduced: ``search_radius`` is
read into an ``int`` (roscpp rounds 7.5 to 8 m), the pose damping distance is ``search_radius / 4``
in integer division, and the map diagonal is truncated to whole cells.

The cost normaliser is the diagonal [cells] of the merged map this decision receives
(``EP.maxDist = sqrt(envWidth^2 + envHeight^2)`` from the received map's width and height,
environment.cpp:177, 187): the union of gmapping maps, so it grows during a run. The filter's list
reaches the allocator ``filter_latency`` iterations late: each robot publishes its centroids,
the assigner filters them in its own loop and the robot reads the list at its next ``spinOnce``
(environment.cpp:953-1013, assigner.cpp:374-434). Goals are cell corners in float32
(``goal_point``, environment.cpp:766-779).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mrexplore.grid import GridSpec, Point, Pose
from mrexplore.params import ParameterError, did_you_mean, field_names, param, replace_checked
from mrexplore.strategies.base import Observation, StrategySpec, TeamInfo
from mrexplore.strategies.cfe.allocate import (
    Candidate,
    CentroidCells,
    TargetTable,
    Weights,
    centroid_cells,
    rank_table,
    targets_of,
)
from mrexplore.strategies.cfe.detect import Centroid, Detection, detect
from mrexplore.strategies.cfe.filter import FilterResult, filter_centroids

if TYPE_CHECKING:
    from mrexplore.strategies.cfe.debug import DebugWriter


@dataclasses.dataclass(frozen=True)
class CFEParams:
    """CFE parameters under the thesis' names; defaults = the repository's
    ``2d_frontier_exploration.yaml`` and the code's constants (preset ``cfe``)."""

    frontier_thres: float = param(4.0, "Sobel magnitude at or above which an unknown cell is a "
                                       "frontier (yaml: frontier_threshold)", ge=0.0)
    upper_thres: float = param(8.0, "Sobel magnitude above which a cell is next to an obstacle "
                                    "(code: UPPERTHRESHOLD)", ge=0.0)
    cluster_rad: int = param(5, "[cells] detector clustering window: the neighbours of cell v are "
                                "the frontier cells in [v-r, v+r-1] on both axes (thesis 0.5 m)", ge=1)
    cluster_size: int = param(5, "a detector cluster is kept only with more than this many cells", ge=0)
    unknown_cell_thres: int = param(5, "a cell counts as unknown (centroid push, allocator check) "
                                       "with more than this many of 8 neighbours unknown", ge=0, le=8)
    walk_steps: int = param(3, "[cells] filter gradient walk: steps forward, then back", ge=1)
    unknown_thres: int = param(2, "filter: a non-frontier centroid is kept only with more than "
                                  "this many of 8 neighbours unknown in every robot map", ge=0, le=8)
    cluster_rad_m: float = param(3.0, "[m] filter: centroids closer than this are merged", gt=0.0)
    cluster_grad: float = param(0.5, "[rad] filter: ... if their gradient angles differ by at "
                                     "most this", ge=0.0, le=math.pi)
    info_rad: float = param(7.5, "[m] discount radius, 'analogous to laser range' "
                                 "(yaml: search_radius)", gt=0.0)
    obs_mult: float = param(7.0, "path cost per cell through unknown or occupied cells", ge=0.0)
    oob_mult: float = param(2.0, "path cost per cell outside the map", ge=0.0)
    cost_path: str = param("straight", "path of the cost: 'straight' (the original's navfn on an "
                           "empty costmap) or 'planned' (cheapest path over the merged map, "
                           "walls impassable, as thesis 4.3 and Fig. 9 describe)",
                           choices=("straight", "planned"))
    c_weight: float = param(3.0, "utility weight of the cost", ge=0.0)
    d_weight: float = param(1.5, "utility weight of the discount", ge=0.0)
    i_weight: float = param(0.4, "utility weight of the information gain", ge=0.0)
    goal_horizon: int = param(4, "[iterations] keep a goal this long before re-selecting", ge=1)
    distrate: int = param(5, "[iterations] window of the stuck check", ge=1)
    stuck_dist: float = param(0.1, "[m] moving less than this in a window forces re-selection", ge=0.0)
    iter_freq: float = param(0.74, "[Hz] decision rate of every robot's exploration module: "
                             "the yaml asks for 1 Hz, the logs show 1.2-1.5 s per iteration "
                             "(its computation); 0.74 Hz = 1.35 s, the observed period", gt=0.0)
    comm_radius: float = param(900.0, "[m] teammates farther than this are not seen", gt=0.0)
    staggered_start: bool = param(True, "robot k (0-based) waits for k teammates' goals")
    startup_delay: float = param(2.95, "[s] simulated time before the modules' first iteration "
                                 "(isInitialised waits for the merged map, which waits for every "
                                 "robot's map and distance): the logs' earliest first move "
                                 "(5.45 s, 15 runs) minus ours without it (2.50 s)", ge=0.0)
    startup_spread: float = param(1.5, "[s] half width of the uniform spread of startup_delay, "
                                  "drawn per run (the logs' 1.10 s standard deviation of the "
                                  "earliest first move, less ours without it, 0.69 s)", ge=0.0)
    ros_int_params: bool = param(True, "reproduce the C++ int fields: info_rad rounded (7.5 -> "
                                       "8 m), damping info_rad/4 integer-divided, diagonal "
                                       "truncated")
    debug_plot_every: int = param(10, "with enable_debug: draw every N-th decision (0: never)", ge=0)
    resend_goals: bool = param(True, "return every robot's goal at every iteration, changed or not "
                               "(Planner.cpp:117-124 sendGoal each iteration; navigation restarts "
                               "a re-sent goal as move_base does); False: only changed goals")
    filter_latency: int = param(1, "[iterations] age of the filter's list the allocator ranks: "
                                "the assigner filters centroids published in earlier iterations and "
                                "the robot reads its list at the next spinOnce (environment.cpp:"
                                "953-1013); 0: this iteration's", ge=0, le=10)
    goal_point: str = param("corner", "where in its cell a goal is sent: 'corner' (lower-left, "
                            "float32, the original's coordToPoint, environment.cpp:766-779) or "
                            "'centre'", choices=("corner", "centre"))


# Goals closer than this [m] are the same goal (re-sending it would change nothing).
_SAME_GOAL_M = 1e-6

# Appendix F of the thesis: "ROS Parameters, Definition and Default Values".
THESIS_PRESET: tuple[tuple[str, Any], ...] = (
    ("frontier_thres", 4.0),
    ("upper_thres", 8.0),
    ("cluster_rad", 5),  # 0.5 m at the maps' 0.1 m/cell
    ("unknown_thres", 2),
    ("cluster_rad_m", 1.0),
    ("cluster_grad", 0.5),
    ("info_rad", 10.0),
    ("obs_mult", 5.0),
    ("d_weight", 1.0),
    ("c_weight", 1.5),
    ("i_weight", 0.8),
)

# Original key (2d_frontier_exploration.yaml, read by the C++ nodes) -> CFEParams field.
ROS_KEYS: dict[str, str] = {
    "frontier_threshold": "frontier_thres",
    "cluster_rad": "cluster_rad",
    "cluster_size": "cluster_size",
    "cluster_rad_m": "cluster_rad_m",
    "search_radius": "info_rad",
    "obs_mult": "obs_mult",
    "oob_mult": "oob_mult",
    "c_weight": "c_weight",
    "d_weight": "d_weight",
    "i_weight": "i_weight",
    "goal_horizon": "goal_horizon",
    "iter_freq": "iter_freq",
    "comm_radius": "comm_radius",
}
# Keys of the original file that are ROS plumbing, or set by the scenario here: accepted, unused.
ROS_IGNORED_KEYS = frozenset({
    "plan_type", "shared_goal_topic", "shared_frontier_topic", "shared_status_topic",
    "map_merged_topic", "scan_topic", "base_name", "global_frame", "team_size",
    "expiration_time", "local_range", "og_resolution", "waypoint_frame", "file_path",
})


def _check(params: CFEParams) -> None:
    """Refuse values the algorithm cannot run with (ParameterError naming the field)."""
    positive = ("cluster_rad", "walk_steps", "goal_horizon", "distrate", "iter_freq", "info_rad",
                "cluster_rad_m", "comm_radius")
    for name in positive:
        if not getattr(params, name) > 0:
            raise ParameterError(f"cfe.{name} must be > 0, got {getattr(params, name)!r}")
    for name in ("cluster_size", "unknown_thres", "unknown_cell_thres", "cluster_grad",
                 "stuck_dist", "debug_plot_every", "obs_mult", "oob_mult"):
        if getattr(params, name) < 0:
            raise ParameterError(f"cfe.{name} must be >= 0, got {getattr(params, name)!r}")
    if params.upper_thres < params.frontier_thres:
        raise ParameterError("cfe.upper_thres must be >= cfe.frontier_thres")
    if params.cost_path not in ("straight", "planned"):
        raise ParameterError(f"cfe.cost_path must be 'straight' or 'planned', got "
                             f"{params.cost_path!r}{did_you_mean(params.cost_path, ['straight', 'planned'])}")


def ros_int(value: float) -> int:
    """A double read into a C++ ``int`` by roscpp's ``getParam``: nearest, halves up."""
    return int(math.floor(value) if math.fmod(value, 1.0) < 0.5 else math.ceil(value))


def allocator_weights(params: CFEParams, spec: GridSpec) -> Weights:
    """The allocator constants for a merged map of ``spec``'s geometry (the cost normaliser is
    its diagonal in cells)."""
    diag = math.hypot(spec.cols, spec.rows)
    if params.ros_int_params:
        radius = float(ros_int(params.info_rad))
        damping = float(int(radius) // 4)
        diag = float(int(diag))
    else:
        radius, damping = params.info_rad, params.info_rad / 4.0
    return Weights(params.obs_mult, params.oob_mult, params.c_weight, params.d_weight,
                   params.i_weight, max(radius, 1e-9), damping, max(diag, 1.0),
                   params.cost_path == "planned", params.goal_point == "corner")


@dataclasses.dataclass
class _Module:
    """State of one robot's exploration module (the original's ``Robot`` fields)."""

    started: bool = False  # goalReceived: the staggered start is over
    counter: int = 0
    distcounter: int = 4  # distrate - 1, as the original: the first check comes at once ...
    dist_since: float = 1000.0  # ... and passes
    recovery: bool = False
    has_goal: bool = False
    goal: Candidate | None = None  # frontierCandidate
    queue: list[Candidate] = dataclasses.field(default_factory=list)  # closeFrontier
    last_pose: Pose | None = None


class CFE:
    """The seed's CFE exploration module for every robot of the team (deterministic once its
    start-up delay is drawn)."""

    def __init__(self, params: CFEParams | None = None) -> None:
        self.params = params or CFEParams()
        _check(self.params)
        self.rate_hz = self.params.iter_freq
        self._debug: DebugWriter | None = None
        self._team: TeamInfo | None = None

    def enable_debug(self, out_dir: Path) -> None:
        """Write each decision's frontiers, centroids, utility tables and pictures into
        ``out_dir`` (see :mod:`mrexplore.strategies.cfe.debug`)."""
        from mrexplore.strategies.cfe.debug import DebugWriter

        self._debug = DebugWriter(Path(out_dir), self.params.debug_plot_every)

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        """Start a run; CFE's only random number is its start-up delay (``startup_spread``)."""
        self._team = team
        self._rng = rng
        p = self.params
        spread = p.startup_spread if team.vary else 0.0
        self._start_at = max(p.startup_delay + spread * (2.0 * float(rng.random()) - 1.0), 0.0)
        self._weights_of: dict[GridSpec, Weights] = {}
        self._lists: list[list[Centroid]] = []  # the filter's lists on their way to the robots
        self._modules = [_Module(distcounter=self.params.distrate - 1)
                         for _ in range(team.n_robots)]
        self._team_goals: list[Point | None] = [None] * team.n_robots
        self._assigned: list[Centroid] = []
        self._decision = 0
        self._cache: dict[str, tuple[list[np.ndarray], Any]] = {}
        # this decision's centroid cells, and their targets when no robot projects any
        self._shared: tuple[int, CentroidCells, TargetTable | None] | None = None

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        """One iteration of every robot's module; returns the goals that change."""
        if self._team is None:
            raise RuntimeError("CFE.decide called before reset")
        if obs.time + 1e-9 < self._start_at:  # not initialised yet: the loop runs no execute()
            return {}
        self._decision += 1
        n = len(obs.poses)
        for j in range(n):
            module = self._modules[j]
            if module.last_pose is not None:  # addTrajectory runs before explore, always
                module.dist_since += math.dist(obs.poses[j][:2], module.last_pose[:2])
            module.last_pose = obs.poses[j]
            if obs.goals[j] is not None:
                self._team_goals[j] = obs.goals[j]
        detection, filtered = self._perceive(obs)
        changes: dict[int, Point | None] = {}
        robots_debug = []
        # one node per robot in the original: under limited communication this instance is
        # robot ``obs.me``'s node alone (docs/conditions.md)
        for i in range(n) if obs.me is None else (obs.me,):
            info = self._step_module(i, obs, detection)
            module = self._modules[i]
            if module.has_goal and module.goal is not None:
                goal = Point(module.goal.x, module.goal.y)
                current = obs.goals[i]
                if (self.params.resend_goals or current is None
                        or math.dist(current, goal) > _SAME_GOAL_M):
                    changes[i] = goal
            robots_debug.append(info)
        if self._debug is not None:
            self._debug.write(self._decision, obs.time, obs.spec, obs.merged, detection,
                              filtered, robots_debug)
        return changes

    def _perceive(self, obs: Observation) -> tuple[Detection, FilterResult]:
        """Detector on the merged map, filter on the robot maps (recomputed only on new maps)."""
        p = self.params
        detection = self._cached("detect", [obs.merged], lambda: detect(
            obs.merged, obs.spec, frontier_thres=p.frontier_thres, upper_thres=p.upper_thres,
            cluster_rad=p.cluster_rad, cluster_size=p.cluster_size,
            unknown_cell_thres=p.unknown_cell_thres))
        specs = [obs.robot_spec(i) for i in range(len(obs.robot_maps))]
        filtered = self._cached("filter", [obs.merged, *obs.robot_maps], lambda: filter_centroids(
            detection.centroids, obs.robot_maps, specs, walk_steps=p.walk_steps,
            frontier_thres=p.frontier_thres, upper_thres=p.upper_thres,
            unknown_thres=p.unknown_thres, cluster_rad_m=p.cluster_rad_m,
            cluster_grad=p.cluster_grad))
        self._lists.append(list(filtered.merged))
        if len(self._lists) > p.filter_latency:
            arrived = self._lists.pop(0)
            if arrived:  # the assigner publishes only non-empty lists
                self._assigned = arrived
        return detection, filtered

    def _weights(self, spec: GridSpec) -> Weights:
        """The allocator constants for this decision's merged map."""
        weights = self._weights_of.get(spec)
        if weights is None:
            weights = self._weights_of[spec] = allocator_weights(self.params, spec)
        return weights

    def _cached(self, key: str, arrays: list[np.ndarray], compute):
        """``compute()``, reused while ``arrays`` hold the same contents as last time."""
        hit = self._cache.get(key)
        if hit is not None and len(hit[0]) == len(arrays) and all(
            np.array_equal(a, b) for a, b in zip(hit[0], arrays, strict=True)
        ):
            return hit[1]
        value = compute()
        self._cache[key] = ([np.array(a, copy=True) for a in arrays], value)
        return value

    def _teammates(self, i: int, obs: Observation) -> tuple[list[Point], list[Pose]]:
        """Goals and poses of robot ``i``'s teammates within ``comm_radius``, in robot order."""
        me = obs.poses[i]
        goals: list[Point] = []
        poses: list[Pose] = []
        for j, pose in enumerate(obs.poses):
            if j == i or math.dist(pose[:2], me[:2]) > self.params.comm_radius:
                continue
            poses.append(pose)
            goal = self._team_goals[j]
            if goal is not None:
                goals.append(goal)
        return goals, poses

    def _ranking(self, i: int, obs: Observation, detection: Detection) -> list[Candidate]:
        """Robot ``i``'s evaluated centroids, best first (``returnFrontiers``)."""
        me = obs.poses[i]
        goals, poses = self._teammates(i, obs)
        return rank_table(self._targets(obs, detection, obs.spec.cell_of(me.x, me.y)), obs.merged,
                          obs.spec, me, goals, poses, self._weights(obs.spec))

    def _targets(self, obs: Observation, detection: Detection, robot_cell: tuple[int, int]
                 ) -> TargetTable:
        """``target_cells`` of the robot in ``robot_cell``: the centroids' cells and their
        validation are the same for every robot of a decision and computed once; only off-map
        centroids are projected per robot."""
        p = self.params
        if self._shared is None or self._shared[0] != self._decision:
            own = not self._assigned
            cells = centroid_cells(
                detection.centroids if own else self._assigned, obs.spec, detection.magnitude,
                detection.unknown_count, validate=not own, frontier_thres=p.frontier_thres,
                upper_thres=p.upper_thres, unknown_cell_thres=p.unknown_cell_thres)
            table = None if cells.off.any() else targets_of(cells, robot_cell, obs.spec.shape)
            self._shared = (self._decision, cells, table)
        _, cells, table = self._shared
        return table if table is not None else targets_of(cells, robot_cell, obs.spec.shape)

    def _step_module(self, i: int, obs: Observation, detection: Detection) -> dict[str, Any]:
        """``Robot::explore`` + ``setNewGoal`` for robot ``i``; returns its debug record."""
        p, module = self.params, self._modules[i]
        info: dict[str, Any] = {"robot": i, "pose": tuple(obs.poses[i]), "ranked": False,
                                "table": [], "chosen": None,
                                "team_goals": [tuple(g) for g in self._teammates(i, obs)[0]]}
        if not module.started:
            seen = sum(g is not None for j, g in enumerate(self._team_goals) if j != i)
            module.started = not p.staggered_start or seen >= i
        if not module.started:
            info.update(state="waiting", goal=None)
            return info
        module.counter += 1
        module.distcounter += 1
        rerank = True
        if module.distcounter == p.distrate:
            if module.dist_since <= p.stuck_dist:
                module.recovery, rerank = True, False
            module.distcounter, module.dist_since = 0, 0.0
        state = "recovery" if module.recovery else "exploring"
        if rerank:
            ranking = self._ranking(i, obs, detection)
            info.update(ranked=True, table=ranking)
            if ranking:  # an empty ranking leaves the previous queue in place
                module.queue = list(ranking)
        if not module.has_goal or module.counter >= p.goal_horizon or module.recovery:
            module.recovery = False
            module.goal = module.queue.pop(0) if module.queue else None
            module.has_goal = module.goal is not None
            info["chosen"] = module.goal
        if module.counter >= p.goal_horizon:
            module.counter = 0
        goal = module.goal if module.has_goal else None
        info.update(state=state, goal=None if goal is None else (goal.x, goal.y))
        return info


def params_from_ros_yaml(path: str | Path) -> dict[str, object]:
    """CFE overrides from a YAML shaped like the original ``2d_frontier_exploration.yaml``.

    Keys are flat (optionally under ``frontier_common:``); original names are mapped to
    :class:`CFEParams` fields (``frontier_threshold`` -> ``frontier_thres``, ``search_radius`` ->
    ``info_rad``), field names are accepted as they are, and the ROS plumbing keys (topics, frames,
    ``team_size``...) are accepted and ignored.

    Raises:
        ParameterError: a missing or malformed file, an unknown key (with a suggestion), or a value
            of the wrong type.
    """
    import yaml

    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ParameterError(f"cannot read CFE parameter file '{path}': {err}") from None
    if isinstance(data, dict) and set(data) == {"frontier_common"}:
        data = data["frontier_common"]
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ParameterError(f"'{path}': expected a mapping of parameter names to values")
    fields = field_names(CFEParams)
    known = sorted({*ROS_KEYS, *fields, *ROS_IGNORED_KEYS})
    overrides: dict[str, object] = {}
    for key, value in data.items():
        name = str(key)
        if name in ROS_IGNORED_KEYS:
            continue
        field = ROS_KEYS.get(name, name if name in fields else None)
        if field is None:
            raise ParameterError(f"'{path}': unknown CFE parameter '{name}'"
                                 f"{did_you_mean(name, known)}")
        overrides[field] = value
    checked = replace_checked(CFEParams(), overrides, "cfe")
    _check(checked)
    return {name: getattr(checked, name) for name in overrides}


SPEC = StrategySpec(
    "cfe",
    "Coordinated Frontier Exploration of the seed thesis, as its code behaves",
    CFEParams,
    CFE,
    hooks=("debug",),
    decentralised=True,
)
THESIS_SPEC = StrategySpec(
    "cfe-thesis",
    "CFE with the thesis' Appendix F parameter values",
    CFEParams,
    CFE,
    preset=THESIS_PRESET,
    hooks=("debug",),
    decentralised=True,
)
