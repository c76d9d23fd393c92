"""Batch experiments: a factorial plan, its runs on one or many processes or a Dask cluster.

An :class:`ExperimentPlan` is the grid ``worlds x starts x strategies x robots`` and ``runs``
repetitions of every grid point. Runs use *common random numbers*: run ``r`` (1-based) of every
grid point gets the same seed, ``seed = plan.seed + r - 1``, so strategies meet the same sensor
noise and random draws, and runs pair up for paired tests (:mod:`mrexplore.report`).

Each run is written by a *runner* ``runner(scenario, run_dir) -> metrics`` into its own folder
``<out>/runs/n<robots>/<world>_<start>_<strategy>_<run>`` (the seed's
``[WORLD]_[TYPE]_[CODE]_[RUN]``), atomically. :func:`run_batch` then

* skips every run whose folder already holds a finished ``metrics.json`` (resume);
* records a run that raises as ``stop_reason: "error"`` with its message and goes on;
* leaves every finished run intact on KeyboardInterrupt;
* rebuilds ``results.csv`` from the run folders at the end (also when interrupted), in plan order,
  so the table does not depend on the executor, the worker count or the finish order.

The serial, process and Dask executors all call the same :func:`execute_task`; the serial path is
the parallel one with one worker. Library code never prints: progress goes to a callback.

Experiment YAML (every key optional; unknown keys are refused)::

    name: thesis
    worlds: [blocks, maze, office, warehouse]   # or "all"
    starts: [near, far]
    strategies: [cfe, rrt]
    robots: [3]
    runs: 10
    seed: 1                  # run r uses seed + r - 1
    settings:                # config.apply_settings keys, for every run
      sim.max_time: 1800
      cfe.c_weight: 3        # a strategy's section reaches only that strategy's runs
    strategy_settings:       # any settings, for one strategy's runs only
      rrt: {nav.goal_tolerance: 0.5}
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import re
import shutil
import signal
import time
import traceback
from collections.abc import Callable, Generator, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from mrexplore import __version__
from mrexplore.config import SECTIONS, TOP_KEYS, Scenario, apply_settings, flatten
from mrexplore.errors import InputError
from mrexplore.params import ParameterError, did_you_mean
from mrexplore.results import (
    atomic_dir,
    atomic_write_json,
    atomic_write_text,
    make_record,
    read_metrics,
    remove_stale_temps,
    write_results_csv,
)

__all__ = [
    "BatchSummary",
    "ExperimentPlan",
    "GridPoint",
    "RunOutcome",
    "RunSpec",
    "RunTask",
    "collect_records",
    "error_metrics",
    "execute_task",
    "load_plan",
    "plan_from_dict",
    "run_batch",
    "simulate_run",
]

Runner = Callable[[Scenario, Path], dict]
Progress = Callable[[int, int, int], None]
Outcomes = Generator["RunOutcome", None, None]

PLAN_FILE = "experiment.yaml"
RESULTS_FILE = "results.csv"
RUNS_DIR = "runs"
TIME_TO_KEYS = ("0.5", "0.75", "0.9", "0.95", "0.99")
PLAN_KEYS = ("name", "worlds", "starts", "strategies", "robots", "runs", "seed", "settings",
             "strategy_settings")
DASK_HINT = "pip install 'mrexplore[dask]'"


def _builtin_worlds() -> tuple[str, ...]:
    from mrexplore.worlds import BUILTIN_WORLDS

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
    """One run of a plan: grid point, 1-based run index, its seed, folder and scenario."""

    point: GridPoint
    run: int
    seed: int
    folder: str  # relative to the batch folder, with "/" separators
    scenario: Scenario

    def grid(self) -> dict[str, Any]:
        return {**self.point._asdict(), "run": self.run, "seed": self.seed, "folder": self.folder}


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

    def __post_init__(self) -> None:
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
        from mrexplore.strategies import known_names

        names = known_names()
        if head not in names:
            raise ParameterError(f"unknown section '{head}' in setting '{key}'"
                                 f"{did_you_mean(head, [*SECTIONS, *names])}")

    def seed_of(self, run: int) -> int:
        """The seed of run ``run`` (1-based) of every grid point: common random numbers."""
        return self.seed + run - 1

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

    def scenario(self, point: GridPoint, run: int) -> Scenario:
        """The scenario of run ``run`` at ``point``: defaults, then settings, then the grid."""
        run_name = "_".join(_safe(part) for part in (point.world, point.start, point.strategy))
        base = Scenario(world=point.world, start=point.start, robots=point.robots,
                        strategy=point.strategy, seed=self.seed_of(run),
                        run_name=f"{run_name}_{run}")
        return apply_settings(base, self.settings_for(point.strategy))

    def expand(self) -> list[RunSpec]:
        """Every run, sorted by grid point (axes in the plan's order) and run."""
        specs = []
        for point in self.points():
            for run in range(1, self.runs + 1):
                scenario = self.scenario(point, run)
                folder = f"{RUNS_DIR}/n{point.robots}/{scenario.run_name}"
                specs.append(RunSpec(point, run, self.seed_of(run), folder, scenario))
        return specs

    def validate(self) -> None:
        """Check worlds, strategies and every setting before any run starts.

        Raises:
            InputError: an unknown world, strategy or parameter (with a "did you mean").
        """
        builtin = _builtin_worlds()
        for world in self.worlds:
            if world not in builtin and not Path(world).is_file():
                hint = did_you_mean(world, builtin) or f" (built-in: {', '.join(builtin)})"
                raise InputError(f"unknown world '{world}'{hint}")
        unused = set(self.strategy_settings) - set(self.strategies)
        if unused:
            raise ParameterError(f"strategy_settings for {sorted(unused)}, which the experiment "
                                 f"does not run (strategies: {', '.join(self.strategies)})")
        from mrexplore.strategies import strategy_params

        for strategy in self.strategies:
            point = GridPoint(self.worlds[0], self.starts[0], strategy, self.robots[0])
            strategy_params(strategy, self.scenario(point, 1).strategy_overrides())

    def to_dict(self) -> dict[str, Any]:
        """The plan as an experiment-YAML mapping (the inverse of :func:`plan_from_dict`)."""
        return {"name": self.name, "worlds": list(self.worlds), "starts": list(self.starts),
                "strategies": list(self.strategies), "robots": list(self.robots),
                "runs": self.runs, "seed": self.seed, "settings": dict(self.settings),
                "strategy_settings": {k: dict(v) for k, v in self.strategy_settings.items()}}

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


def plan_from_dict(data: dict[str, Any]) -> ExperimentPlan:
    """An :class:`ExperimentPlan` from an experiment-YAML mapping; unknown keys are refused.

    ``worlds: all`` means every built-in world; axes may be lists or comma-separated strings,
    ``robots`` an integer or a list; ``settings`` may be nested (``sim: {max_time: 60}``).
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
    if data.get("name") is not None:
        fields["name"] = str(data["name"])
    return ExperimentPlan(**fields)


def load_plan(path: str | Path) -> ExperimentPlan:
    """Read an experiment YAML file (see the module docstring)."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text("utf-8"))
    except FileNotFoundError:
        raise ParameterError(f"experiment file not found: {path}") from None
    except yaml.YAMLError as exc:
        raise ParameterError(f"experiment file {path} is not valid YAML: {exc}") from None
    try:
        return plan_from_dict(data or {})
    except ParameterError as exc:
        raise ParameterError(f"{path}: {exc}") from None


# --------------------------------------------------------------------------------------------------
# One run


class RunOutcome(NamedTuple):
    folder: str
    stop_reason: str | None
    error: str | None

    @property
    def failed(self) -> bool:
        return self.stop_reason == "error"


class RunTask(NamedTuple):
    """What a worker needs: a picklable bundle (the runner must be a top-level function)."""

    spec: RunSpec
    out_dir: str
    runner: Runner


def simulate_run(scenario: Scenario, run_dir: Path) -> dict:
    """The default runner: simulate ``scenario`` and write its outputs into ``run_dir``."""
    from mrexplore import outputs, simulation

    result = simulation.run(scenario)
    outputs.write_run(result, run_dir)
    return result.metrics


def error_metrics(spec: RunSpec, message: str, wall_time_s: float | None = None) -> dict:
    """The metrics.json of a run that raised: every metric ``null``, ``stop_reason: "error"``."""
    scenario = spec.scenario
    return {
        "world": scenario.world, "start": scenario.start, "strategy": scenario.strategy,
        "robots": scenario.robots, "seed": scenario.seed,
        "stop_reason": "error", "complete": False, "error": message,
        "exploration_time_s": None, "time_to": dict.fromkeys(TIME_TO_KEYS),
        "completeness": None, "explored_area_m2": None, "seed_explored_ratio": None,
        "distance_m": None, "total_distance_m": None, "mean_distance_m": None,
        "efficiency_m2_per_m": None, "seed_efficiency_m2_per_m": None,
        "time_per_area_s_per_m2": None, "seed_time_per_ratio_s": None,
        "map_overlap": None, "map_accuracy": None, "sim_time_s": None,
        "wall_time_s": wall_time_s, "version": __version__,
        "scenario": scenario.to_dict(), "run_name": scenario.run_name,
    }


def _write_error(spec: RunSpec, run_dir: Path, message: str, details: str,
                 wall_time_s: float | None) -> None:
    with atomic_dir(run_dir, replace=True) as temp:
        atomic_write_json(temp / "metrics.json", error_metrics(spec, message, wall_time_s))
        atomic_write_text(temp / "error.txt", details)


def _message(exc: BaseException) -> str:
    return str(exc) if isinstance(exc, InputError) else f"{type(exc).__name__}: {exc}"


def execute_task(task: RunTask) -> RunOutcome:
    """Run one task in this process; an exception becomes an error record, not a crash.

    A folder left by an unfinished (or retried) run is removed first. KeyboardInterrupt is not
    caught: the run's folder then stays as it was (the runner writes it atomically).
    """
    spec = task.spec
    run_dir = Path(task.out_dir) / spec.folder
    if run_dir.exists():
        shutil.rmtree(run_dir)
    started = time.perf_counter()
    try:
        task.runner(spec.scenario, run_dir)
    except Exception as exc:
        message = _message(exc)
        _write_error(spec, run_dir, message, traceback.format_exc(),
                     time.perf_counter() - started)
        return RunOutcome(spec.folder, "error", message)
    written = read_metrics(run_dir)  # what is on disk is what counts
    if written is None:
        message = f"the runner wrote no metrics.json into {run_dir}"
        _write_error(spec, run_dir, message, message, time.perf_counter() - started)
        return RunOutcome(spec.folder, "error", message)
    return RunOutcome(spec.folder, written.get("stop_reason"), written.get("error"))


def _lost(task: RunTask, exc: BaseException) -> RunOutcome:
    """A task whose worker died (a crash, a killed Dask worker): recorded by the parent."""
    message = f"worker lost: {_message(exc)}"
    _write_error(task.spec, Path(task.out_dir) / task.spec.folder, message,
                 "".join(traceback.format_exception(exc)), None)
    return RunOutcome(task.spec.folder, "error", message)


# --------------------------------------------------------------------------------------------------
# Executors: each yields one RunOutcome per task as runs finish.


def _serial(tasks: list[RunTask]) -> Outcomes:
    for task in tasks:
        yield execute_task(task)


def _ignore_sigint() -> None:
    # Ctrl-C reaches the whole process group: let only the parent react, and stop its workers.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _processes(tasks: list[RunTask], workers: int) -> Outcomes:
    # An explicit spawn context, made here: no fork of a threaded parent, no global start method.
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=_ignore_sigint)
    futures = {pool.submit(execute_task, task): task for task in tasks}
    try:
        for future in as_completed(futures):
            try:
                outcome = future.result()
            except Exception as exc:  # BrokenProcessPool: a worker died
                outcome = _lost(futures[future], exc)
            yield outcome
    except BaseException:
        _stop_workers(pool)
        raise
    pool.shutdown(wait=True)


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """End the workers of an interrupted pool now instead of after their current run."""
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
        return
    # Before 3.14 there is no public way; shutdown() drops _processes, so take them first.
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)


def _dask(tasks: list[RunTask], address: str) -> Outcomes:
    try:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_as_completed
    except ImportError:
        raise InputError(f"--scheduler needs dask.distributed: {DASK_HINT}") from None
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    futures = []
    try:
        futures = client.map(execute_task, tasks, pure=False)
        by_key = {future.key: task for future, task in zip(futures, tasks, strict=True)}
        for future in dask_as_completed(futures):
            try:
                outcome = future.result()
            except Exception as exc:  # KilledWorker and the like
                outcome = _lost(by_key[future.key], exc)
            yield outcome
    except BaseException:
        client.cancel(futures)
        raise
    finally:
        client.close()


# --------------------------------------------------------------------------------------------------
# The batch


@dataclasses.dataclass(frozen=True)
class BatchSummary:
    """What a batch did: runs in the plan, skipped as finished, run now, failed (all)."""

    out_dir: Path
    total: int
    skipped: int
    ran: int
    failed: int
    results: Path


def collect_records(out_dir: str | Path, specs: Iterable[RunSpec]) -> list[dict[str, Any]]:
    """One record per finished run of ``specs``, in their order (see :mod:`mrexplore.results`)."""
    out_dir = Path(out_dir)
    records = []
    for spec in specs:
        metrics = read_metrics(out_dir / spec.folder)
        if metrics is not None:
            records.append(make_record(spec.grid(), metrics))
    return records


def _differences(old: ExperimentPlan, new: ExperimentPlan) -> list[str]:
    """What makes ``old``'s finished runs unusable for ``new`` (axes and run count may grow)."""
    changed = ["seed"] if old.seed != new.seed else []
    for strategy in sorted(set(old.strategies) & set(new.strategies)):
        point = GridPoint(new.worlds[0], new.starts[0], strategy, new.robots[0])
        if old.scenario(point, 1).to_dict() != new.scenario(point, 1).to_dict():
            changed.append(f"settings for {strategy}")
    return changed


def _prepare(plan: ExperimentPlan, out_dir: Path) -> None:
    """Refuse a folder made by a different experiment; record this plan in it."""
    path = out_dir / PLAN_FILE
    if path.is_file():
        try:
            old = plan_from_dict(yaml.safe_load(path.read_text("utf-8")) or {})
        except (ParameterError, yaml.YAMLError) as exc:
            raise InputError(f"{path} is not a readable experiment file: {exc}") from None
        changed = _differences(old, plan)
        if changed:
            raise InputError(f"{out_dir} holds a batch with other {', '.join(changed)}; "
                             "resume it with the same values or choose another --out")
    out_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, yaml.safe_dump(plan.to_dict(), sort_keys=False))
    for folder in {(out_dir / RUNS_DIR / f"n{n}") for n in plan.robots}:
        remove_stale_temps(folder)


def run_batch(plan: ExperimentPlan, out_dir: str | Path, *, workers: int = 1,
              scheduler: str | None = None, runner: Runner | None = None,
              progress: Progress | None = None, retry_failed: bool = False) -> BatchSummary:
    """Run every unfinished run of ``plan`` into ``out_dir`` and write ``results.csv``.

    Args:
        plan: the experiment.
        out_dir: the batch folder (created); holds experiment.yaml, runs/, results.csv.
        workers: local processes; 1 runs in this process.
        scheduler: a Dask scheduler address (``tcp://host:port``); overrides ``workers``. The
            workers must see ``out_dir`` at the same path (a shared file system).
        runner: ``runner(scenario, run_dir) -> metrics``, writing ``run_dir`` atomically; a
            top-level function (it is pickled to the workers). Default :func:`simulate_run`.
        progress: called as ``progress(done, failed, total)`` at the start and after every run.
        retry_failed: also rerun runs recorded as errors.

    Raises:
        InputError: a bad plan or folder, before any run. KeyboardInterrupt is passed on after
        ``results.csv`` is written from the runs that finished.
    """
    out_dir = Path(out_dir)
    runner = runner or simulate_run
    plan.validate()
    specs = plan.expand()
    _prepare(plan, out_dir)
    pending, failed = [], 0
    for spec in specs:
        metrics = read_metrics(out_dir / spec.folder)
        if metrics is None or (retry_failed and metrics.get("stop_reason") == "error"):
            pending.append(spec)
        else:
            failed += metrics.get("stop_reason") == "error"
    done, total = len(specs) - len(pending), len(specs)
    skipped = done
    if progress is not None:
        progress(done, failed, total)
    tasks = [RunTask(spec, str(out_dir), runner) for spec in pending]
    if scheduler:
        outcomes = _dask(tasks, scheduler)
    elif workers > 1 and len(tasks) > 1:
        outcomes = _processes(tasks, min(workers, len(tasks)))
    else:
        outcomes = _serial(tasks)
    try:
        for outcome in outcomes:
            done += 1
            failed += outcome.failed
            if progress is not None:
                progress(done, failed, total)
    finally:
        outcomes.close()  # stops the workers now if we leave early
        results = out_dir / RESULTS_FILE
        write_results_csv(collect_records(out_dir, specs), results)
    return BatchSummary(out_dir, total, skipped, len(tasks), failed, results)
