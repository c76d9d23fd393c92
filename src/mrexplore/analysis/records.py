"""A batch's runs as records: every run of the plan found, or listed as left out with why."""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mrexplore.config import SECTIONS
from mrexplore.errors import InputError
from mrexplore.experiments.plan import load_plan
from mrexplore.io.records import (
    METRICS_FILE,
    make_record,
    read_metrics,
    read_results_csv,
)
from mrexplore.params import did_you_mean
from mrexplore.strategies import known_names

PLAN_FILE = "experiment.yaml"
RESULTS_FILE = "results.csv"


@dataclass(frozen=True)
class LeftOut:
    """A run of the plan whose folder holds no usable ``metrics.json``.

    Attributes:
        folder: the run folder, relative to the batch folder.
        reason: ``"missing"`` (no run folder or no metrics.json) or ``"corrupt"`` (a file that is
            not JSON, not a mapping, or has no ``stop_reason``).
        detail: what exactly is wrong, one line.
        grid: the run's grid point (world, start, strategy, robots, run, seed).
    """

    folder: str
    reason: str
    detail: str
    grid: dict[str, Any]


@dataclass(frozen=True)
class BatchRecords:
    """What a batch folder holds.

    Attributes:
        records: one flat record per usable run, in plan order.
        left_out: runs of the plan without a usable record.
        damaged: runs whose metrics.json is unusable now but whose results.csv row is used.
        planned: runs in the plan, ``None`` without an experiment.yaml.
        axes: the plan's parameter axes (columns of the records), in the plan's order.
    """

    records: list[dict[str, Any]]
    left_out: tuple[LeftOut, ...] = ()
    damaged: tuple[LeftOut, ...] = ()
    planned: int | None = None
    axes: tuple[str, ...] = ()


def axis_columns(records: Sequence[dict[str, Any]]) -> tuple[str, ...]:
    """The parameter axis columns of results rows: ``section.key`` or ``strategy.key`` columns
    (no metric column has a section's or strategy's name before a dot)."""
    heads = {*SECTIONS, *known_names()}
    columns = _unique(key for record in records for key in record)
    return tuple(c for c in columns if "." in c and c.split(".", 1)[0] in heads)


def run_folder_problem(run_dir: str | Path) -> tuple[str, str] | None:
    """``None`` if ``run_dir`` holds a finished run (:func:`~mrexplore.io.records.read_metrics`),
    else ``(reason, detail)`` with reason ``"missing"`` or ``"corrupt"``."""
    run_dir = Path(run_dir)
    if read_metrics(run_dir) is not None:
        return None
    if not run_dir.is_dir():
        return "missing", "no run folder"
    path = run_dir / METRICS_FILE
    if not path.is_file():
        return "missing", f"the run folder has no {METRICS_FILE}"
    try:
        data = json.loads(path.read_text("utf-8"))
    except OSError as exc:
        return "corrupt", f"{METRICS_FILE} cannot be read ({exc.strerror or exc})"
    except ValueError as exc:  # JSONDecodeError and UnicodeDecodeError
        return "corrupt", f"{METRICS_FILE} is not valid JSON ({exc})"
    if not isinstance(data, dict):
        return "corrupt", f"{METRICS_FILE} holds a {type(data).__name__}, not a record"
    return "corrupt", f"{METRICS_FILE} has no stop_reason"


def load_batch(batch_dir: str | Path) -> BatchRecords:
    """The records of a batch folder and the runs of its plan that have none.

    Records come from ``results.csv`` where it lists a run, else from the run's folder (a
    ``results.csv`` written before the run finished, or none at all). With an
    ``experiment.yaml`` every run of the plan is checked, so a run with a missing or corrupt
    ``metrics.json`` is reported instead of dropped.

    Raises:
        InputError: neither results.csv nor experiment.yaml, or an unreadable experiment.yaml.
    """
    batch_dir = Path(batch_dir)
    results, plan_file = batch_dir / RESULTS_FILE, batch_dir / PLAN_FILE
    if not results.is_file() and not plan_file.is_file():
        raise InputError(f"{batch_dir} is not a batch folder (no {RESULTS_FILE} or {PLAN_FILE})")
    rows = read_results_csv(results) if results.is_file() else []
    if not plan_file.is_file():
        return BatchRecords(rows, axes=axis_columns(rows))
    plan = load_plan(plan_file)
    specs = plan.expand()
    listed = {row.get("folder"): row for row in rows}
    records: list[dict[str, Any]] = []
    left_out: list[LeftOut] = []
    damaged: list[LeftOut] = []
    for spec in specs:
        problem = run_folder_problem(batch_dir / spec.folder)
        row = listed.pop(spec.folder, None)
        if problem is not None:
            (damaged if row is not None else left_out).append(
                LeftOut(spec.folder, *problem, grid=spec.grid()))
        if row is not None:
            records.append(row)
        elif problem is None:
            metrics = read_metrics(batch_dir / spec.folder)
            assert metrics is not None  # checked by run_folder_problem
            records.append(make_record(spec.grid(), metrics))
    records += listed.values()  # rows of runs no longer in the plan: kept, as before
    return BatchRecords(records, tuple(left_out), tuple(damaged), len(specs), tuple(plan.axes))


def load_records(batch_dir: str | Path) -> list[dict[str, Any]]:
    """The records of a batch folder (:func:`load_batch`)."""
    return load_batch(batch_dir).records


def _unique(values: Iterable[Any]) -> list[Any]:
    return list(dict.fromkeys(values))


def _groups(records: Sequence[dict], keys: Sequence[str]) -> dict[tuple, list[dict]]:
    """Records grouped by ``keys``, groups in order of first appearance."""
    groups: dict[tuple, list[dict]] = {}
    for record in records:
        groups.setdefault(tuple(record.get(k) for k in keys), []).append(record)
    return groups


def _measured(records: Sequence[dict]) -> list[dict]:
    return [r for r in records if r.get("stop_reason") != "error"]


def choose_baseline(strategies: Sequence[str], baseline: str | None = None) -> str:
    """``baseline`` if given (checked), else ``rrt`` if present (the thesis), else the first."""
    if baseline is not None:
        if baseline not in strategies:
            raise InputError(f"baseline '{baseline}' is not among the batch's strategies "
                             f"({', '.join(strategies)}){did_you_mean(baseline, strategies)}")
        return baseline
    if not strategies:
        raise InputError("no strategies in the batch")
    return "rrt" if "rrt" in strategies else strategies[0]


def count_left_out(runs: Iterable[LeftOut], reason: str) -> int:
    """How many of ``runs`` were left out for ``reason`` (``missing`` or ``corrupt``)."""
    return sum(run.reason == reason for run in runs)
