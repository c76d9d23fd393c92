"""Figures of a batch: box plots (thesis Fig. 13), trajectory sheets (Appendix K), completeness.

Matplotlib's object API only: every function builds and returns its own
:class:`matplotlib.figure.Figure` with an Agg canvas, so nothing touches pyplot's global state and
figures can be drawn from any thread or process without a display.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from mrexplore.errors import InputError
from mrexplore.evaluation.record import TABLE1
from mrexplore.experiments.axes import axis_label
from mrexplore.io.atomic import atomic_write_bytes
from mrexplore.io.picture import ROBOT_COLOURS
from mrexplore.io.records import as_number, read_trace
from mrexplore.world import load_world

__all__ = ["box_plots", "completeness_curves", "draw_all", "save_figure", "trajectory_sheet"]

STRATEGY_COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf"]
INCOMPLETE = "#d62728"
SHEET_COLUMNS = 5


def _figure(width: float, height: float) -> Figure:
    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def save_figure(figure: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Render ``figure`` as PNG and write it atomically."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    atomic_write_bytes(path, buffer.getvalue())
    return Path(path)


def _unique(values) -> list:
    return list(dict.fromkeys(values))


def _colour(strategies: Sequence[str], strategy: str) -> str:
    return STRATEGY_COLOURS[strategies.index(strategy) % len(STRATEGY_COLOURS)]


# --------------------------------------------------------------------------------------------------
# Box plots


def box_plots(records: Sequence[dict], metrics: Sequence[tuple[str, str]],
              title: str = "") -> Figure:
    """One panel per metric (rows) and world (columns), one box per strategy (thesis Fig. 13).

    Args:
        records: results rows of one start configuration and team size.
        metrics: ``(column, axis label)`` pairs.
    """
    worlds = _unique(r["world"] for r in records)
    strategies = _unique(r["strategy"] for r in records)
    figure = _figure(1.2 + 2.4 * len(worlds), 0.6 + 2.0 * len(metrics))
    axes = figure.subplots(len(metrics), len(worlds), squeeze=False)
    for row, (key, label) in enumerate(metrics):
        for col, world in enumerate(worlds):
            ax = axes[row][col]
            samples = [[v for r in records if r["world"] == world and r["strategy"] == s
                        and (v := as_number(r.get(key))) is not None] for s in strategies]
            positions = [i + 1 for i, sample in enumerate(samples) if sample]
            if positions:
                boxes = ax.boxplot([s for s in samples if s], positions=positions, widths=0.6,
                                   patch_artist=True)
                for patch, pos in zip(boxes["boxes"], positions, strict=True):
                    patch.set_facecolor(_colour(strategies, strategies[pos - 1]))
                    patch.set_alpha(0.6)
            else:
                ax.text(0.5, 0.5, "no data", transform=ax.transAxes, ha="center", va="center",
                        fontsize=8, color="grey")
                ax.set_yticks([])
            ax.ticklabel_format(axis="y", useOffset=False)
            ax.set_xticks(range(1, len(strategies) + 1), strategies, fontsize=8)
            ax.set_xlim(0.4, len(strategies) + 0.6)
            ax.tick_params(axis="y", labelsize=8)
            if row == 0:
                ax.set_title(world, fontsize=10)
            if col == 0:
                ax.set_ylabel(label, fontsize=8)
    if title:
        figure.suptitle(title, fontsize=11)
    return figure


# --------------------------------------------------------------------------------------------------
# Trajectory sheets


def _truth_image(world: str) -> tuple[np.ndarray, tuple[float, float, float, float]] | None:
    """The ground truth as a grey image (free white, walls dark) with its extent, if loadable."""

    try:
        truth = load_world(world).truth
    except (InputError, OSError):
        return None
    data = truth.data
    grey = np.full(data.shape, 0.82)
    grey[data == 0] = 1.0
    grey[data == 100] = 0.45
    return grey, truth.spec.bounds


def trajectory_sheet(records: Sequence[dict], batch_dir: str | Path, title: str = "",
                     truth: tuple[np.ndarray, tuple[float, float, float, float]] | None = None
                     ) -> Figure:
    """One small panel per run: ground truth in grey, each robot's path from trace.csv.

    Incomplete runs are outlined in red (thesis Appendix K). Runs are the rows of one world,
    start, team size and strategy, in the given order.
    """
    count = max(1, len(records))
    cols = min(SHEET_COLUMNS, count)
    rows = math.ceil(count / cols)
    figure = _figure(2.4 * cols, 0.5 + 2.4 * rows)
    axes = figure.subplots(rows, cols, squeeze=False)
    for ax in axes.flat:
        ax.set_axis_off()
    for ax, record in zip(axes.flat, records, strict=False):
        ax.set_axis_on()
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_aspect("equal")
        if truth is not None:
            grey, (x0, x1, y0, y1) = truth
            ax.imshow(grey, cmap="gray", vmin=0, vmax=1, origin="lower", extent=(x0, x1, y0, y1),
                      interpolation="nearest")
        trace = read_trace(Path(batch_dir) / str(record.get("folder", "")))
        for i in range(1, int(record.get("robots") or 0) + 1):
            if trace is None or f"r{i}_x" not in trace:
                break
            colour = tuple(c / 255 for c in ROBOT_COLOURS[(i - 1) % len(ROBOT_COLOURS)])
            ax.plot(trace[f"r{i}_x"], trace[f"r{i}_y"], color=colour, linewidth=0.9)
            ax.plot(trace[f"r{i}_x"][:1], trace[f"r{i}_y"][:1], "o", color=colour, markersize=3)
        complete = record.get("complete") is True
        label = f"run {record.get('run')}" + ("" if complete else f" ({record.get('stop_reason')})")
        ax.set_title(label, fontsize=8, color="black" if complete else INCOMPLETE)
        for spine in ax.spines.values():
            spine.set_edgecolor("black" if complete else INCOMPLETE)
            spine.set_linewidth(0.6 if complete else 2.5)
    if title:
        figure.suptitle(title, fontsize=11)
    return figure


# --------------------------------------------------------------------------------------------------
# Completeness over time


def _curves(records: Sequence[dict], batch_dir: Path) -> list[tuple[np.ndarray, np.ndarray]]:
    curves = []
    for record in records:
        trace = read_trace(batch_dir / str(record.get("folder", "")))
        if trace is not None and trace.get("time_s", np.empty(0)).size and "completeness" in trace:
            curves.append((trace["time_s"], trace["completeness"]))
    return curves


def completeness_curves(records: Sequence[dict], batch_dir: str | Path, title: str = "",
                        samples: int = 300) -> Figure:
    """Completeness against simulated time: mean line and min-max band per strategy and world.

    A run that stopped keeps its final completeness until the longest run's end, so the mean
    is over all runs at every time.
    """
    batch_dir = Path(batch_dir)
    worlds = _unique(r["world"] for r in records)
    strategies = _unique(r["strategy"] for r in records)
    figure = _figure(1.0 + 3.2 * len(worlds), 3.2)
    axes = figure.subplots(1, len(worlds), squeeze=False)[0]
    for ax, world in zip(axes, worlds, strict=True):
        for strategy in strategies:
            runs = [r for r in records if r["world"] == world and r["strategy"] == strategy]
            curves = _curves(runs, batch_dir)
            if not curves:
                continue
            end = max(float(t[-1]) for t, _ in curves)
            grid = np.linspace(0.0, end, samples)
            values = np.array([np.interp(grid, t, c) for t, c in curves])
            colour = _colour(strategies, strategy)
            ax.fill_between(grid, values.min(axis=0), values.max(axis=0), color=colour,
                            alpha=0.2, linewidth=0)
            ax.plot(grid, values.mean(axis=0), color=colour, label=f"{strategy} (n {len(curves)})")
        ax.set_title(world, fontsize=10)
        ax.set_xlabel("simulated time [s]", fontsize=8)
        ax.set_ylim(0, 1.02)
        ax.tick_params(labelsize=8)
        if ax.get_legend_handles_labels()[0]:  # runs without a trace.csv draw no curve
            ax.legend(fontsize=7, loc="lower right")
    axes[0].set_ylabel("completeness (mean, min-max band)", fontsize=8)
    if title:
        figure.suptitle(title, fontsize=11)
    return figure


# --------------------------------------------------------------------------------------------------
# Everything for a report


def _axes_tag(axes: Sequence[str], values: Sequence[Any]) -> tuple[str, str]:
    """File tag and title text of a group's parameter axis values (empty without axes)."""
    pairs = list(zip(axes, values, strict=True))
    tag = "".join(f"_{key}-{axis_label(value)}" for key, value in pairs)
    return tag, "".join(f", {key} {value}" for key, value in pairs)


def draw_all(records: Sequence[dict], batch_dir: str | Path, fig_dir: str | Path,
             baseline: str | None = None, axes: Sequence[str] = ()) -> list[Path]:
    """Box plots and completeness curves per start, team size and axis values, trajectory sheets
    per world, start, team size, axis values and strategy; error runs are left out. Returns the
    files written."""

    batch_dir, fig_dir = Path(batch_dir), Path(fig_dir)
    measured = [r for r in records if r.get("stop_reason") != "error"]
    metrics = [(column, m.short) for column, m in TABLE1]
    written = []
    truths: dict[str, Any] = {}
    def key(r: dict) -> tuple:
        return (r["start"], r["robots"], *(r.get(axis) for axis in axes))

    for start, robots, *values in _unique(key(r) for r in measured):
        group = [r for r in measured if key(r) == (start, robots, *values)]
        if baseline is not None:  # the baseline's boxes first, like the thesis' RRT | CFE order
            group.sort(key=lambda r: r["strategy"] != baseline)
        axes_tag, axes_text = _axes_tag(axes, values)
        tag = f"{start}_n{robots}{axes_tag}"
        label = f"start {start}, {robots} robots{axes_text}"
        written.append(save_figure(box_plots(group, metrics, label), fig_dir / f"box_{tag}.png"))
        written.append(save_figure(completeness_curves(group, batch_dir, label),
                                   fig_dir / f"completeness_{tag}.png"))
        for world, strategy in _unique((r["world"], r["strategy"]) for r in group):
            runs = [r for r in group if r["world"] == world and r["strategy"] == strategy]
            if world not in truths:
                truths[world] = _truth_image(world)
            sheet = trajectory_sheet(runs, batch_dir, f"{strategy} in {world}, {label}",
                                     truths[world])
            name = f"trajectories_{Path(world).stem}_{tag}_{strategy}.png"
            written.append(save_figure(sheet, fig_dir / name))
    return written
