"""Each strategy's exploration time as a multiple of the scenario's bound (``x bound``).

For every world, start and team size of a batch, the bound (:mod:`mrexplore.sim.bound`) of the
scenario of one of its runs (its ``metrics.json``) is loaded from the batch's cache folder
(:mod:`mrexplore.experiments.bound`), or computed and cached there when asked (``mrexplore report
--bound``: tens of seconds per cell, once); the table divides the mean exploration time of each
strategy by it. Only runs that reached the stop threshold have an exploration time, so ``n`` counts
those; a cell whose runs are all incomplete shows no multiple.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mrexplore.analysis.records import _unique
from mrexplore.errors import InputError
from mrexplore.experiments.bound import scenario_bound
from mrexplore.experiments.settings import scenario_from_dict
from mrexplore.io.records import as_number, read_metrics

CELL = ("world", "start", "robots")


def _scenario_of(records: Sequence[dict], batch_dir: Path):
    """The scenario of the first run of ``records`` whose metrics.json holds one, or None."""
    for record in records:
        metrics = read_metrics(batch_dir / str(record.get("folder", "")))
        if metrics and isinstance(metrics.get("scenario"), dict):
            return scenario_from_dict(metrics["scenario"])
    return None


def bound_rows(records: Sequence[dict[str, Any]], batch_dir: str | Path,
               cache_dir: str | Path, compute: bool = False) -> list[dict[str, Any]]:
    """One row per world, start, team size and strategy: mean exploration time, the bound, the
    estimate and the multiples ``x_bound`` (time / lower bound) and ``x_estimate``.

    Args:
        records: the batch's records (:func:`mrexplore.analysis.records.load_batch`).
        batch_dir: the batch folder (its run folders hold the scenarios).
        cache_dir: where bounds are cached.
        compute: compute the bounds that are not in the cache (else such cells show none).
    """
    batch_dir = Path(batch_dir)
    rows = []
    for cell in _unique(tuple(r.get(k) for k in CELL) for r in records):
        mine = [r for r in records if tuple(r.get(k) for k in CELL) == cell]
        try:
            scenario = _scenario_of(mine, batch_dir)
            found = (scenario_bound(scenario, cache_dir=cache_dir, compute=compute)[0]
                     if scenario else None)
        except InputError:
            found = None  # a map that moved since the batch ran: the cell shows no bound
        for strategy in _unique(r["strategy"] for r in mine):
            values = (as_number(r.get("exploration_time_s")) for r in mine
                      if r["strategy"] == strategy)
            times = [t for t in values if t is not None]
            mean = sum(times) / len(times) if times else None
            row = dict(zip(CELL, cell, strict=True), strategy=strategy, n=len(times),
                       exploration_time_s=mean,
                       lower_bound_s=found.lower_bound_s if found else None,
                       estimate_s=found.estimate_s if found else None)
            row["x_bound"] = (mean / found.lower_bound_s if mean is not None and found
                              and found.lower_bound_s > 0 else None)
            row["x_estimate"] = (mean / found.estimate_s if mean is not None and found
                                 and found.estimate_s > 0 else None)
            rows.append(row)
    return rows


def _number(value: float | None, spec: str) -> str:
    return "n/a" if value is None else format(value, spec)


def bound_markdown(rows: Sequence[dict[str, Any]]) -> list[str]:
    """The report's section: the table, and how to fill the cells that have no bound yet."""
    lines = ["## Exploration time as a multiple of the bound (bound.csv)", "",
             "x bound = mean exploration time / lower bound (no strategy can go below 1 in this "
             "simulator); x estimate = mean exploration time / the cover-and-tour estimate (a "
             "feasible plan of omnidirectional robots that know the map and sense only at their "
             "viewpoints; not a bound: a run can beat it, x estimate < 1). docs/bound.md "
             "says how both are computed.", ""]
    if not rows:
        return lines + ["No runs."]
    body = [[r["world"], r["start"], r["robots"], r["strategy"], r["n"],
             _number(r["exploration_time_s"], ".1f"), _number(r["lower_bound_s"], ".1f"),
             _number(r["estimate_s"], ".1f"), _number(r["x_bound"], ".2f"),
             _number(r["x_estimate"], ".2f")] for r in rows]
    header = ["world", "start", "robots", "strategy", "n", "time [s]", "bound [s]",
              "estimate [s]", "x bound", "x estimate"]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(x) for x in row) + " |" for row in body]
    if any(r["lower_bound_s"] == 0.0 for r in rows):
        lines += ["", "A bound of 0: in the model the starts already see the fraction (all around, at "
                  "once), so no multiple is shown."]
    if any(r["lower_bound_s"] is None for r in rows):
        lines += ["", "n/a bound: not computed yet for that cell (`mrexplore report --bound` "
                  "computes and caches it, tens of seconds per world, start and team)."]
    return lines
