"""Experiment plans: the factorial grid ``worlds x starts x strategies x robots`` x axes x runs.

Runs use *common random numbers*: run ``r`` (1-based) of every grid point gets the same seed,
``seed = plan.seed + r - 1``, so strategies meet the same sensor noise and random draws, and runs
pair up for paired tests (:mod:`mrexplore.analysis.report`).

Experiment YAML (every key optional; unknown keys are refused)::

    name: thesis
    worlds: [blocks, maze, office, warehouse]   # or "all"
    starts: [near, far]
    strategies: [cfe, rrt]
    robots: [3]
    runs: 10
    seed: 1                  # run r uses seed + r - 1
    settings:                # experiments.settings.apply_settings keys, for every run
      sim.max_time: 1800
      cfe.c_weight: 3        # a strategy's section reaches only that strategy's runs
    strategy_settings:       # any settings, for one strategy's runs only
      rrt: {nav.goal_tolerance: 0.5}
    axes:                    # any --set key over a list of values, crossed with the grid
      lidar.beams: [180, 360, 720]          # (mrexplore.experiments.axes)
    plugins: [mine.py]       # strategy files, relative to this file; workers get their text
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from mrexplore.config import SECTIONS, TOP_KEYS, Scenario
from mrexplore.errors import InputError
from mrexplore.experiments.axes import (
    AxisValues,
    axis_label,
    check_axis_collisions,
    combinations,
    parse_axes,
)
from mrexplore.experiments.settings import (
    PLUGINS_KEY,
    apply_settings,
    check_scenario,
    flatten,
    plugin_paths,
)
from mrexplore.params import ParameterError, did_you_mean
from mrexplore.strategies import known_names, load_plugin, load_plugin_source, plugin_source
from mrexplore.world import BUILTIN_WORLDS, load_world

__all__ = ["ExperimentPlan", "GridPoint", "RunSpec", "load_plan", "plan_from_dict"]

RUNS_DIR = "runs"
PLAN_KEYS = ("name", "worlds", "starts", "strategies", "robots", "runs", "seed", "settings",
             "strategy_settings", "axes", PLUGINS_KEY)


def _builtin_worlds() -> tuple[str, ...]:
    return tuple(BUILTIN_WORLDS)


def _safe(text: str) -> str:
    """A file-name-safe form of a world / start / strategy name (a map path becomes its stem)."""
    if "/" in text or "\\" in text or text.endswith((".yaml", ".yml")):
        text = Path(text).stem
    return re.sub(r"[^A-Za-z0-9.+-]+", "-", text).strip("-") or "x"


class GridPoint(NamedTuple):
    """One cell of the factorial grid."""

    world: str
    start: str
    strategy: str
    robots: int


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One run of a plan: grid point, 1-based run index, its seed, folder, scenario and the
    value of every parameter axis (``(("lidar.beams", 180), ...)``, in the plan's axis order).

    ``plugins`` holds ``(file name, text)`` of every strategy plugin file of the plan: a worker
    that does not share this machine's file system loads them from the text
    (:meth:`load_plugins`, called by :func:`~mrexplore.experiments.runner.execute_task`).
    """

    point: GridPoint
    run: int
    seed: int
    folder: str  # relative to the batch folder, with "/" separators
    scenario: Scenario
    plugins: tuple[tuple[str, str], ...] = ()
    axes: AxisValues = ()

    def load_plugins(self) -> None:
        """Register the plan's plugin strategies in this process (each text once)."""
        for file_name, text in self.plugins:
            load_plugin_source(file_name, text)

    def grid(self) -> dict[str, Any]:
        """The run's columns: grid point, axis values (one column per axis), run, seed, folder."""
        return {**self.point._asdict(), **dict(self.axes), "run": self.run, "seed": self.seed,
                "folder": self.folder}


@dataclasses.dataclass(frozen=True)
class ExperimentPlan:
    """The factorial grid and every parameter of a batch (treat the dicts as read-only).

    Attributes:
        worlds, starts, strategies, robots: the axes, in the order the tables list them.
        runs: repetitions per grid point; run ``r`` uses seed ``seed + r - 1``.
        seed: root seed.
        settings: flat :func:`~mrexplore.config.apply_settings` keys for every run; a key whose
            section names a strategy (``cfe.c_weight``) reaches only that strategy's runs.
        strategy_settings: ``{strategy: settings}`` applied to that strategy's runs after
            ``settings``; bare keys are the strategy's parameters.
        name: a label for reports.
        axes: ``{key: values}`` of parameter axes (:mod:`mrexplore.experiments.axes`), crossed
            with the grid in this order; values are parsed and checked like ``--set`` when the
            plan is made.
        plugins: strategy plugin files (absolute paths), loaded when the plan is made; their
            text goes with every run to the workers.
    """

    worlds: tuple[str, ...] = ("blocks", "maze", "office", "warehouse")
    starts: tuple[str, ...] = ("near",)
    strategies: tuple[str, ...] = ("cfe", "rrt")
    robots: tuple[int, ...] = (3,)
    runs: int = 10
    seed: int = 1
    settings: dict[str, Any] = dataclasses.field(default_factory=dict)
    strategy_settings: dict[str, dict[str, Any]] = dataclasses.field(default_factory=dict)
    name: str = ""
    plugins: tuple[str, ...] = ()
    axes: dict[str, tuple[Any, ...]] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        for path in self.plugins:  # first: settings and strategies may name their strategies
            load_plugin(path)
        for axis in ("worlds", "starts", "strategies", "robots"):
            values = getattr(self, axis)
            if not values:
                raise ParameterError(f"experiment: '{axis}' is empty")
            if len(set(values)) != len(values):
                raise ParameterError(f"experiment: '{axis}' lists a value twice: {list(values)}")
        if self.runs < 1:
            raise ParameterError(f"experiment: runs must be at least 1, got {self.runs}")
        if any(n < 1 for n in self.robots):
            raise ParameterError(f"experiment: robots must be at least 1, got {list(self.robots)}")
        for key in self.settings:
            self._check_setting_key(key)
        # typed values, so that records, folder names and experiment.yaml hold 180, not "180"
        object.__setattr__(self, "axes", parse_axes(self.axes, self.strategies))
        check_axis_collisions(self.axes, self.settings, self.strategy_settings)

    def _check_setting_key(self, key: str) -> None:
        head = key.split(".", 1)[0]
        if "." not in key:
            if key in TOP_KEYS:
                raise ParameterError(f"setting '{key}': set it through the experiment's axes "
                                     "(worlds, starts, strategies, robots, runs, seed)")
            raise ParameterError(f"setting '{key}': in a batch, name its strategy "
                                 f"('{self.strategies[0]}.{key}') or its section ('sim.{key}')")
        if head in SECTIONS or head == "strategy" or head in self.strategies:
            return
        names = known_names()
        if head not in names:
            raise ParameterError(f"unknown section '{head}' in setting '{key}'"
                                 f"{did_you_mean(head, [*SECTIONS, *names])}")

    def seed_of(self, run: int) -> int:
        """The seed of run ``run`` (1-based) of every grid point: common random numbers."""
        return self.seed + run - 1

    def axis_values(self) -> list[AxisValues]:
        """Every combination of the axis values (one empty combination without axes)."""
        return combinations(self.axes)

    def describe(self) -> str:
        """The plan in one line: ``2 worlds x 1 start x ... x lidar.beams (3) x 5 runs = 60 runs``."""
        def count(n: int, word: str, words: str = "") -> str:
            return f"{n} {word if n == 1 else words or word + 's'}"

        parts = [count(len(self.worlds), "world"), count(len(self.starts), "start"),
                 count(len(self.strategies), "strategy", "strategies"),
                 count(len(self.robots), "team size"),
                 *(f"{key} ({', '.join(axis_label(v) for v in values)})"
                   for key, values in self.axes.items()),
                 count(self.runs, "run")]
        total = len(self.points()) * len(self.axis_values()) * self.runs
        return f"{' x '.join(parts)} = {count(total, 'run')}"

    def points(self) -> list[GridPoint]:
        return [GridPoint(w, s, k, n) for w in self.worlds for s in self.starts
                for k in self.strategies for n in self.robots]

    def settings_for(self, strategy: str) -> dict[str, Any]:
        """The settings that reach ``strategy``'s runs, in the order they are applied."""
        chosen = {}
        for key, value in self.settings.items():
            head = key.split(".", 1)[0]
            if head in SECTIONS or head in ("strategy", strategy):
                chosen[key] = value
        chosen.update(self.strategy_settings.get(strategy, {}))
        return chosen

    def scenario(self, point: GridPoint, run: int, axes: AxisValues = ()) -> Scenario:
        """The scenario of run ``run`` at ``point``: defaults, then settings, then axis values,
        then the grid. Axis values join the run's name as ``key-value`` (readable, unique)."""
        parts = [_safe(part) for part in (point.world, point.start, point.strategy)]
        parts += [f"{key}-{axis_label(value)}" for key, value in axes]
        base = Scenario(world=point.world, start=point.start, robots=point.robots,
                        strategy=point.strategy, seed=self.seed_of(run),
                        run_name=f"{'_'.join(parts)}_{run}")
        return apply_settings(base, {**self.settings_for(point.strategy), **dict(axes)})

    def expand(self) -> list[RunSpec]:
        """Every run, sorted by grid point (axes in the plan's order) and run."""
        specs = []
        sources = tuple(plugin_source(path) for path in self.plugins)
        for point in self.points():
            for axes in self.axis_values():
                for run in range(1, self.runs + 1):
                    scenario = self.scenario(point, run, axes)
                    folder = f"{RUNS_DIR}/n{point.robots}/{scenario.run_name}"
                    specs.append(RunSpec(point, run, self.seed_of(run), folder, scenario, sources,
                                         axes))
        return specs

    def validate(self) -> None:
        """Check worlds, map files, strategies and every setting before any run starts.

        Raises:
            InputError: an unknown world, strategy or parameter (with a "did you mean"), a map
            file that is no readable map, a value out of its range.
        """
        builtin = _builtin_worlds()
        for world in self.worlds:
            if world not in builtin and not Path(world).is_file():
                hint = did_you_mean(world, builtin) or f" (built-in: {', '.join(builtin)})"
                raise InputError(f"unknown world '{world}'{hint}")
            if world not in builtin:
                load_world(world)  # a broken map file fails here, not in every run
        unused = set(self.strategy_settings) - set(self.strategies)
        if unused:
            raise ParameterError(f"strategy_settings for {sorted(unused)}, which the experiment "
                                 f"does not run (strategies: {', '.join(self.strategies)})")
        for strategy in self.strategies:
            point = GridPoint(self.worlds[0], self.starts[0], strategy, self.robots[0])
            for axes in self.axis_values():  # rules between keys may fail for one combination
                try:
                    check_scenario(self.scenario(point, 1, axes))  # ranges, rules, strategy keys
                except ParameterError as exc:
                    where = ", ".join(f"{key} = {value!r}" for key, value in axes)
                    raise ParameterError(f"{exc} (at axis values {where})" if axes else str(exc)) \
                        from None

    def to_dict(self) -> dict[str, Any]:
        """The plan as an experiment-YAML mapping (the inverse of :func:`plan_from_dict`)."""
        return {"name": self.name, "worlds": list(self.worlds), "starts": list(self.starts),
                "strategies": list(self.strategies), "robots": list(self.robots),
                "runs": self.runs, "seed": self.seed, "settings": dict(self.settings),
                "strategy_settings": {k: dict(v) for k, v in self.strategy_settings.items()},
                **({"axes": {key: list(values) for key, values in self.axes.items()}}
                   if self.axes else {}),
                **({PLUGINS_KEY: list(self.plugins)} if self.plugins else {})}

    def with_plugins(self, paths) -> ExperimentPlan:
        """A copy that also loads the strategy files ``paths`` (relative to the current folder)."""
        if not paths:
            return self
        return self.replace(plugins=[*self.plugins, *(str(Path(p).resolve()) for p in paths)])

    def replace(self, **changes: Any) -> ExperimentPlan:
        """A copy with ``changes`` (``None`` values are ignored), normalised like the YAML."""
        data = self.to_dict()
        data.update({k: v for k, v in changes.items() if v is not None})
        return plan_from_dict(data)


# --------------------------------------------------------------------------------------------------
# Experiment files


def _names(value: Any, key: str) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [part for part in value.split(",") if part.strip()]
    if not isinstance(value, list | tuple) or not all(isinstance(v, str | int) for v in value):
        raise ParameterError(f"experiment: '{key}' must be a list of names, got {value!r}")
    return tuple(str(v).strip() for v in value)


def _int(value: Any, key: str) -> int:
    try:
        if isinstance(value, bool) or (isinstance(value, float) and not value.is_integer()):
            raise ValueError
        return int(value)
    except (TypeError, ValueError):
        raise ParameterError(f"experiment: '{key}' must be an integer, got {value!r}") from None


def _mapping(value: Any, key: str) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ParameterError(f"experiment: '{key}' must be a mapping, got {value!r}")
    return flatten(value)


def plan_from_dict(data: dict[str, Any], folder: str | Path | None = None) -> ExperimentPlan:
    """An :class:`ExperimentPlan` from an experiment-YAML mapping; unknown keys are refused.

    ``worlds: all`` means every built-in world; axes may be lists or comma-separated strings,
    ``robots`` an integer or a list; ``settings`` may be nested (``sim: {max_time: 60}``);
    relative ``plugins`` paths are taken from ``folder`` (the YAML file's; default: the current one).
    """
    if not isinstance(data, dict):
        raise ParameterError("an experiment file must hold a mapping of keys to values")
    for key in data:
        if key not in PLAN_KEYS:
            raise ParameterError(f"unknown experiment key '{key}'{did_you_mean(key, PLAN_KEYS)}")
    fields: dict[str, Any] = {}
    for axis in ("worlds", "starts", "strategies"):
        if axis in data:
            fields[axis] = _names(data[axis], axis)
    if fields.get("worlds") == ("all",):
        fields["worlds"] = _builtin_worlds()
    if "robots" in data:
        robots = data["robots"]
        items = robots.split(",") if isinstance(robots, str) else robots
        items = items if isinstance(items, list | tuple) else [items]
        fields["robots"] = tuple(_int(item, "robots") for item in items)
    for key in ("runs", "seed"):
        if key in data:
            fields[key] = _int(data[key], key)
    if "settings" in data:
        fields["settings"] = _mapping(data["settings"], "settings")
    if "strategy_settings" in data:
        raw = data["strategy_settings"] or {}
        if not isinstance(raw, dict):
            raise ParameterError("experiment: 'strategy_settings' must map strategies to settings")
        fields["strategy_settings"] = {str(k): _mapping(v, f"strategy_settings.{k}")
                                       for k, v in raw.items()}
    if data.get("axes") is not None:
        fields["axes"] = _mapping(data["axes"], "axes")
    if data.get("name") is not None:
        fields["name"] = str(data["name"])
    if data.get(PLUGINS_KEY) is not None:
        found = plugin_paths(data[PLUGINS_KEY], "experiment", Path(folder or "."))
        fields["plugins"] = tuple(dict.fromkeys(str(p) for p in found))
    return ExperimentPlan(**fields)


def load_plan(path: str | Path) -> ExperimentPlan:
    """Read an experiment YAML file (see the module docstring)."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text("utf-8"))
    except FileNotFoundError:
        raise ParameterError(f"experiment file not found: {path}") from None
    except yaml.YAMLError as exc:
        raise ParameterError(f"experiment file {path} is not valid YAML: "
                             f"{' '.join(str(exc).split())}") from None
    try:
        return plan_from_dict(data or {}, path.parent)
    except ParameterError as exc:
        raise ParameterError(f"{path}: {exc}") from None
