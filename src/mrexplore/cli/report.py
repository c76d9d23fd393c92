"""``mrexplore report``: the thesis' tables, statistics and figures of a batch folder."""

from __future__ import annotations

from pathlib import Path

import click

from mrexplore.cli.common import fail
from mrexplore.errors import InputError


@click.command("report")
@click.argument("batch_dir", type=click.Path(path_type=Path))
@click.option("--baseline", help="Strategy the others are compared with "
              "[default: rrt if present, else the first].")
@click.option("--out", type=click.Path(path_type=Path),
              help="Report folder [default: BATCH_DIR/report].")
def report(batch_dir: Path, baseline: str | None, out: Path | None) -> None:
    """Tables (thesis Table 1 and 2, statistics), stats.txt/overlaps.txt and figures of a batch."""
    from mrexplore.analysis.report import write_report

    try:
        files = write_report(batch_dir, out, baseline)
    except InputError as exc:
        raise fail(str(exc)) from None
    click.echo(f"{files.runs} runs ({files.incomplete} incomplete), baseline {files.baseline}: "
               f"{files.report} and {len(files.figures)} figures")
