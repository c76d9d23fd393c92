"""The thesis' evaluation over a batch: Table 1, Table 2, summary statistics, stats/overlaps files.

All tables are lists of flat dicts computed by pure functions of the batch's records (rows of
``results.csv``); :func:`write_report` renders them as ``report.md`` with a CSV twin of each table,
plus the seed's ``stats.txt`` / ``overlaps.txt`` and the figures of :mod:`mrexplore.analysis.plots`.

* **Table 1** (thesis 5.2): for each world (and start, team size) and each strategy other than
  the baseline, the % difference of the means, ``(strategy - baseline) / baseline * 100``, of
  every metric of :data:`mrexplore.evaluation.record.TABLE1`, with Welch's t-test
  (``scipy.stats.ttest_ind``, ``equal_var=False``) and, because run ``r`` of every strategy
  shares its seed, a paired t-test (``ttest_rel``) and a Wilcoxon signed-rank test over the runs
  of equal seed.
* **Table 2**: incomplete runs (``complete`` false, errors included) per strategy and world.
* **Summary**: n, mean, standard deviation (ddof 1) and the 95 % t-interval
  ``mean +- t(0.975, n-1) * std / sqrt(n)`` of every numeric metric per world, start, team size
  and strategy.

Runs that ended in ``error`` have no metrics and are left out of Table 1 and the summary; a run
that stopped early (``time_limit``, ``stalled``) keeps its metrics, as in the thesis (time per area
then uses its end time). A missing value is left out of that metric's sample, so ``n`` may differ
between metrics.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from mrexplore.analysis.plots import draw_all
from mrexplore.errors import InputError
from mrexplore.evaluation.record import IN_REPORT, TABLE1, thesis_overlaps_line, thesis_stats_line
from mrexplore.experiments.batch import collect_records
from mrexplore.experiments.plan import load_plan
from mrexplore.io.atomic import atomic_write_text
from mrexplore.io.records import GRID_COLUMNS, as_number, read_results_csv, write_table_csv
from mrexplore.params import did_you_mean

__all__ = [
    "ReportFiles",
    "choose_baseline",
    "compare",
    "incomplete_runs",
    "load_records",
    "mean_ci",
    "overlaps_lines",
    "stats_lines",
    "summary",
    "write_report",
]


TABLE1_COLUMNS: tuple[str, ...] = tuple(column for column, _ in TABLE1)
GROUP = ("world", "start", "robots")
# Columns that label a run rather than measure it.
_NOT_METRICS = {*GRID_COLUMNS, "complete"}



# --------------------------------------------------------------------------------------------------
# Records


def load_records(batch_dir: str | Path) -> list[dict[str, Any]]:
    """The records of a batch folder: its ``results.csv``, else rebuilt from its run folders."""
    batch_dir = Path(batch_dir)
    results = batch_dir / "results.csv"
    if results.is_file():
        return read_results_csv(results)
    plan_file = batch_dir / "experiment.yaml"
    if plan_file.is_file():
        return collect_records(batch_dir, load_plan(plan_file).expand())
    raise InputError(f"{batch_dir} is not a batch folder (no results.csv or experiment.yaml)")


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


# --------------------------------------------------------------------------------------------------
# Statistics


def _quiet(test: Callable[[], Any]) -> float:
    """A p-value, NaN where the test is undefined (too few or identical values)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # identical samples: scipy warns, gives NaN
        warnings.simplefilter("ignore", UserWarning)  # small-sample notes of wilcoxon
        try:
            return float(test().pvalue)
        except ValueError:  # wilcoxon with all differences zero
            return math.nan


def mean_ci(values: Sequence[float], level: float = 0.95) -> dict[str, float]:
    """n, mean, std (ddof 1) and the two-sided t-interval of the mean (NaN where undefined)."""
    data = np.asarray(values, dtype=float)
    n = data.size
    mean = float(data.mean()) if n else math.nan
    std = float(data.std(ddof=1)) if n > 1 else math.nan
    t = float(stats.t.ppf(0.5 + level / 2, n - 1)) if n > 1 else math.nan
    half = t * std / math.sqrt(n) if n > 1 else math.nan
    return {"n": n, "mean": mean, "std": std, "ci_low": mean - half, "ci_high": mean + half}


def _values(records: Iterable[dict], key: str) -> list[float]:
    return [v for v in (as_number(r.get(key)) for r in records) if v is not None]


def _by_seed(records: Iterable[dict], key: str) -> dict[Any, float]:
    return {r.get("seed"): v for r in records if (v := as_number(r.get(key))) is not None}


def _comparison(runs: list[dict], base: list[dict], key: str) -> dict[str, Any]:
    a, b = _values(runs, key), _values(base, key)
    mean_a = float(np.mean(a)) if a else math.nan
    mean_b = float(np.mean(b)) if b else math.nan
    pct = (mean_a - mean_b) / mean_b * 100 if b and mean_b != 0 else math.nan
    welch = (_quiet(lambda: stats.ttest_ind(a, b, equal_var=False))
             if len(a) > 1 and len(b) > 1 else math.nan)
    seeds_a, seeds_b = _by_seed(runs, key), _by_seed(base, key)
    shared = [s for s in seeds_a if s in seeds_b]
    pa, pb = [seeds_a[s] for s in shared], [seeds_b[s] for s in shared]
    paired = _quiet(lambda: stats.ttest_rel(pa, pb)) if len(shared) > 1 else math.nan
    wilcoxon = _quiet(lambda: stats.wilcoxon(pa, pb)) if len(shared) > 0 else math.nan
    return {"n": len(a), "n_baseline": len(b), "mean": mean_a, "mean_baseline": mean_b,
            "pct_diff": pct, "p_welch": welch, "n_pairs": len(shared), "p_paired": paired,
            "p_wilcoxon": wilcoxon}


def compare(records: Sequence[dict], baseline: str,
            metrics: Sequence[str] = TABLE1_COLUMNS) -> list[dict[str, Any]]:
    """Table 1: every strategy against ``baseline`` per world, start and team size."""
    rows = []
    measured = _measured(records)
    for (world, start, robots), group in _groups(measured, GROUP).items():
        by_strategy = _groups(group, ("strategy",))
        base = by_strategy.get((baseline,), [])
        for (strategy,), runs in by_strategy.items():
            if strategy == baseline:
                continue
            for column in metrics:
                rows.append({"world": world, "start": start, "robots": robots,
                             "strategy": strategy, "baseline": baseline, "metric": column,
                             **_comparison(runs, base, column)})
    return rows


def incomplete_runs(records: Sequence[dict]) -> list[dict[str, Any]]:
    """Table 2: runs, incomplete runs (``complete`` false) and errors per strategy and world."""
    rows = []
    for (strategy, world, start, robots), group in _groups(
            records, ("strategy", "world", "start", "robots")).items():
        rows.append({"strategy": strategy, "world": world, "start": start, "robots": robots,
                     "runs": len(group),
                     "incomplete": sum(r.get("complete") is not True for r in group),
                     "errors": sum(r.get("stop_reason") == "error" for r in group)})
    return rows


def metric_columns(records: Sequence[dict]) -> list[str]:
    """The numeric metric columns, in table order."""
    columns = _unique(k for r in records for k in r if k not in _NOT_METRICS)
    return [c for c in columns if any(as_number(r.get(c)) is not None for r in records)]


def summary(records: Sequence[dict], level: float = 0.95) -> list[dict[str, Any]]:
    """n, mean, std and t-interval of every metric per world, start, team size and strategy."""
    measured = _measured(records)
    columns = metric_columns(measured)
    rows = []
    for (world, start, robots, strategy), group in _groups(
            measured, (*GROUP, "strategy")).items():
        for column in columns:
            rows.append({"world": world, "start": start, "robots": robots, "strategy": strategy,
                         "metric": column, **mean_ci(_values(group, column), level)})
    return rows


# --------------------------------------------------------------------------------------------------
# The seed's text files (thesis Appendix G): tab separated, one line per run.


def stats_lines(records: Sequence[dict]) -> list[str]:
    """stats.txt of the batch: one :func:`~mrexplore.evaluation.record.thesis_stats_line` per
    measured run (the run column is the seed)."""
    return [thesis_stats_line(r) for r in _measured(records)]


def overlaps_lines(records: Sequence[dict]) -> list[str]:
    """overlaps.txt of the batch: one
    :func:`~mrexplore.evaluation.record.thesis_overlaps_line` per measured run."""
    return [thesis_overlaps_line(r) for r in _measured(records)]


# --------------------------------------------------------------------------------------------------
# Markdown


def _pct(value: float) -> str:
    return "n/a" if not math.isfinite(value) else f"{value:+.1f}"


def _p(value: float) -> str:
    return "n/a" if not math.isfinite(value) else f"{value:.2g}"


def _md_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def _table1_md(rows: list[dict]) -> list[str]:
    """Thesis layout: one table per start, team size and strategy; metrics x worlds."""
    out: list[str] = []
    labels = {column: m.label for column, m in TABLE1}
    for (start, robots, strategy), group in _groups(rows, ("start", "robots", "strategy")).items():
        worlds = _unique(r["world"] for r in group)
        cell = {(r["metric"], r["world"]): r for r in group}
        out += ["", f"**{strategy} vs {group[0]['baseline']}**, start {start}, {robots} robots "
                f"(n = runs per strategy)", ""]
        header = ["metric", *(f"{w} % diff" for w in worlds), *(f"{w} p Welch" for w in worlds),
                  *(f"{w} p paired" for w in worlds)]
        body = []
        for metric in _unique(r["metric"] for r in group):
            found = [cell.get((metric, w)) for w in worlds]
            body.append([labels.get(metric, metric),
                         *(_pct(c["pct_diff"]) if c else "" for c in found),
                         *(f"{_p(c['p_welch'])} (n {c['n']}/{c['n_baseline']})" if c else ""
                           for c in found),
                         *(f"{_p(c['p_paired'])} (n {c['n_pairs']})" if c else ""
                           for c in found)])
        out += _md_table(header, body)
    return out


def _table2_md(rows: list[dict]) -> list[str]:
    """Thesis layout: strategies x worlds, one table per start and team size."""
    out: list[str] = []
    for (start, robots), group in _groups(rows, ("start", "robots")).items():
        worlds = _unique(r["world"] for r in group)
        cell = {(r["strategy"], r["world"]): r for r in group}
        body = []
        for strategy in _unique(r["strategy"] for r in group):
            found = [cell.get((strategy, w)) for w in worlds]
            body.append([strategy, *(
                "" if c is None else f"{c['incomplete']} / {c['runs']}"
                + (f" ({c['errors']} errors)" if c["errors"] else "") for c in found)])
        out += ["", f"start {start}, {robots} robots", ""]
        out += _md_table(["strategy", *worlds], body)
    return out


def _markdown(records: list[dict], baseline: str, table1: list[dict], table2: list[dict],
              stats_rows: list[dict], figures: Sequence[Path], out_dir: Path) -> str:
    strategies = _unique(r["strategy"] for r in records)
    lines = ["# Batch report", "",
             f"{len(records)} runs; strategies {', '.join(strategies)}; baseline **{baseline}**. "
             "% diff = (strategy - baseline) / baseline x 100 of the means; p Welch: "
             "`scipy.stats.ttest_ind(equal_var=False)`; p paired: `ttest_rel` over runs of equal "
             "seed (Wilcoxon in table1.csv). Runs that ended in an error are left out. Within "
             "a world and team size the seed's variants are constant multiples of ours (explored "
             "ratio = area / the world's Free+Occupied area; mean distance = team distance / "
             "robots), so their % differences and p-values agree; their absolute values are the "
             "ones to hold against the thesis (Fig. 13).",
             "", "## Table 1: difference against the baseline (table1.csv)"]
    lines += _table1_md(table1) if table1 else ["", "Needs at least two strategies."]
    lines += ["", "## Table 2: incomplete runs / runs (table2.csv)"]
    lines += _table2_md(table2)
    lines += ["", "## Mean, std and 95 % t-interval (all metrics: summary.csv)", ""]
    shown = [r for r in stats_rows if r["metric"] in IN_REPORT]
    lines += _md_table(["world", "start", "robots", "strategy", "metric", "n", "mean", "std",
                        "95 % CI"],
                       [[r["world"], r["start"], r["robots"], r["strategy"], r["metric"], r["n"],
                         f"{r['mean']:.4g}", f"{r['std']:.3g}",
                         f"[{r['ci_low']:.4g}, {r['ci_high']:.4g}]"] for r in shown])
    lines += ["", "## Figures", ""]
    lines += [f"![{path.stem}]({path.relative_to(out_dir).as_posix()})" for path in figures]
    lines += ["", "The seed's per-run lines: stats.txt, overlaps.txt (thesis Appendix G).", ""]
    return "\n".join(lines)


@dataclass(frozen=True)
class ReportFiles:
    """Where a report went, and the counts a CLI prints."""

    out_dir: Path
    report: Path
    runs: int
    incomplete: int
    baseline: str
    figures: tuple[Path, ...]


def write_report(batch_dir: str | Path, out_dir: str | Path | None = None,
                 baseline: str | None = None, *, figures: bool = True) -> ReportFiles:
    """Write report.md, table1/table2/summary.csv, stats.txt, overlaps.txt and figures.

    Args:
        batch_dir: a folder written by :func:`mrexplore.experiments.run_batch`.
        out_dir: where to write (default ``<batch_dir>/report``).
        baseline: the strategy the others are compared with (:func:`choose_baseline`).
        figures: also draw the box plots, trajectory sheets and completeness curves.

    Raises:
        InputError: not a batch folder, no finished runs, or an unknown baseline.
    """
    batch_dir = Path(batch_dir)
    out_dir = Path(out_dir) if out_dir is not None else batch_dir / "report"
    records = load_records(batch_dir)
    if not records:
        raise InputError(f"{batch_dir} holds no finished runs yet")
    baseline = choose_baseline(_unique(r["strategy"] for r in records), baseline)
    table1 = compare(records, baseline)
    table2 = incomplete_runs(records)
    stats_rows = summary(records)
    write_table_csv(table1, out_dir / "table1.csv")
    write_table_csv(table2, out_dir / "table2.csv")
    write_table_csv(stats_rows, out_dir / "summary.csv")
    atomic_write_text(out_dir / "stats.txt", "".join(f"{x}\n" for x in stats_lines(records)))
    atomic_write_text(out_dir / "overlaps.txt", "".join(f"{x}\n" for x in overlaps_lines(records)))
    drawn: list[Path] = []
    if figures:
        drawn = draw_all(records, batch_dir, out_dir / "figures", baseline)
    report = out_dir / "report.md"
    atomic_write_text(report, _markdown(records, baseline, table1, table2, stats_rows, drawn,
                                        out_dir))
    return ReportFiles(out_dir, report, len(records), sum(r["incomplete"] for r in table2),
                       baseline, tuple(drawn))
