"""One run of a batch: the default runner, and a run that raises becoming an error record.

A *runner* ``runner(scenario, run_dir) -> metrics`` writes one run into its own folder,
atomically, replacing a folder already there (a retried run) atomically too. :func:`execute_task`
is what every executor (serial, processes, Dask) calls.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from mrexplore import __version__
from mrexplore.config import Scenario
from mrexplore.errors import InputError
from mrexplore.evaluation.record import error_record
from mrexplore.experiments.plan import RunSpec
from mrexplore.io.atomic import atomic_dir, atomic_write_json, atomic_write_text
from mrexplore.io.records import read_metrics
from mrexplore.io.runfolder import is_run_folder, write_run
from mrexplore.sim.loop import run as simulate

__all__ = ["RunOutcome", "RunTask", "Runner", "error_metrics", "execute_task", "simulate_run"]

Runner = Callable[[Scenario, Path], dict]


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
    result = simulate(scenario)
    write_run(result, run_dir, replace=True)
    return result.metrics


def error_metrics(spec: RunSpec, message: str, wall_time_s: float | None = None) -> dict:
    """The metrics.json of a run that raised: every key of a real run, metrics ``null``."""
    scenario = spec.scenario
    identity = {"world": scenario.world, "start": scenario.start, "strategy": scenario.strategy,
                "robots": scenario.robots, "seed": scenario.seed, "run_name": scenario.run_name}
    provenance = {"version": __version__, "start_poses": None, "scenario": scenario.to_dict()}
    return error_record(identity, message, provenance, wall_time_s)


def _write_error(spec: RunSpec, run_dir: Path, message: str, details: str,
                 wall_time_s: float | None) -> None:
    with atomic_dir(run_dir, replace=run_dir.is_dir(), mark=True) as temp:
        atomic_write_json(temp / "metrics.json", error_metrics(spec, message, wall_time_s))
        atomic_write_text(temp / "error.txt", details)


def _message(exc: BaseException) -> str:
    return str(exc) if isinstance(exc, InputError) else f"{type(exc).__name__}: {exc}"


def _foreign(run_dir: Path) -> bool:
    """A folder in the run's place that mrexplore did not write (and that is not empty)."""
    return run_dir.is_dir() and not is_run_folder(run_dir) and any(run_dir.iterdir())


def execute_task(task: RunTask) -> RunOutcome:
    """Run one task in this process; an exception becomes an error record, not a crash.

    A folder left by an earlier (failed, retried) run is replaced atomically by the runner. A
    folder in the run's place that mrexplore did not write is left untouched and the run is
    failed without running. KeyboardInterrupt is not caught: the run's folder then stays as it was
    (the runner writes it atomically).
    """
    spec = task.spec
    run_dir = Path(task.out_dir) / spec.folder
    if _foreign(run_dir):
        return RunOutcome(spec.folder, "error", f"{run_dir} is not a run folder of mrexplore "
                          "(no .mrexplore-run); it is left untouched and the run was not done")
    started = time.perf_counter()
    try:
        spec.load_plugins()  # a worker that cannot read the plugin files gets their text here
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


def lost(task: RunTask, exc: BaseException) -> RunOutcome:
    """A task whose worker died (a crash, a killed Dask worker): recorded by the parent."""
    message = f"worker lost: {_message(exc)}"
    if _foreign(Path(task.out_dir) / task.spec.folder):
        return RunOutcome(task.spec.folder, "error", message)
    _write_error(task.spec, Path(task.out_dir) / task.spec.folder, message,
                 "".join(traceback.format_exception(exc)), None)
    return RunOutcome(task.spec.folder, "error", message)
