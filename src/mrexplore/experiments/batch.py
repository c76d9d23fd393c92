"""Batch experiments: a plan's runs on one or many processes or a Dask cluster.

The plan (:mod:`mrexplore.experiments.plan`) is the grid ``worlds x starts x strategies x robots``,
crossed with any parameter axes (:mod:`mrexplore.experiments.axes`), and ``runs`` repetitions of
every grid point, with common random numbers.

Each run is written by a *runner* ``runner(scenario, run_dir) -> metrics`` into its own folder
``<out>/runs/n<robots>/<world>_<start>_<strategy>_<run>`` (the seed's
``[WORLD]_[TYPE]_[CODE]_[RUN]``; each axis value adds ``_<key>-<value>`` before ``_<run>``),
atomically. :func:`run_batch` then

* refuses, before any run, a folder it cannot write, a folder with a ``results.csv`` or ``runs/``
  but no ``experiment.yaml`` (not a batch folder), and another experiment's folder;
* removes the temporary folders that killed writers left (:func:`remove_stale_temps`);
* skips every run whose folder already holds a finished ``metrics.json`` (resume);
* records a run that raises as ``stop_reason: "error"`` with its message and goes on;
* leaves every finished run intact on KeyboardInterrupt;
* rebuilds ``results.csv`` from the run folders at the end (also when interrupted), in plan order,
  so the table does not depend on the executor, the worker count or the finish order.

The serial, process and Dask executors all call the same :func:`execute_task`; the serial path is
the parallel one with one worker. Library code never prints: progress goes to a callback.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import yaml

from mrexplore.errors import InputError
from mrexplore.experiments.executors import dask_cluster, processes, serial
from mrexplore.experiments.plan import RUNS_DIR, ExperimentPlan, GridPoint, RunSpec, plan_from_dict
from mrexplore.experiments.runner import Runner, RunTask, simulate_run
from mrexplore.io.atomic import atomic_write_text, check_output_path, remove_stale_temps
from mrexplore.io.records import make_record, read_metrics, write_results_csv
from mrexplore.params import ParameterError

__all__ = ["BatchSummary", "collect_records", "run_batch"]

Progress = Callable[[int, int, int], None]

PLAN_FILE = "experiment.yaml"
RESULTS_FILE = "results.csv"


@dataclasses.dataclass(frozen=True)
class BatchSummary:
    """What a batch did: runs in the plan, skipped as finished, run now, failed (all), and the
    leftover temporary folders of killed writers it removed first."""

    out_dir: Path
    total: int
    skipped: int
    ran: int
    failed: int
    results: Path
    removed_temps: int = 0


def collect_records(out_dir: str | Path, specs: Iterable[RunSpec]) -> list[dict[str, Any]]:
    """One record per finished run of ``specs``, in their order (see :mod:`mrexplore.io.records`)."""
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


def _prepare(plan: ExperimentPlan, out_dir: Path) -> int:
    """Refuse a folder that cannot be written or is not this experiment's; record this plan in
    it; remove leftovers of killed writers. Returns how many leftovers were removed."""
    check_output_path(out_dir, "--out", into=True)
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
    else:
        # what a batch would overwrite or write into, in a folder that is no batch folder
        taken = [name for name in (RESULTS_FILE, RUNS_DIR)
                 if (out_dir / name).exists() or (out_dir / name).is_symlink()]
        if taken:
            raise InputError(f"--out {out_dir} holds {' and '.join(taken)} but no {PLAN_FILE}, so "
                             "it is no batch folder of mrexplore; it is left untouched: choose "
                             "another --out")
    out_dir.mkdir(parents=True, exist_ok=True)
    removed = remove_stale_temps(out_dir)
    atomic_write_text(path, yaml.safe_dump(plan.to_dict(), sort_keys=False))
    for folder in {(out_dir / RUNS_DIR / f"n{n}") for n in plan.robots}:
        removed += remove_stale_temps(folder)
    return removed


def run_batch(plan: ExperimentPlan, out_dir: str | Path, *, workers: int = 1,
              scheduler: str | None = None, runner: Runner | None = None,
              progress: Progress | None = None, retry_failed: bool = False) -> BatchSummary:
    """Run every unfinished run of ``plan`` into ``out_dir`` and write ``results.csv``.

    Args:
        plan: the experiment.
        out_dir: the batch folder (created); holds experiment.yaml, runs/, results.csv.
        workers: local processes (at least 1); 1 runs in this process.
        scheduler: a Dask scheduler address (``tcp://host:port``); overrides ``workers``. The
            workers must see ``out_dir`` at the same path (a shared file system).
        runner: ``runner(scenario, run_dir) -> metrics``, writing ``run_dir`` atomically; a
            top-level function (it is pickled to the workers). Default :func:`simulate_run`.
        progress: called as ``progress(done, failed, total)`` at the start and after every run.
        retry_failed: also rerun runs recorded as errors.

    Raises:
        InputError: a bad plan, worker count or folder, before any run. KeyboardInterrupt is
        passed on after ``results.csv`` is written from the runs that finished.
    """
    out_dir = Path(out_dir)
    runner = runner or simulate_run
    if workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    plan.validate()
    specs = plan.expand()
    removed = _prepare(plan, out_dir)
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
        outcomes = dask_cluster(tasks, scheduler)
    elif workers > 1 and len(tasks) > 1:
        outcomes = processes(tasks, min(workers, len(tasks)))
    else:
        outcomes = serial(tasks)
    try:
        for outcome in outcomes:
            done += 1
            failed += outcome.failed
            if progress is not None:
                progress(done, failed, total)
    finally:
        outcomes.close()  # stops the workers now if we leave early
        results = out_dir / RESULTS_FILE
        write_results_csv(collect_records(out_dir, specs), results, tuple(plan.axes))
    return BatchSummary(out_dir, total, skipped, len(tasks), failed, results, removed)
