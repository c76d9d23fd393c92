"""Run records: run folders read back as flat records, and ``results.csv`` I/O.

Every file is written atomically (:mod:`mrexplore.io.atomic`), so an interrupted batch loses
nothing that had finished.

A *record* is one run as a flat mapping of scalars: the grid point (world, start, strategy,
robots, the batch's parameter axes, run, seed, folder) followed by every scalar metric of its
``metrics.json``, with nested values spread over columns
(:func:`mrexplore.evaluation.record.flat_record`).
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mrexplore.evaluation.record import flat_record
from mrexplore.io.atomic import atomic_write_text

__all__ = [
    "GRID_COLUMNS",
    "METRICS_FILE",
    "TRACE_FILE",
    "as_number",
    "is_complete",
    "make_record",
    "read_metrics",
    "read_results_csv",
    "read_trace",
    "write_results_csv",
    "write_table_csv",
]

METRICS_FILE = "metrics.json"
TRACE_FILE = "trace.csv"
GRID_COLUMNS: tuple[str, ...] = ("world", "start", "strategy", "robots", "run", "seed", "folder")


# --------------------------------------------------------------------------------------------------
# Run folders


def read_metrics(run_dir: str | Path) -> dict[str, Any] | None:
    """The ``metrics.json`` of a run folder, or ``None`` if missing or not a finished record."""
    path = Path(run_dir) / METRICS_FILE
    try:
        data = json.loads(path.read_text("utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or "stop_reason" not in data:
        return None
    return data


def is_complete(run_dir: str | Path) -> bool:
    """Whether ``run_dir`` holds a finished run (a readable metrics.json with a stop reason)."""
    return read_metrics(run_dir) is not None


def _leading(axes: Sequence[str]) -> tuple[str, ...]:
    """The grid columns with a batch's parameter axis columns after ``robots``."""
    return (*GRID_COLUMNS[:4], *axes, *GRID_COLUMNS[4:])


def make_record(grid: dict[str, Any], metrics: dict[str, Any]) -> dict[str, Any]:
    """One results row: the grid point columns (:data:`GRID_COLUMNS`, with any other key of
    ``grid``, a parameter axis, after ``robots``) then the flat metrics."""
    axes = [key for key in grid if key not in GRID_COLUMNS]
    record = {column: grid.get(column) for column in _leading(axes)}
    record.update(flat_record(metrics))
    return record


def read_trace(run_dir: str | Path) -> dict[str, np.ndarray] | None:
    """The columns of a run's ``trace.csv`` as float arrays, or ``None`` if there is none."""
    path = Path(run_dir) / TRACE_FILE
    try:
        text = path.read_text("utf-8")
    except OSError:
        return None
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return None
    header, body = rows[0], [row for row in rows[1:] if row]
    values = np.array([[_to_float(cell) for cell in row] for row in body], dtype=float)
    values = values.reshape(len(body), len(header))
    return {name.strip(): values[:, i] for i, name in enumerate(header)}


def as_number(value: Any) -> float | None:
    """``value`` as a finite float, or ``None`` (missing, NaN, infinite, boolean or text)."""
    if value is None or isinstance(value, bool):
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        return None
    return number if math.isfinite(number) else None


def _to_float(cell: str) -> float:
    try:
        return float(cell)
    except ValueError:
        return math.nan


# --------------------------------------------------------------------------------------------------
# results.csv


def _columns(records: Sequence[dict[str, Any]], leading: Sequence[str]) -> list[str]:
    """``leading`` columns first, then every other key in order of first appearance."""
    columns = list(leading)
    seen = set(columns)
    for record in records:
        for key in record:
            if key not in seen:
                seen.add(key)
                columns.append(key)
    return columns


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def write_table_csv(rows: Sequence[dict[str, Any]], path: str | Path,
                    leading: Sequence[str] = ()) -> None:
    """Write dict rows as CSV atomically: ``leading`` columns, then the rest in first-seen order.

    A missing value (``None``, NaN) is an empty cell; floats keep every digit (``repr``).
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    columns = _columns(rows, leading)
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row.get(column)) for column in columns])
    atomic_write_text(path, buffer.getvalue())


def write_results_csv(records: Sequence[dict[str, Any]], path: str | Path,
                      axes: Sequence[str] = ()) -> None:
    """Write run records as ``results.csv`` atomically, the grid columns first (parameter
    ``axes`` after ``robots``)."""
    write_table_csv(records, path, _leading(axes))


def _parse_cell(text: str) -> Any:
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_results_csv(path: str | Path) -> list[dict[str, Any]]:
    """Read a results table back: empty cells are ``None``, numbers and booleans typed."""
    with open(path, newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        return [{key: _parse_cell(value or "") for key, value in row.items()} for row in reader]
