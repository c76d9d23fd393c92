"""What every command shares: one-line errors, exit codes, tables."""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator
from pathlib import Path

import click

# exit codes (README "Exit codes"); an interrupt exits with 128 + the signal number (SIGINT: 130)
EXIT_INPUT = 2
EXIT_RUN_ERROR = 3
EXIT_RUNS_FAILED = 4
PathType = click.Path(path_type=Path)


class Interrupted(KeyboardInterrupt):
    """SIGTERM or SIGHUP, taken like Ctrl-C: workers are stopped and finished results written."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def exit_code_of(interrupt: KeyboardInterrupt) -> int:
    """128 + the signal that interrupted (130 for Ctrl-C, 143 for SIGTERM, 129 for SIGHUP)."""
    return 128 + getattr(interrupt, "signum", signal.SIGINT)


@contextlib.contextmanager
def signals_interrupt() -> Iterator[None]:
    """Within the block SIGTERM and SIGHUP raise :class:`Interrupted`; a second one kills."""
    wanted = [getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name)]

    def interrupt(signum: int, frame: object) -> None:
        for number in wanted:  # a second signal during the clean-up takes the default action
            signal.signal(number, signal.SIG_DFL)
        raise Interrupted(signum)

    previous = {number: signal.signal(number, interrupt) for number in wanted}
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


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


