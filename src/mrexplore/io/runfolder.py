"""A run's files on disk (DESIGN.md "Outputs"), written atomically by a list of output writers.

``write_run`` fills a temporary sibling folder and renames it into place, so a run folder is either
complete or absent: an interrupted batch never leaves half a run behind. Each output is an
:class:`OutputWriter`; :data:`WRITERS` is the default list, ``metrics.json`` last (its presence
marks a complete run folder). A new output format is a writer added to the list
(``docs/extending.md``).

Every run folder carries the marker :data:`RUN_MARKER` (``.mrexplore-run``: version, host, pid of
the writer). Only a folder with it is ever replaced, and only when asked (``replace=True``); an
existing folder without it is refused and left untouched, unless it is empty.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

import numpy as np

from mrexplore.config import Scenario
from mrexplore.errors import InputError
from mrexplore.evaluation.record import flat_record, thesis_overlaps_line, thesis_stats_line
from mrexplore.grid import OccupancyMap
from mrexplore.io.atomic import MARK_FILE, atomic_dir, check_output_path, has_mark
from mrexplore.io.picture import trajectory_image
from mrexplore.robot.merge import paste
from mrexplore.sim.loop import RunResult
from mrexplore.world import write_map

RUN_MARKER = MARK_FILE

class OutputWriter(Protocol):
    """Writes one kind of output of a finished run into its (temporary) folder."""

    def __call__(self, result: RunResult, folder: Path) -> None: ...


def metrics_json(metrics: dict) -> str:
    return json.dumps(metrics, indent=2, sort_keys=False, allow_nan=False, default=_plain)


def _plain(value):
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _fmt(value: float) -> str:
    if isinstance(value, float) and not math.isfinite(value):
        return ""
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def write_trace(result: RunResult, folder: Path) -> None:
    """trace.csv: the evaluator's time series."""
    with open(folder / "trace.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(result.trace.columns())
        writer.writerows([[_fmt(v) for v in row] for row in result.trace.rows()])


def write_maps(result: RunResult, folder: Path) -> None:
    """The published map of each robot and the merged map, as map_server .pgm + .yaml, each
    with its own size and origin (gmapping's extents)."""
    name = result.metrics["run_name"]
    spec = result.truth.spec
    for i, grid in enumerate(result.robot_maps):
        own = result.robot_specs[i] if result.robot_specs else spec
        write_map(folder / f"{name}_robot_{i + 1}", OccupancyMap(np.asarray(grid), own))
    if result.merged is not None:
        merged_spec = result.merged_spec or spec
        write_map(folder / f"{name}_merged", OccupancyMap(np.asarray(result.merged), merged_spec))


def write_trajectory(result: RunResult, folder: Path) -> None:
    """trajectory.png: the merged map over the truth with each robot's path (thesis Fig. 12)."""
    if result.merged is not None:
        merged = np.asarray(result.merged)
        if result.merged_spec is not None and result.merged_spec != result.truth.spec:
            merged = paste(merged, result.merged_spec, result.truth.spec)  # drawn over the truth
        image = trajectory_image(result.truth, merged, result.trace.rows(),
                                 result.scenario.robots, metrics=result.metrics)
        image.save(folder / "trajectory.png")


def write_thesis_lines(result: RunResult, folder: Path) -> None:
    """The thesis' stats.txt and overlaps.txt lines (Appendix G; the run column is the seed)."""
    metrics = result.metrics
    record = {**flat_record(metrics), **{k: metrics[k] for k in ("world", "start", "seed",
                                                                   "robots")}}
    (folder / "stats.txt").write_text(thesis_stats_line(record) + "\n")
    (folder / "overlaps.txt").write_text(thesis_overlaps_line(record) + "\n")


def write_error(result: RunResult, folder: Path) -> None:
    """error.txt: the message of a run that ended in ``error`` (as a batch's failed runs have)."""
    if result.metrics.get("stop_reason") == "error":
        (folder / "error.txt").write_text(f"{result.metrics.get('error')}\n")


def write_metrics(result: RunResult, folder: Path) -> None:
    """metrics.json: the run's record (:mod:`mrexplore.evaluation.record`)."""
    (folder / "metrics.json").write_text(metrics_json(result.metrics) + "\n")


# metrics.json last: its presence marks a complete run folder
WRITERS: tuple[OutputWriter, ...] = (write_trace, write_maps, write_trajectory,
                                     write_thesis_lines, write_error, write_metrics)


def is_run_folder(folder: str | Path) -> bool:
    """Whether ``folder`` is a run folder mrexplore wrote (it carries :data:`RUN_MARKER`)."""
    return has_mark(folder)


def _settings(scenario: Scenario) -> dict:
    """The scenario's canonical dict without what its default name already shows in full."""
    settings = scenario.to_dict()
    shown = ["strategy", "seed"]
    shown += [] if scenario.world.endswith((".yaml", ".yml")) else ["world"]  # a map file: its stem
    shown += ["start"] if scenario.start in ("near", "far") else []  # explicit poses: "custom"
    for key in shown:
        settings.pop(key)
    return settings


def run_folder_name(scenario: Scenario) -> str:
    """The default folder name of a run: ``[WORLD]_[TYPE]_[CODE]_[RUN]``, plus a digest if needed.

    Two runs that differ in anything but world, start, strategy and seed get different names: a
    scenario that changes any other setting from its strategy's defaults (``--set``, ``--config``,
    ``--robots``, a map file or explicit starts, which the name shows only as their stem and
    ``custom``) gets the first 6 hex digits of the SHA-256 of its canonical settings appended, e.g.
    ``office_near_cfe_1_3fa2c1``. An explicit ``run_name`` is used as it is.
    """
    if scenario.run_name:
        return scenario.run_name
    settings = _settings(scenario)
    if settings == _settings(Scenario(strategy=scenario.strategy)):
        return scenario.name()
    canonical = json.dumps(settings, sort_keys=True, separators=(",", ":"), default=str)
    return f"{scenario.name()}_{hashlib.sha256(canonical.encode()).hexdigest()[:6]}"


def check_run_folder(out_dir: str | Path, *, replace: bool = False, what: str = "--out") -> None:
    """Refuse, before the run, a run folder that cannot or must not be written.

    Refused: whatever :func:`mrexplore.io.atomic.check_output_path` refuses; an existing folder
    that is not empty and not a run folder of mrexplore (never touched); an earlier run folder
    when ``replace`` is false.

    Raises:
        InputError: one line naming the folder and what to do.
    """
    out_dir = Path(out_dir)
    check_output_path(out_dir, what)
    _check_existing(out_dir, replace, what)


def _check_existing(out_dir: Path, replace: bool, what: str) -> None:
    if not out_dir.is_dir():
        return
    if is_run_folder(out_dir):
        if not replace:
            raise InputError(f"{what} {out_dir} holds an earlier run; pass --replace to replace it "
                             "or choose another --out")
    elif any(out_dir.iterdir()):
        raise InputError(f"{what} {out_dir} exists and is not a run folder of mrexplore (no "
                         f"{RUN_MARKER}); it is left untouched: choose another --out")


def write_run(result: RunResult, out_dir: Path | str,
              writers: Sequence[OutputWriter] = WRITERS, *, replace: bool = False) -> Path:
    """Write every output of ``result`` into ``out_dir`` atomically; returns ``out_dir``.

    Args:
        result: the finished run.
        out_dir: the run folder. It may exist only empty, or as a run folder of mrexplore with
            ``replace`` true; it is then replaced atomically (the old or the new run is complete
            on disk at every instant).
        writers: the outputs to write.
        replace: replace an earlier run folder.

    Raises:
        InputError: ``out_dir`` exists and may not be replaced (checked again here, although the
            command line checks before simulating).
    """
    out_dir = Path(out_dir)
    _check_existing(out_dir, replace, "run folder")
    with atomic_dir(out_dir, replace=out_dir.is_dir(), mark=True) as folder:
        for writer in writers:
            writer(result, folder)
    return out_dir
