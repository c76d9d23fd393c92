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

Nothing is dropped silently: every run of the plan (``experiment.yaml``) whose folder holds no
readable ``metrics.json`` is listed under "Runs left out" as *missing* (no file) or *corrupt*
(not JSON, or no ``stop_reason``), and counted. A statistic that cannot be computed is shown as
``n/a (n < 2)`` or ``n/a (no variance)``, never as a number; a t-interval that leaves the range of
its quantity (:attr:`mrexplore.evaluation.record.Metric.bounds`: times cannot be negative, shares
cannot exceed 1) is clipped to it in ``report.md`` and marked, and kept unclipped in
``summary.csv`` with ``ci_clipped`` true.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from mrexplore.analysis.axes import check_by, draw_by
from mrexplore.analysis.bound import bound_markdown, bound_rows
from mrexplore.analysis.markdown import markdown
from mrexplore.analysis.plots import draw_all
from mrexplore.analysis.records import (
    BatchRecords,
    LeftOut,
    _measured,
    _unique,
    choose_baseline,
    count_left_out,
    load_batch,
    load_records,
    run_folder_problem,
)
from mrexplore.analysis.stats import bounds_of, compare, incomplete_runs, mean_ci, summary
from mrexplore.errors import InputError
from mrexplore.evaluation.record import thesis_overlaps_line, thesis_stats_line
from mrexplore.io.atomic import atomic_write_text
from mrexplore.io.records import write_table_csv

__all__ = [
    "BatchRecords",
    "LeftOut",
    "ReportFiles",
    "bounds_of",
    "choose_baseline",
    "compare",
    "incomplete_runs",
    "load_batch",
    "load_records",
    "mean_ci",
    "overlaps_lines",
    "run_folder_problem",
    "stats_lines",
    "summary",
    "write_report",
]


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


BOUNDS_DIR = "bounds"  # the batch's cache of exploration bounds (mrexplore.experiments.bound)


@dataclass(frozen=True)
class ReportFiles:
    """Where a report went, and the counts a CLI prints.

    Attributes:
        runs: reported runs plus runs left out (the plan's size when nothing else is known).
        incomplete: reported runs that did not end ``explored`` (errors included).
        left_out: runs of the plan without a usable metrics.json (:class:`LeftOut`).
        damaged: runs reported from their results.csv row whose metrics.json is unusable now.
    """

    out_dir: Path
    report: Path
    runs: int
    incomplete: int
    baseline: str
    figures: tuple[Path, ...]
    left_out: tuple[LeftOut, ...] = ()
    damaged: tuple[LeftOut, ...] = ()

    @property
    def corrupt(self) -> int:
        return count_left_out(self.left_out, "corrupt")

    @property
    def missing(self) -> int:
        return count_left_out(self.left_out, "missing")


def write_report(batch_dir: str | Path, out_dir: str | Path | None = None,
                 baseline: str | None = None, *, figures: bool = True,
                 by: Sequence[str] | None = None, metrics: Sequence[str] = (),
                 bound: bool = False) -> ReportFiles:
    """Write report.md, table1/table2/summary.csv, stats.txt, overlaps.txt and figures.

    A batch with parameter axes has them as columns of every table, which compare strategies
    within one value of each axis; ``by`` adds ``by_<axis>.csv`` and figures of metrics against
    an axis (:mod:`mrexplore.analysis.axes`).

    Args:
        batch_dir: a folder written by :func:`mrexplore.experiments.run_batch`.
        out_dir: where to write (default ``<batch_dir>/report``).
        baseline: the strategy the others are compared with (:func:`choose_baseline`).
        figures: also draw the box plots, trajectory sheets, completeness curves and axis figures.
        by: axes to draw metrics against (the batch's axes or ``robots``); default every
            parameter axis of the batch.
        metrics: the metric columns of those figures (default
            :data:`~mrexplore.analysis.axes.DEFAULT_METRICS`).
        bound: compute the exploration bounds missing from ``<batch_dir>/bounds`` (else the
            ``x bound`` table shows only those cached there).

    Raises:
        InputError: not a batch folder, no finished runs, an unknown baseline, ``by`` or metric.
    """
    batch_dir = Path(batch_dir)
    out_dir = Path(out_dir) if out_dir is not None else batch_dir / "report"
    batch = load_batch(batch_dir)
    records = batch.records
    if not records:
        lost = (f" ({count_left_out(batch.left_out, 'corrupt')} corrupt, "
                f"{count_left_out(batch.left_out, 'missing')} missing)" if batch.left_out else "")
        raise InputError(f"{batch_dir} holds no finished runs yet{lost}")
    baseline = choose_baseline(_unique(r["strategy"] for r in records), baseline)
    axes = batch.axes
    by = tuple(axes) if by is None else tuple(by)
    check_by(by, axes, metrics, records)
    table1 = compare(records, baseline, axes=axes)
    table2 = incomplete_runs(records, batch.left_out, axes)
    stats_rows = summary(records, axes=axes)
    bounds = bound_rows(records, batch_dir, batch_dir / BOUNDS_DIR, compute=bound)
    write_table_csv(bounds, out_dir / "bound.csv")
    write_table_csv(table1, out_dir / "table1.csv")
    write_table_csv(table2, out_dir / "table2.csv")
    write_table_csv(stats_rows, out_dir / "summary.csv")
    atomic_write_text(out_dir / "stats.txt", "".join(f"{x}\n" for x in stats_lines(records)))
    atomic_write_text(out_dir / "overlaps.txt", "".join(f"{x}\n" for x in overlaps_lines(records)))
    drawn: list[Path] = []
    by_tables: dict[str, Path] = {}
    if figures:
        drawn = draw_all(records, batch_dir, out_dir / "figures", baseline, axes)
        by_tables, by_figures = draw_by(records, out_dir, by, axes, metrics)
        drawn += by_figures
    report = out_dir / "report.md"
    text = markdown(batch, baseline, table1, table2, stats_rows, drawn, out_dir, by_tables)
    atomic_write_text(report, text + "\n".join(["", *bound_markdown(bounds), ""]))
    incomplete = sum(r.get("complete") is not True for r in records)
    return ReportFiles(out_dir, report, len(records) + len(batch.left_out), incomplete,
                       baseline, tuple(drawn), batch.left_out, batch.damaged)
