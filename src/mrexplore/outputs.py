"""A run's files on disk (DESIGN.md "Outputs"), written atomically.

``write_run`` fills a temporary sibling folder and renames it into place, so a run folder is either
complete or absent: an interrupted batch never leaves half a run behind.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from mrexplore.grid import FREE, OCCUPIED, OccupancyMap
from mrexplore.results import atomic_dir
from mrexplore.simulation import RunResult
from mrexplore.worlds import write_map

ROBOT_COLOURS = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (255, 127, 14),
                 (140, 86, 75), (227, 119, 194), (23, 190, 207)]


def run_name(scenario) -> str:
    """``[WORLD]_[TYPE]_[CODE]_[RUN]`` like the seed (RUN is the seed), or ``scenario.run_name``."""
    return scenario.name()


def metrics_json(metrics: dict) -> str:
    return json.dumps(metrics, indent=2, sort_keys=False, allow_nan=False, default=_plain)


def _plain(value):
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def stats_line(metrics: dict, run: str | int) -> str:
    """The seed's stats.txt row: world, type, run, time, free m2, occupied m2, ratio, r1.. dist."""
    t = metrics["exploration_time_s"] if metrics["complete"] else metrics["sim_time_s"]
    cells = [metrics["world"], metrics["start"], str(run), f"{t:g}",
             f"{metrics['merged_free_m2']:g}", f"{metrics['merged_occupied_m2']:g}",
             f"{metrics['seed_explored_ratio']:g}"]
    cells += [f"{d:g}" for d in metrics["distance_m"]]
    return "\t".join(cells)


def overlaps_line(metrics: dict, run: str | int) -> str:
    """The seed's overlaps.txt row: world, type, run, overlap of each robot map, then merged."""
    overlap = metrics["map_overlap"]
    robots = [overlap[k] for k in sorted((k for k in overlap if k != "merged"),
                                         key=lambda k: int(k.split("_")[1]))]
    cells = [metrics["world"], metrics["start"], str(run)] + [f"{v:g}" for v in robots]
    return "\t".join(cells + [f"{overlap['merged']:g}"])


def trajectory_image(truth: OccupancyMap, merged: np.ndarray | None, trace_rows: list[list[float]],
                     n_robots: int, scale: int = 4) -> Image.Image:
    """The merged map over the ground truth with each robot's path (thesis Fig. 12)."""
    data = truth.data
    rgb = np.full(data.shape + (3,), 205, dtype=np.uint8)
    rgb[data == FREE] = (235, 235, 235)
    rgb[data == OCCUPIED] = (120, 120, 120)
    if merged is not None:
        rgb[merged == FREE] = (255, 255, 255)
        rgb[merged == OCCUPIED] = (0, 0, 0)
    image = Image.fromarray(rgb[::-1]).resize((data.shape[1] * scale, data.shape[0] * scale),
                                              Image.Resampling.NEAREST)
    draw = ImageDraw.Draw(image)
    spec = truth.spec

    def pixel(x: float, y: float) -> tuple[float, float]:
        return ((x - spec.origin_x) / spec.resolution * scale,
                (spec.rows - (y - spec.origin_y) / spec.resolution) * scale)

    for i in range(n_robots):
        colour = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
        pts = [pixel(row[4 + 4 * i], row[5 + 4 * i]) for row in trace_rows]
        if len(pts) > 1:
            draw.line(pts, fill=colour, width=max(1, scale // 2))
        if pts:
            for (px, py), size in ((pts[0], scale), (pts[-1], scale * 1.5)):
                draw.ellipse([px - size, py - size, px + size, py + size], outline=colour,
                             width=2)
    return image


def write_run(result: RunResult, out_dir: Path | str) -> Path:
    """Write every output of ``result`` into ``out_dir`` atomically; returns ``out_dir``."""
    out_dir = Path(out_dir)
    with atomic_dir(out_dir, replace=True) as folder:
        _write_files(result, folder)
    return out_dir


def _write_files(result: RunResult, folder: Path) -> None:
    metrics = result.metrics
    name = metrics["run_name"]
    n = result.scenario.robots
    rows = result.trace.rows()
    with open(folder / "trace.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(result.trace.columns())
        writer.writerows([[_fmt(v) for v in row] for row in rows])
    spec = result.truth.spec
    for i, grid in enumerate(result.robot_maps):
        write_map(folder / f"{name}_robot_{i + 1}", OccupancyMap(np.asarray(grid), spec))
    if result.merged is not None:
        write_map(folder / f"{name}_merged", OccupancyMap(np.asarray(result.merged), spec))
        trajectory_image(result.truth, result.merged, rows, n).save(folder / "trajectory.png")
    run = result.scenario.seed
    (folder / "stats.txt").write_text(stats_line(metrics, run) + "\n")
    (folder / "overlaps.txt").write_text(overlaps_line(metrics, run) + "\n")
    # metrics.json last: its presence marks a complete run folder
    (folder / "metrics.json").write_text(metrics_json(metrics) + "\n")


def _fmt(value: float) -> str:
    if isinstance(value, float) and not math.isfinite(value):
        return ""
    return f"{value:.6g}" if isinstance(value, float) else str(value)
