"""Result files: atomic writes, run folders read back as flat records, and ``results.csv`` I/O.

Every file a batch leaves behind is written atomically: the bytes go to a temporary file (or
folder) beside the target, which is then renamed over it with :func:`os.replace` (a rename within
one file system is atomic on POSIX and Windows). A reader therefore sees either the old state or
the new one, never half a file, and an interrupted batch loses nothing that had finished.

A *record* is one run as a flat mapping of scalars: the grid point (world, start, strategy,
robots, run, seed, folder) followed by every scalar metric of its ``metrics.json``, with nested
values spread over columns (:func:`flatten_metrics`).
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import shutil
import tempfile
import uuid
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "GRID_COLUMNS",
    "METRICS_FILE",
    "TEMP_MARK",
    "TRACE_FILE",
    "as_number",
    "atomic_dir",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_text",
    "flatten_metrics",
    "is_complete",
    "make_record",
    "read_metrics",
    "read_results_csv",
    "read_trace",
    "remove_stale_temps",
    "write_results_csv",
    "write_table_csv",
]

METRICS_FILE = "metrics.json"
TRACE_FILE = "trace.csv"
# Temporary siblings carry this mark so that a later batch can recognise and remove the leftovers
# of a process that was killed between writing and renaming.
TEMP_MARK = ".tmp-"
# Keys of metrics.json that a record takes from the grid point instead (or drops: the scenario is
# kept whole in metrics.json and is too deep for a table).
_NOT_FLATTENED = ("world", "start", "strategy", "robots", "seed", "scenario", "run_name")
GRID_COLUMNS: tuple[str, ...] = ("world", "start", "strategy", "robots", "run", "seed", "folder")


# --------------------------------------------------------------------------------------------------
# Atomic writes


def _temp_sibling(path: Path) -> Path:
    return path.with_name(f".{path.name}{TEMP_MARK}{os.getpid()}-{uuid.uuid4().hex[:8]}")


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temp file in the same folder, fsync, os.replace)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temp = tempfile.mkstemp(prefix=f".{path.name}{TEMP_MARK}", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temp)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _json_safe(value: Any) -> Any:
    """NaN and infinities become ``null`` (JSON has none); numpy scalars become Python ones."""
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def atomic_write_json(path: str | Path, data: Any) -> None:
    """Write ``data`` as indented JSON atomically (NaN / inf written as ``null``)."""
    atomic_write_text(path, json.dumps(_json_safe(data), indent=2, allow_nan=False) + "\n")


@contextlib.contextmanager
def atomic_dir(final: str | Path, *, replace: bool = False) -> Iterator[Path]:
    """Build a folder under a temporary sibling name and rename it to ``final`` on success.

    Args:
        final: the folder to create.
        replace: remove an existing ``final`` just before the rename (else an existing folder
            is an error).

    Yields:
        The temporary folder to fill. On an exception (KeyboardInterrupt included) it is removed
        and ``final`` is left as it was.
    """
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    temp = _temp_sibling(final)
    temp.mkdir()
    try:
        yield temp
        if replace and final.exists():
            shutil.rmtree(final)
        os.replace(temp, final)
    except BaseException:
        shutil.rmtree(temp, ignore_errors=True)
        raise


def remove_stale_temps(folder: str | Path) -> int:
    """Remove hidden entries (names starting with ``.``) of ``folder``: temporary siblings left by
    writers that were killed between writing and renaming (they carry :data:`TEMP_MARK`).

    Only call this on a folder that holds nothing else hidden and that no other process is
    writing into. Returns how many entries were removed.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return 0
    removed = 0
    for entry in folder.iterdir():
        if not entry.name.startswith("."):
            continue
        if entry.is_dir():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            with contextlib.suppress(OSError):
                entry.unlink()
        removed += 1
    return removed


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


def flatten_metrics(metrics: dict[str, Any]) -> dict[str, Any]:
    """The scalar metrics of a ``metrics.json`` as flat columns.

    ``distance_m: [a, b]`` -> ``r1_dist_m, r2_dist_m``; ``map_overlap: {"merged": x}`` ->
    ``map_overlap_merged``; ``time_to: {"0.95": t}`` -> ``time_to_0.95``; any other list or
    mapping is spread the same way (``key_1``.., ``key_sub``). The grid keys and the scenario are
    left out (a record takes them from the plan).

    >>> flatten_metrics({"distance_m": [1.0, 2.0], "time_to": {"0.5": None}, "complete": True})
    {'r1_dist_m': 1.0, 'r2_dist_m': 2.0, 'time_to_0.5': None, 'complete': True}
    """
    flat: dict[str, Any] = {}
    for key, value in metrics.items():
        if key in _NOT_FLATTENED:
            continue
        if key == "distance_m":
            for i, item in enumerate(value or [], start=1):
                flat[f"r{i}_dist_m"] = item
        elif isinstance(value, dict):
            for sub, item in value.items():
                if not isinstance(item, dict | list):
                    flat[f"{key}_{sub}"] = item
        elif isinstance(value, list | tuple):
            for i, item in enumerate(value, start=1):
                if not isinstance(item, dict | list):
                    flat[f"{key}_{i}"] = item
        else:
            flat[key] = value
    return flat


def make_record(grid: dict[str, Any], metrics: dict[str, Any]) -> dict[str, Any]:
    """One results row: the grid point columns (:data:`GRID_COLUMNS`) then the flat metrics."""
    record = {column: grid.get(column) for column in GRID_COLUMNS}
    record.update(flatten_metrics(metrics))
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


def write_results_csv(records: Sequence[dict[str, Any]], path: str | Path) -> None:
    """Write run records as ``results.csv`` atomically, the grid columns first."""
    write_table_csv(records, path, GRID_COLUMNS)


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
