"""Statistics of a batch: Table 1 comparisons, Table 2 counts, mean / std / t-intervals, with
the reason wherever a statistic cannot be computed.

A batch with parameter axes (``lidar.beams``, ...) is grouped by them too (``axes``): strategies
are compared, and runs paired by seed, only within one value of every axis."""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
from scipy import stats

from mrexplore.analysis.records import LeftOut, _groups, _measured, _unique
from mrexplore.evaluation.record import BY_KEY, METRICS, TABLE1, Metric
from mrexplore.io.records import (
    GRID_COLUMNS,
    as_number,
)

TABLE1_COLUMNS: tuple[str, ...] = tuple(column for column, _ in TABLE1)
GROUP = ("world", "start", "robots")
# Columns that label a run rather than measure it.
_NOT_METRICS = {*GRID_COLUMNS, "complete"}
# Why a statistic is not shown (the markdown prints "n/a (<reason>)")
FEW = "n < 2"
FLAT = "no variance"


def _quiet(test: Callable[[], Any]) -> float:
    """A p-value, NaN where scipy finds the test undefined."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # near-identical samples: scipy warns
        warnings.simplefilter("ignore", UserWarning)  # small-sample notes of wilcoxon
        try:
            return float(test().pvalue)
        except ValueError:  # wilcoxon with all differences zero
            return math.nan


def _flat(values: Sequence[float]) -> bool:
    """Whether every value is the same (exact: max == min, no rounding of a variance)."""
    return len(values) > 0 and max(values) == min(values)


def _why_not(sizes: Sequence[int], flat: bool) -> str:
    """Why a test cannot be computed: ``FEW`` if a sample is smaller than 2, ``FLAT`` if it has
    no variance (t would be 0/0 or +-inf: scipy answers NaN or p = 0), else ``""``."""
    if min(sizes) < 2:
        return FEW
    return FLAT if flat else ""


def mean_ci(values: Sequence[float], level: float = 0.95) -> dict[str, Any]:
    """n, mean, std (ddof 1), the two-sided t-interval of the mean, and why any is missing.

    ``note`` is ``"n < 2"`` (std and interval NaN), ``"no variance"`` (std 0, an interval of
    width 0 that claims a certainty the sample cannot give) or ``""``.

    >>> mean_ci([2.0, 2.0])["note"], mean_ci([2.0])["note"]
    ('no variance', 'n < 2')
    """
    data = np.asarray(values, dtype=float)
    n = data.size
    mean = float(data.mean()) if n else math.nan
    std = float(data.std(ddof=1)) if n > 1 else math.nan
    t = float(stats.t.ppf(0.5 + level / 2, n - 1)) if n > 1 else math.nan
    half = t * std / math.sqrt(n) if n > 1 else math.nan
    note = "no values" if n == 0 else FEW if n < 2 else FLAT if _flat(list(data)) else ""
    return {"n": n, "mean": mean, "std": std, "ci_low": mean - half, "ci_high": mean + half,
            "note": note}


def _values(records: Iterable[dict], key: str) -> list[float]:
    return [v for v in (as_number(r.get(key)) for r in records) if v is not None]


def _by_seed(records: Iterable[dict], key: str) -> dict[Any, float]:
    return {r.get("seed"): v for r in records if (v := as_number(r.get(key))) is not None}


def _pct_note(a: Sequence[float], b: Sequence[float], mean_b: float) -> str:
    if not a:
        return "no values"
    if not b:
        return "no baseline values"
    return "baseline mean 0" if mean_b == 0 else ""


def _comparison(runs: list[dict], base: list[dict], key: str) -> dict[str, Any]:
    a, b = _values(runs, key), _values(base, key)
    mean_a = float(np.mean(a)) if a else math.nan
    mean_b = float(np.mean(b)) if b else math.nan
    pct_note = _pct_note(a, b, mean_b)
    pct = math.nan if pct_note else (mean_a - mean_b) / mean_b * 100
    welch_note = _why_not([len(a), len(b)], _flat(a) and _flat(b))
    welch = math.nan if welch_note else _quiet(lambda: stats.ttest_ind(a, b, equal_var=False))
    seeds_a, seeds_b = _by_seed(runs, key), _by_seed(base, key)
    shared = [s for s in seeds_a if s in seeds_b]
    pa, pb = [seeds_a[s] for s in shared], [seeds_b[s] for s in shared]
    differences = [x - y for x, y in zip(pa, pb, strict=True)]
    paired_note = _why_not([len(shared)], _flat(differences))
    paired = math.nan if paired_note else _quiet(lambda: stats.ttest_rel(pa, pb))
    # Wilcoxon ranks the non-zero differences: undefined when all are zero
    wilcoxon_note = FEW if len(shared) < 2 else FLAT if not any(differences) else ""
    wilcoxon = math.nan if wilcoxon_note else _quiet(lambda: stats.wilcoxon(pa, pb))
    return {"n": len(a), "n_baseline": len(b), "mean": mean_a, "mean_baseline": mean_b,
            "pct_diff": pct, "pct_note": pct_note, "p_welch": welch, "p_welch_note": welch_note,
            "n_pairs": len(shared), "p_paired": paired, "p_paired_note": paired_note,
            "p_wilcoxon": wilcoxon, "p_wilcoxon_note": wilcoxon_note}


def compare(records: Sequence[dict], baseline: str,
            metrics: Sequence[str] = TABLE1_COLUMNS, axes: Sequence[str] = ()) -> list[dict[str, Any]]:
    """Table 1: every strategy against ``baseline`` per world, start, team size and axis values.

    A p-value that cannot be computed is NaN with its reason in ``p_*_note``: ``"n < 2"`` (a
    sample, or the pairs, fewer than 2) or ``"no variance"`` (both samples, or the paired
    differences, constant: scipy would answer NaN, or p = 0 from t = +-inf).
    """
    rows = []
    measured = _measured(records)
    keys = (*GROUP, *axes)
    for values, group in _groups(measured, keys).items():
        by_strategy = _groups(group, ("strategy",))
        base = by_strategy.get((baseline,), [])
        for (strategy,), runs in by_strategy.items():
            if strategy == baseline:
                continue
            for column in metrics:
                rows.append({**dict(zip(keys, values, strict=True)), "strategy": strategy,
                             "baseline": baseline, "metric": column,
                             **_comparison(runs, base, column)})
    return rows


def incomplete_runs(records: Sequence[dict], left_out: Sequence[LeftOut] = (),
                    axes: Sequence[str] = ()) -> list[dict[str, Any]]:
    """Table 2: runs, incomplete runs (``complete`` false), errors and runs left out (no usable
    metrics.json, not counted in ``runs``) per strategy, world (start, team size, axis values)."""
    keys = ("strategy", "world", "start", "robots", *axes)
    groups = _groups(records, keys)
    lost = _groups([run.grid for run in left_out], keys)
    rows = []
    for key in _unique([*groups, *lost]):
        group = groups.get(key, [])
        rows.append({**dict(zip(keys, key, strict=True)), "runs": len(group),
                     "incomplete": sum(r.get("complete") is not True for r in group),
                     "errors": sum(r.get("stop_reason") == "error" for r in group),
                     "left_out": len(lost.get(key, []))})
    return rows


def metric_columns(records: Sequence[dict], axes: Sequence[str] = ()) -> list[str]:
    """The numeric metric columns, in table order (grid and ``axes`` columns are no metrics)."""
    labels = {*_NOT_METRICS, *axes}
    columns = _unique(k for r in records for k in r if k not in labels)
    return [c for c in columns if any(as_number(r.get(c)) is not None for r in records)]


def _metric_of(column: str) -> Metric | None:
    """The metric a results.csv column comes from (``r2_dist_m``: distance_m)."""
    if column in BY_KEY:
        return BY_KEY[column]
    for metric in METRICS:
        if metric.shape == "per_robot" and re.fullmatch(rf"r\d+_{re.escape(metric.column)}", column):
            return metric
        if metric.shape in ("per_threshold", "per_map") and column.startswith(f"{metric.key}_"):
            return metric
    return None


def bounds_of(column: str) -> tuple[float | None, float | None]:
    """The physical range of a results.csv column (:attr:`Metric.bounds`), ``(None, None)`` for
    a column that is not a known metric.

    >>> bounds_of("r2_dist_m"), bounds_of("map_overlap_merged"), bounds_of("foreign")
    ((0.0, None), (0.0, 1.0), (None, None))
    """
    metric = _metric_of(column)
    return metric.bounds if metric is not None else (None, None)


def _outside(row: dict[str, Any]) -> bool:
    """Whether the t-interval of a summary row leaves its metric's range."""
    low, high = bounds_of(row["metric"])
    return ((low is not None and row["ci_low"] < low)
            or (high is not None and row["ci_high"] > high))


def summary(records: Sequence[dict], level: float = 0.95,
            axes: Sequence[str] = ()) -> list[dict[str, Any]]:
    """n, mean, std and t-interval of every metric per world, start, team size, axis values and
    strategy.

    The interval is the plain t-interval (unclipped); ``ci_clipped`` says that it leaves the
    metric's range (:func:`bounds_of`) and ``report.md`` shows it clipped.
    """
    measured = _measured(records)
    columns = metric_columns(measured, axes)
    keys = (*GROUP, *axes, "strategy")
    rows = []
    for values, group in _groups(measured, keys).items():
        for column in columns:
            row = {**dict(zip(keys, values, strict=True)), "metric": column,
                   **mean_ci(_values(group, column), level)}
            row["ci_clipped"] = _outside(row)
            rows.append(row)
    return rows
