"""``mrexplore report``: the thesis' tables, statistics and figures of a batch folder."""

from __future__ import annotations

from pathlib import Path

import click

from mrexplore.cli.common import fail
from mrexplore.errors import InputError

SHOWN_LEFT_OUT = 5  # a half-run batch can miss hundreds of runs: the report lists them all


@click.command("report")
@click.argument("batch_dir", type=click.Path(path_type=Path))
@click.option("--baseline", help="Strategy the others are compared with "
              "[default: rrt if present, else the first].")
@click.option("--out", type=click.Path(path_type=Path),
              help="Report folder [default: BATCH_DIR/report].")
@click.option("--by", multiple=True, help="A parameter axis of the batch (lidar.beams) or robots: "
              "metrics against it, mean and 95 % CI per strategy [default: every axis]; repeatable.")
@click.option("--metric", "metrics", multiple=True,
              help="A results.csv metric column of the --by figures [default: completeness and "
              "the Table 1 metrics]; repeatable.")
@click.option("--bound", "bound", is_flag=True, help="Compute the exploration bound of each "
              "world, start and team not yet cached in BATCH_DIR/bounds (tens of seconds each, once).")
def report(batch_dir: Path, baseline: str | None, out: Path | None, by: tuple[str, ...] = (),
           metrics: tuple[str, ...] = (), bound: bool = False) -> None:
    """Tables (thesis Table 1 and 2, statistics, x bound), stats.txt/overlaps.txt and figures of a batch."""
    from mrexplore.analysis.report import write_report

    try:
        files = write_report(batch_dir, out, baseline, by=by or None, metrics=metrics, bound=bound)
    except InputError as exc:
        raise fail(str(exc)) from None
    click.echo(f"{files.runs} runs ({files.incomplete} incomplete, {files.corrupt} corrupt, "
               f"{files.missing} missing), baseline {files.baseline}: {files.report} and "
               f"{len(files.figures)} figures")
    for run in files.left_out[:SHOWN_LEFT_OUT]:
        click.echo(f"  left out: {run.folder} ({run.reason}: {run.detail})")
    if len(files.left_out) > SHOWN_LEFT_OUT:
        click.echo(f"  ... and {len(files.left_out) - SHOWN_LEFT_OUT} more (report.md, "
                   "'Runs left out')")
    if files.damaged:
        click.echo(f"  note: {len(files.damaged)} reported runs have an unusable metrics.json now; "
                   "their results.csv rows are used (report.md, 'Runs left out')")
