"""A run's files on disk (DESIGN.md "Outputs"), written atomically by a list of output writers.

``write_run`` fills a temporary sibling folder and renames it into place, so a run folder is either
complete or absent: an interrupted batch never leaves half a run behind. Each output is an
:class:`OutputWriter`; :data:`WRITERS` is the default list, ``metrics.json`` last (its presence
marks a complete run folder). A new output format is a writer added to the list
(``docs/extending.md``).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

import numpy as np

from mrexplore.evaluation.record import flat_record, thesis_overlaps_line, thesis_stats_line
from mrexplore.grid import OccupancyMap
from mrexplore.io.atomic import atomic_dir
from mrexplore.io.picture import trajectory_image
from mrexplore.sim.loop import RunResult
from mrexplore.world import write_map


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
    """The published map of each robot and the merged map, as map_server .pgm + .yaml."""
    name = result.metrics["run_name"]
    spec = result.truth.spec
    for i, grid in enumerate(result.robot_maps):
        write_map(folder / f"{name}_robot_{i + 1}", OccupancyMap(np.asarray(grid), spec))
    if result.merged is not None:
        write_map(folder / f"{name}_merged", OccupancyMap(np.asarray(result.merged), spec))


def write_trajectory(result: RunResult, folder: Path) -> None:
    """trajectory.png: the merged map over the truth with each robot's path (thesis Fig. 12)."""
    if result.merged is not None:
        image = trajectory_image(result.truth, result.merged, result.trace.rows(),
                                 result.scenario.robots)
        image.save(folder / "trajectory.png")


def write_thesis_lines(result: RunResult, folder: Path) -> None:
    """The thesis' stats.txt and overlaps.txt lines (Appendix G; the run column is the seed)."""
    metrics = result.metrics
    record = {**flat_record(metrics), **{k: metrics[k] for k in ("world", "start", "seed",
                                                                   "robots")}}
    (folder / "stats.txt").write_text(thesis_stats_line(record) + "\n")
    (folder / "overlaps.txt").write_text(thesis_overlaps_line(record) + "\n")


def write_metrics(result: RunResult, folder: Path) -> None:
    """metrics.json: the run's record (:mod:`mrexplore.evaluation.record`)."""
    (folder / "metrics.json").write_text(metrics_json(result.metrics) + "\n")


# metrics.json last: its presence marks a complete run folder
WRITERS: tuple[OutputWriter, ...] = (write_trace, write_maps, write_trajectory,
                                     write_thesis_lines, write_metrics)


def write_run(result: RunResult, out_dir: Path | str,
              writers: Sequence[OutputWriter] = WRITERS) -> Path:
    """Write every output of ``result`` into ``out_dir`` atomically; returns ``out_dir``."""
    out_dir = Path(out_dir)
    with atomic_dir(out_dir, replace=True) as folder:
        for writer in writers:
            writer(result, folder)
    return out_dir
