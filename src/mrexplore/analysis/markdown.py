"""report.md: the tables of a batch rendered as markdown, with every omission explained."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from mrexplore.analysis.records import (
    PLAN_FILE,
    RESULTS_FILE,
    BatchRecords,
    _groups,
    _unique,
    count_left_out,
)
from mrexplore.analysis.stats import bounds_of
from mrexplore.evaluation.record import IN_REPORT, TABLE1
from mrexplore.io.records import (
    METRICS_FILE,
)


def _shown(value: float, note: str, spec: str) -> str:
    """``value`` formatted, or ``n/a (note)`` where it could not be computed."""
    if note:
        return f"n/a ({note})"
    return format(value, spec) if math.isfinite(value) else "n/a"


def _md_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def _axes_text(axes: Sequence[str], values: Sequence[Any]) -> str:
    """``, lidar.beams 180, robot.acc_lin 0.2`` for a group's axis values (empty without axes)."""
    return "".join(f", {key} {value}" for key, value in zip(axes, values, strict=True))


def _table1_md(rows: list[dict], axes: Sequence[str] = ()) -> list[str]:
    """Thesis layout: one table per start, team size, axis values and strategy; metrics x worlds."""
    out: list[str] = []
    labels = {column: m.label for column, m in TABLE1}
    for (start, robots, *values, strategy), group in _groups(
            rows, ("start", "robots", *axes, "strategy")).items():
        worlds = _unique(r["world"] for r in group)
        cell = {(r["metric"], r["world"]): r for r in group}
        out += ["", f"**{strategy} vs {group[0]['baseline']}**, start {start}, {robots} robots"
                f"{_axes_text(axes, values)} "
                f"(n = runs per strategy / baseline; pairs = runs of equal seed)", ""]
        header = ["metric", *(f"{w} % diff" for w in worlds), *(f"{w} p Welch" for w in worlds),
                  *(f"{w} p paired" for w in worlds)]
        body = []
        for metric in _unique(r["metric"] for r in group):
            found = [cell.get((metric, w)) for w in worlds]
            body.append([labels.get(metric, metric),
                         *(_shown(c["pct_diff"], c["pct_note"], "+.1f") if c else ""
                           for c in found),
                         *(f"{_shown(c['p_welch'], c['p_welch_note'], '.2g')}; "
                           f"n {c['n']}/{c['n_baseline']}" if c else "" for c in found),
                         *(f"{_shown(c['p_paired'], c['p_paired_note'], '.2g')}; "
                           f"pairs {c['n_pairs']}" if c else "" for c in found)])
        out += _md_table(header, body)
    return out


def _table2_md(rows: list[dict], axes: Sequence[str] = ()) -> list[str]:
    """Thesis layout: strategies x worlds, one table per start, team size and axis values."""
    out: list[str] = []
    for (start, robots, *values), group in _groups(rows, ("start", "robots", *axes)).items():
        worlds = _unique(r["world"] for r in group)
        cell = {(r["strategy"], r["world"]): r for r in group}
        body = []
        for strategy in _unique(r["strategy"] for r in group):
            found = [cell.get((strategy, w)) for w in worlds]
            body.append([strategy, *("" if c is None else _table2_cell(c) for c in found)])
        out += ["", f"start {start}, {robots} robots{_axes_text(axes, values)}", ""]
        out += _md_table(["strategy", *worlds], body)
    return out


def _table2_cell(row: dict[str, Any]) -> str:
    extra = [f"{row['errors']} errors"] if row["errors"] else []
    extra += [f"{row['left_out']} left out"] if row.get("left_out") else []
    return f"{row['incomplete']} / {row['runs']}" + (f" ({', '.join(extra)})" if extra else "")


def _bound_text(value: float, bound: float | None, below: bool) -> tuple[str, bool]:
    """An interval end clipped to ``bound`` (marked ``*``) where it passes it."""
    if bound is not None and (value < bound if below else value > bound):
        return f"{bound:g}*", True
    return f"{value:.4g}", False


def _ci_text(row: dict[str, Any]) -> tuple[str, set[str]]:
    """The interval cell of a summary row and the bounds it was clipped at ("low", "high")."""
    if row["note"]:
        return f"n/a ({row['note']})", set()
    low, high = bounds_of(row["metric"])
    low_text, low_clipped = _bound_text(row["ci_low"], low, below=True)
    high_text, high_clipped = _bound_text(row["ci_high"], high, below=False)
    clipped = {side for side, hit in (("low", low_clipped), ("high", high_clipped)) if hit}
    return f"[{low_text}, {high_text}]", clipped


def _summary_md(stats_rows: list[dict], axes: Sequence[str] = ()) -> list[str]:
    shown = [r for r in stats_rows if r["metric"] in IN_REPORT]
    body, clipped = [], set()
    for r in shown:
        ci, sides = _ci_text(r)
        clipped |= sides
        std = f"n/a ({r['note']})" if r["n"] < 2 else f"{r['std']:.3g}"
        body.append([r["world"], r["start"], r["robots"], *(r.get(key) for key in axes),
                     r["strategy"], r["metric"], r["n"],
                     _shown(r["mean"], "no values" if r["n"] == 0 else "", ".4g"), std, ci])
    lines = _md_table(["world", "start", "robots", *axes, "strategy", "metric", "n", "mean",
                       "std", "95 % CI"], body)
    why = ("the t-interval is symmetric and reached past the bound because n is small "
           "(unclipped bounds in summary.csv, where ci_clipped is true)")
    if "low" in clipped:
        lines += ["", f"\\* interval clipped at 0: the quantity cannot be negative; {why}."]
    if "high" in clipped:
        lines += ["", f"\\* interval clipped at 1: a share cannot exceed 1; {why}."]
    return lines


def _left_out_md(batch: BatchRecords) -> list[str]:
    lines = ["", "## Runs left out", ""]
    if batch.planned is None:
        return lines + [f"No {PLAN_FILE}: only the runs listed in {RESULTS_FILE} are known."]
    if not batch.left_out and not batch.damaged:
        lines.append(f"None: every run of the plan has a readable {METRICS_FILE}.")
    elif not batch.left_out:
        lines.append("None: every run of the plan has a record (see below).")
    else:
        corrupt = count_left_out(batch.left_out, "corrupt")
        missing = count_left_out(batch.left_out, "missing")
        lines += [f"{len(batch.left_out)} of {batch.planned} runs of the plan have no usable "
                  f"{METRICS_FILE} ({corrupt} corrupt, {missing} missing) and are in no table "
                  "or figure. A run is missing when it has not run yet or the batch was "
                  "interrupted, corrupt when its file was cut off or edited; `mrexplore batch` "
                  "with the same options runs both again.", ""]
        lines += _md_table(["run folder", "strategy", "world", "run", "reason"],
                           [[f"`{x.folder}`", x.grid["strategy"], x.grid["world"], x.grid["run"],
                             f"{x.reason}: {x.detail}"] for x in batch.left_out])
    if batch.damaged:
        lines += ["", f"{len(batch.damaged)} runs are in the tables from their {RESULTS_FILE} "
                  f"row although their {METRICS_FILE} is now unusable (a later batch over this "
                  "folder would run them again): "
                  + "; ".join(f"`{x.folder}` ({x.reason}: {x.detail})" for x in batch.damaged)
                  + "."]
    return lines


def _by_md(by_tables: dict[str, Path], out_dir: Path) -> list[str]:
    """The section on metrics against parameter axes (``--by``), if any were drawn."""
    if not by_tables:
        return []
    lines = ["", "## Metrics against parameter axes", "",
             "Mean and 95 % t-interval (the summary's) of each metric per axis value and strategy, "
             "the other axes, start and team size held fixed; figures `by_*.png` below."]
    lines += [f"- `{key}`: {path.relative_to(out_dir).as_posix()}" for key, path in by_tables.items()]
    return lines


def markdown(batch: BatchRecords, baseline: str, table1: list[dict], table2: list[dict],
              stats_rows: list[dict], figures: Sequence[Path], out_dir: Path,
              by_tables: dict[str, Path] | None = None) -> str:
    records = batch.records
    strategies = _unique(r["strategy"] for r in records)
    incomplete = sum(r.get("complete") is not True for r in records)
    corrupt = count_left_out(batch.left_out, "corrupt")
    missing = count_left_out(batch.left_out, "missing")
    counts = (f"{len(records) + len(batch.left_out)} runs ({incomplete} incomplete, "
              f"{corrupt} corrupt, {missing} missing: see Runs left out)")
    lines = ["# Batch report", "",
             f"{counts}; strategies {', '.join(strategies)}; baseline **{baseline}**. "
             "% diff = (strategy - baseline) / baseline x 100 of the means; p Welch: "
             "`scipy.stats.ttest_ind(equal_var=False)`; p paired: `ttest_rel` over runs of equal "
             "seed (Wilcoxon in table1.csv); n/a (n < 2): a sample has fewer than 2 values; "
             "n/a (no variance): both samples (paired: the differences) are constant, so t is "
             "undefined; n/a (no values): no run has the value (an exploration time exists only for "
             "runs that reached the stop threshold). Runs that ended in an error are left out. Within "
             "a world and team size the seed's variants are constant multiples of ours (explored "
             "ratio = area / the world's Free+Occupied area; mean distance = team distance / "
             "robots), so their % differences and p-values agree; their absolute values are the "
             "ones to hold against the thesis (Fig. 13)."]
    lines += _left_out_md(batch)
    lines += ["", "## Table 1: difference against the baseline (table1.csv)"]
    lines += _table1_md(table1, batch.axes) if table1 else ["", "Needs at least two strategies."]
    lines += ["", "## Table 2: incomplete runs / runs (table2.csv)"]
    lines += _table2_md(table2, batch.axes)
    lines += ["", "## Mean, std and 95 % t-interval (all metrics: summary.csv)", ""]
    lines += _summary_md(stats_rows, batch.axes)
    lines += _by_md(by_tables or {}, out_dir)
    lines += ["", "## Figures", ""]
    lines += [f"![{path.stem}]({path.relative_to(out_dir).as_posix()})" for path in figures]
    lines += ["", "The seed's per-run lines: stats.txt, overlaps.txt (thesis Appendix G).", ""]
    return "\n".join(lines)
