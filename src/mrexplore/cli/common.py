"""What every command shares: one-line errors, exit codes, tables."""

from __future__ import annotations

from pathlib import Path

import click

EXIT_INPUT = 2
PathType = click.Path(path_type=Path)


def fail(message: str) -> SystemExit:
    """One line on stderr naming the problem; the caller raises the returned exit."""
    click.echo(f"error: {message}", err=True)
    return SystemExit(EXIT_INPUT)


def fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.3f}"
    if isinstance(value, list):
        return ", ".join(fmt(v) for v in value)
    if isinstance(value, dict):
        return ", ".join(f"{k} {fmt(v)}" for k, v in value.items())
    return str(value)


def table(*columns: str, title: str | None = None, show_header: bool = True):
    from rich.table import Table

    return Table(*columns, title=title, show_header=show_header)


def print_table(renderable) -> None:
    from rich.console import Console

    Console().print(renderable)


