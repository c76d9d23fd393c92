"""Metrics against a parameter axis: ``mrexplore report --by lidar.beams``.

For one axis (any parameter axis of the batch, or ``robots``), every metric's mean and 95 %
t-interval (:func:`~mrexplore.analysis.stats.mean_ci`, the summary's) per axis value, world and
strategy, with start, team size and the other axes held fixed: a table (``by_<axis>.csv``) and a
figure per fixed group (``by_<axis>_<start>_n<robots>[_<axis>-<value>...].png``: one panel per
metric and world, one line per strategy, the interval as error bars, clipped to the metric's
range like report.md). Runs that ended in an error are left out.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from mrexplore.analysis.plots import _colour, _figure, save_figure
from mrexplore.analysis.records import _groups, _measured, _unique
from mrexplore.analysis.stats import _values, bounds_of, mean_ci, metric_columns
from mrexplore.errors import InputError
from mrexplore.evaluation.record import BY_KEY, TABLE1
from mrexplore.experiments.axes import axis_label
from mrexplore.io.records import as_number, write_table_csv
from mrexplore.params import did_you_mean

__all__ = ["DEFAULT_METRICS", "axis_figure", "by_rows", "check_by", "draw_by"]

# the figure's default panels: how far runs got, and the thesis' Table 1 metrics
DEFAULT_METRICS: tuple[str, ...] = ("completeness", *(column for column, _ in TABLE1))
BUILTIN_BY = ("robots",)


def check_by(by: Sequence[str], axes: Sequence[str], metrics: Sequence[str],
             records: Sequence[dict]) -> None:
    """Refuse a ``--by`` that is no axis of the batch and a ``--metric`` that is no metric column.

    Raises:
        InputError: one line naming the key and what the batch has.
    """
    known = [*axes, *BUILTIN_BY]
    for key in by:
        if key not in known:
            raise InputError(f"--by '{key}' is not an axis of this batch (axes: "
                             f"{', '.join(known)}){did_you_mean(key, known)}")
    columns = metric_columns(_measured(records), axes)
    for column in metrics:
        if column not in columns:
            raise InputError(f"--metric '{column}' is not a metric column of this batch"
                             f"{did_you_mean(column, columns)}")


def _fixed(by: str, axes: Sequence[str]) -> tuple[str, ...]:
    return tuple(key for key in ("start", "robots", *axes) if key != by)


def by_rows(records: Sequence[dict], by: str, axes: Sequence[str], metrics: Sequence[str],
            level: float = 0.95) -> list[dict[str, Any]]:
    """n, mean, std and t-interval of each metric per fixed group, world, strategy and ``by``
    value (rows in order of first appearance; ``by`` values sorted where they are numbers)."""
    fixed = _fixed(by, axes)
    keys = (*fixed, "world", "strategy", by)
    rows = []
    for values, group in _groups(_measured(records), keys).items():
        for column in metrics:
            rows.append({**dict(zip(keys, values, strict=True)), "metric": column,
                         **mean_ci(_values(group, column), level)})
    return rows


def _positions(values: list[Any]) -> tuple[list[float], list[str], bool]:
    """x positions of axis values: the numbers themselves, or 0, 1, ... for other values."""
    numbers = [as_number(v) for v in values]
    if all(n is not None for n in numbers):
        return [float(n) for n in numbers if n is not None], [axis_label(v) for v in values], True
    return [float(i) for i in range(len(values))], [str(v) for v in values], False


def _sorted_values(rows: Sequence[dict], by: str) -> list[Any]:
    values = _unique(r[by] for r in rows)
    if all(as_number(v) is not None for v in values):
        values.sort(key=lambda v: float(v))
    return values


def _label(column: str) -> str:
    metric = BY_KEY.get(column) or BY_KEY.get(column.removesuffix("_merged"))
    return metric.short if metric is not None and metric.short else column


def _error_bars(row: dict[str, Any]) -> tuple[float, float]:
    """The interval below and above the mean, clipped to the metric's range (0 when missing)."""
    if row["n"] < 2 or not math.isfinite(row["ci_low"]):
        return 0.0, 0.0
    low, high = bounds_of(row["metric"])
    ci_low = max(row["ci_low"], low) if low is not None else row["ci_low"]
    ci_high = min(row["ci_high"], high) if high is not None else row["ci_high"]
    return row["mean"] - ci_low, ci_high - row["mean"]


def axis_figure(rows: Sequence[dict], by: str, metrics: Sequence[str], title: str = "") -> Figure:
    """One panel per metric (rows) and world (columns): mean against the ``by`` value, one line
    per strategy, the 95 % t-interval as error bars (none where n < 2).

    Args:
        rows: :func:`by_rows` of one fixed group (start, team size, other axes).
        by: the axis column.
        metrics: metric columns, one panel row each.
    """
    worlds = _unique(r["world"] for r in rows)
    strategies = _unique(r["strategy"] for r in rows)
    values = _sorted_values(rows, by)
    x, ticks, numeric = _positions(values)
    span = (max(x) - min(x)) if len(x) > 1 else 1.0
    figure = _figure(max(5.0, 1.2 + 3.0 * len(worlds)), 1.2 + 2.2 * len(metrics))
    axes = figure.subplots(len(metrics), len(worlds), squeeze=False)
    cell = {(r["metric"], r["world"], r["strategy"], r[by]): r for r in rows}
    for i, column in enumerate(metrics):
        for j, world in enumerate(worlds):
            ax = axes[i][j]
            for k, strategy in enumerate(strategies):
                # strategies side by side, so that their error bars do not hide each other
                shift = (k - (len(strategies) - 1) / 2) * 0.015 * span * (1 if numeric else 8)
                found = [(pos + shift, cell[key]) for pos, value in zip(x, values, strict=True)
                         if (key := (column, world, strategy, value)) in cell
                         and cell[key]["n"] > 0]
                if not found:
                    continue
                bars = [_error_bars(row) for _, row in found]
                ax.errorbar([pos for pos, _ in found], [row["mean"] for _, row in found],
                            yerr=[[b[0] for b in bars], [b[1] for b in bars]], marker="o",
                            markersize=4, capsize=3, linewidth=1.2,
                            color=_colour(strategies, strategy), label=strategy)
            ax.set_xticks(x, ticks, fontsize=8)
            ax.tick_params(axis="y", labelsize=8)
            ax.ticklabel_format(axis="y", useOffset=False)
            if i == 0:
                ax.set_title(world, fontsize=10)
            if j == 0:
                ax.set_ylabel(_label(column), fontsize=8)
            if i == len(metrics) - 1:
                ax.set_xlabel(by, fontsize=8)
    handles, labels = axes[0][0].get_legend_handles_labels()
    if title:
        figure.suptitle(f"{title}\nmean and 95 % t-interval", fontsize=10)
    if handles:
        figure.legend(handles, labels, loc="outside lower center", ncols=min(len(handles), 4),
                      fontsize=8)
    return figure


def _tag(keys: Sequence[str], values: Sequence[Any]) -> str:
    """``near_n3_lidar.beams-180`` for a fixed group's values."""
    parts = []
    for key, value in zip(keys, values, strict=True):
        if key == "start":
            parts.append(axis_label(value))
        elif key == "robots":
            parts.append(f"n{value}")
        else:
            parts.append(f"{key}-{axis_label(value)}")
    return "_".join(parts)


def draw_by(records: Sequence[dict], out_dir: str | Path, by: Sequence[str], axes: Sequence[str],
            metrics: Sequence[str] = ()) -> tuple[dict[str, Path], list[Path]]:
    """``by_<axis>.csv`` and one figure per fixed group for every axis of ``by``.

    Args:
        records: the batch's records.
        out_dir: the report folder (figures go to its ``figures/``).
        by: the axis columns to draw against (checked by :func:`check_by`).
        axes: every parameter axis of the batch.
        metrics: metric columns; default :data:`DEFAULT_METRICS` that the batch has.

    Returns:
        ``{axis: table path}`` and the figures written.
    """
    out_dir = Path(out_dir)
    present = metric_columns(_measured(records), axes)
    chosen = list(metrics) or [c for c in DEFAULT_METRICS if c in present]
    tables: dict[str, Path] = {}
    figures: list[Path] = []
    if not chosen:  # only error runs: nothing to draw
        return tables, figures
    for key in by:
        rows = by_rows(records, key, axes, chosen)
        tables[key] = out_dir / f"by_{key}.csv"
        write_table_csv(rows, tables[key])
        fixed = _fixed(key, axes)
        for values, group in _groups(rows, fixed).items():
            tag = _tag(fixed, values)
            held = ", ".join(f"{k} {v}" for k, v in zip(fixed, values, strict=True))
            title = f"metrics against {key} ({held})"
            figure = axis_figure(group, key, chosen, title)
            figures.append(save_figure(figure, out_dir / "figures" / f"by_{key}_{tag}.png"))
    return tables, figures
