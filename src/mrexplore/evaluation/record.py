"""The one metrics record: every metric of a run defined once, and every output derived from it.

:data:`METRICS` lists each metric with its unit, meaning and computation, in ``metrics.json``
order. From it come

* ``metrics.json`` (:func:`run_record`), and the record of a run that raised (:func:`error_record`),
  which has every key of a real run with ``null`` values;
* the flat columns of ``results.csv`` (:func:`flat_record`; a per-robot metric spreads over
  ``r1_..``, a per-threshold one over ``key_0.5``.., a per-map one over ``key_robot_1``..);
* the CLI summary (``summary=True``) and the report's Table 1 (``table1=True``) and markdown
  summary (``in_report=True``);
* the thesis' ``stats.txt`` / ``overlaps.txt`` lines (:func:`thesis_stats_line`,
  :func:`thesis_overlaps_line`). Their *run* column is the run's **seed**, in a single run and in
  a batch alike (a batch's run ``r`` has seed ``root + r - 1``, so with root 1 it equals ``r``).

Metrics named ``thesis_*`` are the seed thesis' own variants, to hold against its tables.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from pathlib import PurePath
from typing import Any

import numpy as np

from mrexplore.evaluation.metrics import THRESHOLDS, Trace, map_accuracy, map_overlap, time_to
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, Pose
from mrexplore.robot.merge import IDENTITY as NO_MOVE
from mrexplore.robot.merge import merge_maps, paste, union_spec

# identity of a run: who ran what; a record's grid columns in a batch come first
IDENTITY = ("world", "start", "strategy", "robots", "seed", "run_name")
OUTCOME = ("stop_reason", "complete", "error")
PROVENANCE = ("version", "start_poses", "scenario")


@dataclasses.dataclass(frozen=True)
class CommsCount:
    """What the radio model counted (``docs/conditions.md``).

    Attributes:
        messages: deliveries: a state message (pose, goal, status) from each robot reached at
            each exchange, plus a map message when it published a map the receiver lacks.
        bytes: their serialised sizes [bytes] (ROS message sizes, :mod:`mrexplore.sim.radio`).
        out_of_contact: [s] each robot spent live with no live teammate in reach.
    """

    messages: int
    bytes: int
    out_of_contact: tuple[float, ...]


@dataclasses.dataclass(frozen=True)
class PlacementCount:
    """What the placement model recorded without known starts (``docs/conditions.md``).

    Attributes:
        placed_at: [s] when each robot's map was first placed on the team map (robot 1: 0; None:
            never).
        error: each robot's last placement error, (translation [m], heading [deg]) of its map
            frame's origin against the truth; None: never placed.
        max_error: the largest of each, over the run's placements.
        placements: confident estimates taken (first placements and replacements).
        wrong_merges: those with an error above 0.5 m or 5 deg.
        team_map: int8, the team map as the placed robots have it at the end (world frame, with
            the placement errors); team_spec: its geometry (on the truth's lattice).
    """

    placed_at: tuple[float | None, ...]
    error: tuple[tuple[float, float] | None, ...]
    max_error: tuple[tuple[float, float] | None, ...]
    placements: int
    wrong_merges: int
    team_map: np.ndarray
    team_spec: GridSpec


@dataclasses.dataclass(frozen=True)
class Evidence:
    """What the evaluator saw of a finished run: the inputs of every metric.

    Attributes:
        trace: the evaluator's time series.
        stop_at: completeness threshold of the stop rule.
        distances: [m] travelled by each robot (true pose).
        merged: int8 merged map at the end.
        robot_maps: int8 published map of each robot at the end.
        truth: int8 ground truth.
        resolution: [m] cell size.
        explorable_cells: what a perfect explorer could map (see :mod:`metrics`).
        thesis_total_m2: Free_Area + Occupied_Area of the world (the thesis' env_stats rule).
        wall_time_s: wall-clock duration of the run [s].
        goals_in_walls: strategy goals whose cell is not free in the truth (inside a wall).
        goals_unreachable: goals navigation aborted because no plan reached them.
        merged_spec: geometry of ``merged``; robot_specs: of each robot map; truth_spec: of
            ``truth``. All on one lattice (None / empty: every map has the truth's geometry).
        failed_at: [s] when each robot was taken out of the run, None for a robot that was not
            (empty: none was).
        comms: the radio model's counts; None when communication is not modelled (``comms`` off).
        robot_frames: the true pose of each robot map's frame in the world (empty: the world
            frame, the known starts); a map in its own frame is placed on the truth by it.
        placement: the placement model's record; None with the start transforms known
            (``merge.known_starts``).
    """

    trace: Trace
    stop_at: float
    distances: tuple[float, ...]
    merged: np.ndarray
    robot_maps: tuple[np.ndarray, ...]
    truth: np.ndarray
    resolution: float
    explorable_cells: int
    thesis_total_m2: float
    wall_time_s: float
    goals_in_walls: int = 0
    goals_unreachable: int = 0
    merged_spec: GridSpec | None = None
    robot_specs: tuple[GridSpec, ...] = ()
    truth_spec: GridSpec | None = None
    failed_at: tuple[float | None, ...] = ()
    comms: CommsCount | None = None
    robot_frames: tuple[Pose, ...] = ()
    placement: PlacementCount | None = None

    def robot_map_on_truth(self, i: int) -> np.ndarray:
        """Robot ``i``'s map on the truth's cells, placed by its true frame (unknown beyond it)."""
        grid = self.robot_maps[i]
        spec = self.robot_specs[i] if self.robot_specs else self.truth_spec
        truth_spec = self.truth_spec
        if spec is None or truth_spec is None:
            return grid
        frame = self.robot_frames[i] if self.robot_frames else NO_MOVE
        if frame == NO_MOVE:
            return paste(grid, spec, truth_spec)
        return merge_maps([grid], [spec], [frame], truth_spec)

    def merged_on_truth(self) -> np.ndarray:
        """The merged map on the truth's cells (unknown where it does not reach)."""
        if self.merged_spec is None or self.truth_spec is None:
            return self.merged
        return paste(self.merged, self.merged_spec, self.truth_spec)

    def maps_on_one_grid(self) -> tuple[list[np.ndarray], np.ndarray]:
        """The robot maps and the merged map on one grid (the bounding box of them all), so
        that they compare cell by cell."""
        if self.merged_spec is None or not self.robot_specs:
            return list(self.robot_maps), self.merged
        common = union_spec([self.merged_spec, *self.robot_specs])
        robots = [paste(m, s, common) for m, s in zip(self.robot_maps, self.robot_specs, strict=True)]
        return robots, paste(self.merged, self.merged_spec, common)

    # derived once, used by several metrics
    @property
    def area_m2(self) -> float:
        return float(np.count_nonzero(self.merged != UNKNOWN)) * self.resolution**2

    @property
    def end_time(self) -> float:
        return self.trace.time[-1] if self.trace.time else 0.0

    @property
    def spent(self) -> float:
        """Exploration time, or the end time of a run that did not reach ``stop_at``."""
        reached = time_to(self.trace, self.stop_at)
        return reached if reached is not None else self.end_time

    @property
    def ratio(self) -> float:
        return self.area_m2 / self.thesis_total_m2 if self.thesis_total_m2 > 0 else 0.0


def _ratio(a: float | None, b: float) -> float | None:
    return None if a is None or b <= 0 else a / b


def _total(e: Evidence) -> float:
    return float(sum(e.distances))


def _mean(e: Evidence) -> float:
    return _total(e) / len(e.distances) if e.distances else 0.0


def _placement(e: Evidence, what: Callable[[PlacementCount], Any]) -> Any:
    """``what`` of the placement record, None with known starts."""
    return None if e.placement is None else what(e.placement)


def _errors(errors: tuple[tuple[float, float] | None, ...], part: int) -> list[float | None]:
    return [None if err is None else float(err[part]) for err in errors]


def _team_map_accuracy(p: PlacementCount, e: Evidence) -> float:
    on_truth = p.team_map if e.truth_spec is None else paste(p.team_map, p.team_spec, e.truth_spec)
    return map_accuracy(on_truth, e.truth)


def _extra(e: Evidence, suffix: str, reduce: Callable[[np.ndarray], Any]) -> float | None:
    """``reduce`` over every sample of the trace's extra columns ``r<i>_<suffix>`` (None when
    the run has none: the condition was off)."""
    values = [v for key, column in e.trace.extra.items() if key.endswith(f"_{suffix}") for v in column]
    return float(reduce(np.asarray(values))) if values else None


@dataclasses.dataclass(frozen=True)
class Metric:
    """One metric of ``metrics.json``.

    Attributes:
        key: its ``metrics.json`` key.
        unit: SI unit, ``""`` for ratios and counts.
        meaning: what it measures and how (one line, shown by ``mrexplore metrics``).
        compute: ``compute(evidence) -> value``.
        shape: ``"scalar"``, ``"per_robot"`` (a list), ``"per_threshold"`` (a mapping from
            threshold to value) or ``"per_map"`` (a mapping from ``robot_i`` / ``merged``).
        column: the per-robot column suffix in ``results.csv`` (``r1_<column>``).
        label, short: for report tables and figure axes.
        summary: shown in the CLI summary; table1: compared in Table 1; in_report: in the
            markdown summary of a report.
        bounds: the range the value can physically take, ``(low, high)``, ``None`` for no
            bound: ``(0, None)`` for times, distances, areas, their ratios and counts (every
            metric so far), ``(0, 1)`` for shares. The report clips t-intervals to it.
    """

    key: str
    unit: str
    meaning: str
    compute: Callable[[Evidence], Any]
    shape: str = "scalar"
    column: str = ""
    label: str = ""
    short: str = ""
    summary: bool = False
    table1: bool = False
    in_report: bool = False
    bounds: tuple[float | None, float | None] = (0.0, None)

    def columns(self, value: Any) -> dict[str, Any]:
        """The flat ``results.csv`` columns of ``value``."""
        if self.shape == "per_robot":
            return {f"r{i}_{self.column}": v for i, v in enumerate(value or [], start=1)}
        if self.shape == "per_threshold":
            items = value or dict.fromkeys(f"{th:g}" for th in THRESHOLDS)
            return {f"{self.key}_{k}": v for k, v in items.items()}
        if self.shape == "per_map":
            return {f"{self.key}_{k}": v for k, v in (value or {}).items()}
        return {self.key: value}

    def missing(self) -> Any:
        """The value of this metric in the record of a run that produced none."""
        if self.shape == "per_threshold":
            return dict.fromkeys(f"{th:g}" for th in THRESHOLDS)
        return None


METRICS: tuple[Metric, ...] = (
    Metric("exploration_time_s", "s", "first evaluator time with completeness >= the stop threshold",
           lambda e: time_to(e.trace, e.stop_at),
           label="Exploration time (s)", short="exploration time [s]", summary=True,
           table1=True, in_report=True),
    Metric("time_to", "s", "first evaluator time with completeness >= 0.5, 0.75, 0.9, 0.95, 0.99",
           lambda e: {f"{th:g}": time_to(e.trace, th) for th in THRESHOLDS},
           shape="per_threshold"),
    Metric("completeness", "", "explorable cells known with the right state / explorable cells",
           lambda e: e.trace.completeness[-1] if e.trace.completeness else 0.0,
           summary=True, in_report=True, bounds=(0.0, 1.0)),
    Metric("explored_area_m2", "m2", "known cells of the merged map x res^2",
           lambda e: e.area_m2, summary=True),
    Metric("thesis_explored_ratio", "", "known merged area / (Free_Area + Occupied_Area) of the "
           "world: the thesis' explored ratio", lambda e: e.ratio, summary=True, in_report=True),
    Metric("distance_m", "m", "distance travelled by each robot (sum of true pose steps)",
           lambda e: [float(d) for d in e.distances], shape="per_robot", column="dist_m",
           summary=True),
    Metric("total_distance_m", "m", "team distance: sum over robots", _total,
           label="Team distance (m)", short="team distance [m]", summary=True, table1=True,
           in_report=True),
    Metric("mean_distance_m", "m", "mean distance per robot", _mean),
    Metric("efficiency_m2_per_m", "m2/m", "explored area / team distance",
           lambda e: _ratio(e.area_m2, _total(e)),
           label="Efficiency: area / team distance (m²/m)", short="area/team dist [m²/m]",
           summary=True, table1=True, in_report=True),
    Metric("thesis_efficiency_m2_per_m", "m2/m", "explored area / mean robot distance: the "
           "thesis' efficiency", lambda e: _ratio(e.area_m2, _mean(e)),
           label="Efficiency, thesis: area / mean robot distance (m²/m)",
           short="area/mean dist [m²/m]", table1=True, in_report=True),
    Metric("time_per_area_s_per_m2", "s/m2", "exploration time (end time if not reached) / "
           "explored area", lambda e: _ratio(e.spent, e.area_m2),
           label="Time per area (s/m²)", short="time/area [s/m²]", summary=True, table1=True,
           in_report=True),
    Metric("thesis_time_per_ratio_s", "s", "exploration time (end time if not reached) / "
           "explored ratio: the thesis' Time/Area", lambda e: _ratio(e.spent, e.ratio),
           label="Time/Area, thesis: time / explored ratio (s)", short="time/ratio [s]",
           table1=True, in_report=True),
    Metric("merged_free_m2", "m2", "free cells of the merged map x res^2",
           lambda e: float(np.count_nonzero(e.merged == FREE)) * e.resolution**2),
    Metric("merged_occupied_m2", "m2", "occupied cells of the merged map x res^2",
           lambda e: float(np.count_nonzero(e.merged == OCCUPIED)) * e.resolution**2),
    Metric("map_overlap", "", "share of known cells known by two or more robots with the same "
           "value, per robot map and merged (thesis Appendix C)",
           lambda e: map_overlap(*e.maps_on_one_grid()), shape="per_map",
           label="Map overlap, merged map", short="overlap (merged)", summary=True,
           bounds=(0.0, 1.0)),
    Metric("map_accuracy", "", "known merged cells whose state matches the truth / known cells",
           lambda e: map_accuracy(e.merged_on_truth(), e.truth), summary=True, in_report=True,
           bounds=(0.0, 1.0)),
    Metric("robot_map_accuracy", "", "per robot: known cells of its map (placed by its true map "
           "frame) whose state matches the truth / its known cells",
           lambda e: [map_accuracy(e.robot_map_on_truth(i), e.truth) for i in range(len(e.robot_maps))],
           shape="per_robot", column="map_accuracy", bounds=(0.0, 1.0)),
    Metric("pose_error_mean_m", "m", "pose drift: believed against true position, mean over "
           "evaluations and robots (null: exact poses)", lambda e: _extra(e, "pose_err_m", np.mean)),
    Metric("pose_error_max_m", "m", "pose drift: largest position error of any robot at any "
           "evaluation (null: exact poses)", lambda e: _extra(e, "pose_err_m", np.max), summary=True),
    Metric("heading_error_mean_deg", "deg", "pose drift: believed against true heading, mean over "
           "evaluations and robots (null: exact poses)", lambda e: _extra(e, "heading_err_deg", np.mean)),
    Metric("heading_error_max_deg", "deg", "pose drift: largest heading error (null: exact poses)",
           lambda e: _extra(e, "heading_err_deg", np.max)),
    Metric("placed_at_s", "s", "without known starts: simulated time each robot's map was first "
           "placed on the team map (robot 1: 0; null: never); null with known starts",
           lambda e: _placement(e, lambda p: list(p.placed_at)), shape="per_robot", column="placed_s"),
    Metric("transform_error_m", "m", "without known starts: each robot's last placement against the "
           "truth, translation of its map frame origin (null: never placed, or known starts)",
           lambda e: _placement(e, lambda p: _errors(p.error, 0)), shape="per_robot",
           column="transform_err_m"),
    Metric("transform_error_deg", "deg", "without known starts: the same, heading",
           lambda e: _placement(e, lambda p: _errors(p.error, 1)), shape="per_robot",
           column="transform_err_deg"),
    Metric("transform_error_max_m", "m", "without known starts: each robot's largest placement "
           "translation error during the run", lambda e: _placement(e, lambda p: _errors(p.max_error, 0)),
           shape="per_robot", column="transform_err_max_m"),
    Metric("transform_error_max_deg", "deg", "without known starts: each robot's largest placement "
           "heading error during the run", lambda e: _placement(e, lambda p: _errors(p.max_error, 1)),
           shape="per_robot", column="transform_err_max_deg"),
    Metric("placements", "", "without known starts: confident estimates taken (first placements and "
           "replacements); null with known starts", lambda e: _placement(e, lambda p: p.placements)),
    Metric("wrong_merges", "", "without known starts: placements with an error above 0.5 m or 5 deg; "
           "null with known starts", lambda e: _placement(e, lambda p: p.wrong_merges), summary=True),
    Metric("team_map_accuracy", "", "without known starts: known cells of the team map as the robots "
           "have it (placement errors included) whose state matches the truth / known cells",
           lambda e: _placement(e, lambda p: _team_map_accuracy(p, e)), bounds=(0.0, 1.0)),
    Metric("explorable_cells", "", "free truth cells 8-connected to a start, plus the occupied "
           "cells next to them", lambda e: e.explorable_cells),
    Metric("goals_in_walls", "", "strategy goals sent into a wall (their cell is not free in the "
           "truth); navigation aborts them", lambda e: e.goals_in_walls, summary=True),
    Metric("goals_unreachable", "", "goals navigation aborted because no plan on the robot's "
           "map reached them (a goal re-sent and aborted again counts again)",
           lambda e: e.goals_unreachable, summary=True),
    Metric("robots_failed", "", "robots taken out of the run (failures, docs/conditions.md); the "
           "stop rule counts only the others", lambda e: sum(t is not None for t in e.failed_at),
           summary=True),
    Metric("failure_time_s", "s", "simulated time at which each robot failed, null for a robot "
           "that did not", lambda e: list(e.failed_at) if any(t is not None for t in e.failed_at)
           else None, shape="per_robot", column="failed_s"),
    Metric("comms_messages", "", "messages delivered by the radio model: a state message per robot "
           "reached per exchange, plus a map message per new map; null with comms off",
           lambda e: None if e.comms is None else e.comms.messages, summary=True),
    Metric("comms_bytes", "B", "serialised size of those messages (ROS message sizes); null with "
           "comms off", lambda e: None if e.comms is None else e.comms.bytes, summary=True),
    Metric("out_of_contact_s", "s", "time each robot spent live with no live teammate in radio "
           "reach; null with comms off",
           lambda e: None if e.comms is None else [float(t) for t in e.comms.out_of_contact],
           shape="per_robot", column="out_of_contact_s"),
    Metric("sim_time_s", "s", "simulated time at the end of the run", lambda e: e.end_time,
           summary=True),
    Metric("wall_time_s", "s", "wall-clock time of the run (not a result: machine dependent)",
           lambda e: e.wall_time_s, summary=True),
    Metric("real_time_factor", "", "simulated seconds per wall second",
           lambda e: e.end_time / e.wall_time_s if e.wall_time_s > 0 else None, summary=True),
)
BY_KEY: dict[str, Metric] = {m.key: m for m in METRICS}
# Table 1's metric for the map overlap is its merged column
TABLE1: tuple[tuple[str, Metric], ...] = tuple(
    (f"{m.key}_merged" if m.shape == "per_map" else m.key, m)
    for m in (BY_KEY[k] for k in (
        "thesis_time_per_ratio_s", "time_per_area_s_per_m2", "thesis_efficiency_m2_per_m",
        "efficiency_m2_per_m", "map_overlap", "exploration_time_s", "total_distance_m"))
)
IN_REPORT: tuple[str, ...] = tuple(column for column, _ in TABLE1) + tuple(
    m.key for m in METRICS if m.in_report and m.key not in dict(TABLE1))
# wall time and the real-time factor describe the machine, not the run
MACHINE_DEPENDENT = ("wall_time_s", "real_time_factor")


def run_record(identity: dict[str, Any], stop_reason: str, error: str | None,
               evidence: Evidence, provenance: dict[str, Any]) -> dict[str, Any]:
    """``metrics.json`` of a run: identity, outcome, every metric, provenance."""
    record = {key: identity[key] for key in IDENTITY}
    record.update(stop_reason=stop_reason, complete=stop_reason == "explored", error=error)
    record.update({m.key: m.compute(evidence) for m in METRICS})
    record.update({key: provenance[key] for key in PROVENANCE})
    return record


def error_record(identity: dict[str, Any], message: str, provenance: dict[str, Any],
                 wall_time_s: float | None = None) -> dict[str, Any]:
    """``metrics.json`` of a run that raised: every key of a real run, metrics ``null``."""
    record = {key: identity.get(key) for key in IDENTITY}
    record.update(stop_reason="error", complete=False, error=message)
    record.update({m.key: m.missing() for m in METRICS})
    record["wall_time_s"] = wall_time_s
    record.update({key: provenance.get(key) for key in PROVENANCE})
    return record


def flat_record(metrics: dict[str, Any], skip: Iterable[str] = ()) -> dict[str, Any]:
    """The scalar columns of a ``metrics.json``: outcome and metrics, nested values spread.

    Identity keys, the scenario and the start poses are left out (a batch takes the identity
    from its plan; the scenario is kept whole in metrics.json), as are ``skip``. Keys of an
    older or foreign record that are not in :data:`METRICS` are kept when scalar.

    >>> flat_record({"distance_m": [1.0, 2.0], "complete": True})["r2_dist_m"]
    2.0
    """
    skipped = {*IDENTITY, "scenario", "start_poses", *skip}
    flat: dict[str, Any] = {}
    for key, value in metrics.items():
        if key in skipped:
            continue
        metric = BY_KEY.get(key)
        if metric is not None:
            flat.update(metric.columns(value))
        elif not isinstance(value, dict | list | tuple):
            flat[key] = value
    return flat


# --------------------------------------------------------------------------------------------------
# The thesis' text files (Appendix G): tab separated, one line per run, on flat records that hold
# world, start, seed and robots besides the metric columns.


def _g(value: Any) -> str:
    if value is None or isinstance(value, bool):
        return ""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return ""
    return f"{number:g}" if np.isfinite(number) else ""


def _world(record: dict[str, Any]) -> str:
    """The world's name: a built-in's name, an imported map's file stem."""
    world = str(record["world"])
    return PurePath(world).stem if world.endswith((".yaml", ".yml")) else world


def _robots(record: dict[str, Any]) -> range:
    return range(1, int(record.get("robots") or 0) + 1)


def thesis_stats_line(record: dict[str, Any]) -> str:
    """stats.txt: world, start, run (= seed), exploration time, free m², occupied m², explored
    ratio, r1 dist, r2 dist, ... (an incomplete run's time is its end time, like save.sh)."""
    time_s = record.get("exploration_time_s") if record.get("complete") else record.get("sim_time_s")
    cells = [_world(record), str(record["start"]), str(record["seed"]), _g(time_s),
             _g(record.get("merged_free_m2")), _g(record.get("merged_occupied_m2")),
             _g(record.get("thesis_explored_ratio"))]
    cells += [_g(record.get(f"r{i}_dist_m")) for i in _robots(record)]
    return "\t".join(cells)


def thesis_overlaps_line(record: dict[str, Any]) -> str:
    """overlaps.txt: world, start, run (= seed), overlap of robot 1 .. n's map, merged map."""
    cells = [_world(record), str(record["start"]), str(record["seed"])]
    cells += [_g(record.get(f"map_overlap_robot_{i}")) for i in _robots(record)]
    return "\t".join([*cells, _g(record.get("map_overlap_merged"))])
