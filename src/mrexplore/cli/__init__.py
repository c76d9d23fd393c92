"""The ``mrexplore`` command line: thin commands that parse, call one library function, print.

Built on click (the library Typer is built on) rather than Typer itself: Typer 0.2x imports
pydantic to convert every option, which costs a tenth of a second at each start, and a run of
the default world takes under two seconds. ``rich`` is imported only when a bar or a table is shown.
Commands live in ``run`` (run), ``info`` (worlds, world-stats, strategies, params, check),
``batch`` (batch), ``report`` (report) and ``bound`` (bound).
"""

from __future__ import annotations

import click

from mrexplore.cli import batch, bound, generate, info, report, run


@click.group(help="mrexplore: multi-robot exploration test-simulator.")
def app() -> None:
    """The command group."""


for command in (run.run, info.worlds, info.world_stats, info.strategies, info.params, info.check,
                batch.batch, report.report, generate.generate, bound.bound):
    app.add_command(command)


def main() -> None:
    app()


if __name__ == "__main__":
    main()
