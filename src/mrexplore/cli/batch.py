"""``mrexplore batch``: a factorial experiment in parallel processes or on Dask.

Thin commands: parse the options, call one library function, print. Input errors are one line on
stderr and exit code 2; a batch with failed runs exits with 4; an interrupted batch (Ctrl-C,
SIGTERM, SIGHUP) stops its workers, writes results.csv, says how to resume and exits with 128 + the
signal (130, 143, 129).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import click

from mrexplore.cli.common import EXIT_RUNS_FAILED, exit_code_of, fail, signals_interrupt
from mrexplore.errors import InputError

if TYPE_CHECKING:
    from rich.progress import TaskID


def _plan(config: Path | None, worlds: str | None, starts: str | None, strategies: str | None,
          robots: str | None, runs: int | None, seed: int | None, settings: list[str],
          axes: Sequence[str] = ()):
    """The experiment from --config (if any) with the options given on the command line on top
    (an --axis replaces the file's axis of the same key)."""
    from mrexplore.experiments import ExperimentPlan, load_plan
    from mrexplore.experiments.axes import parse_axis_options
    from mrexplore.experiments.settings import parse_set_options

    plan = load_plan(config) if config is not None else ExperimentPlan()
    extra = parse_set_options(settings)
    extra_axes = parse_axis_options(axes)
    return plan.replace(worlds=worlds, starts=starts, strategies=strategies, robots=robots,
                        runs=runs, seed=seed,
                        settings={**plan.settings, **extra} if extra else None,
                        axes={**plan.axes, **extra_axes} if extra_axes else None)


class _Bar:
    """A rich progress bar with ETA on stderr, fed by run_batch's (done, failed, total) callback."""

    def __init__(self, header: str = "") -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                 MofNCompleteColumn(), TextColumn("{task.fields[failed]} failed"),
                                 TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                 console=Console(stderr=True))
        self.task: TaskID | None = None
        self.done = self.total = 0
        self.header = header

    def __call__(self, done: int, failed: int, total: int) -> None:
        self.done, self.total = done, total
        if self.task is None:  # the first call: the plan is valid and the runs begin
            if self.header:
                self.progress.console.print(self.header, highlight=False, markup=False, soft_wrap=True)
            self.progress.start()
            self.task = self.progress.add_task("runs", total=total, completed=done, failed=failed)
        else:
            self.progress.update(self.task, completed=done, failed=failed)

    def __enter__(self) -> _Bar:
        return self

    def __exit__(self, *exc) -> None:
        if self.task is not None:
            self.progress.stop()


@click.command("batch")
@click.option("--out", type=click.Path(path_type=Path), required=True,
              help="Batch folder (created; rerun to resume).")
@click.option("--worlds", help="Comma-separated worlds, or 'all' [default: all].")
@click.option("--starts", help="Comma-separated start configurations [default: near].")
@click.option("--strategies", help="Comma-separated strategies [default: cfe,rrt].")
@click.option("--robots", help="Comma-separated team sizes [default: 3].")
@click.option("--runs", type=int, help="Runs per grid point [default: 10].")
@click.option("--seed", type=int, help="Root seed; run r uses seed + r - 1 [default: 1].")
@click.option("--workers", type=int, help="Local worker processes [default: CPU count].")
@click.option("--scheduler", help="Dask scheduler address tcp://HOST:PORT, instead of local workers.")
@click.option("--set", "settings", multiple=True,
              help="A setting key=value for every run (sim.max_time=600, cfe.c_weight=3); repeatable.")
@click.option("--axis", "axes", multiple=True,
              help="A parameter axis key=v1,v2,... crossed with the grid (lidar.beams=180,360,720; "
              "any --set key); repeatable.")
@click.option("--config", type=click.Path(path_type=Path),
              help="Experiment YAML; the options above override it.")
@click.option("--retry-failed", is_flag=True, help="Also rerun runs recorded as errors.")
@click.option("--plugin", type=click.Path(path_type=Path), multiple=True,
              help="A Python file that registers a strategy (sent to every worker); repeatable.")
def batch(out: Path, worlds: str | None, starts: str | None, strategies: str | None,
          robots: str | None, runs: int | None, seed: int | None, workers: int | None,
          scheduler: str | None, settings: tuple[str, ...], config: Path | None,
          retry_failed: bool, plugin: tuple[Path, ...] = (), axes: tuple[str, ...] = ()) -> None:
    """Run the factorial experiment worlds x starts x strategies x robots x axes x runs into OUT.

    Finished runs are skipped, so rerunning the same command resumes an interrupted batch.
    Writes OUT/experiment.yaml, OUT/runs/... and OUT/results.csv. Exits with 4 when any run
    failed, 2 for bad input, 130 (143, 129) when interrupted.
    """
    from mrexplore.experiments import run_batch

    bar = _Bar()
    try:
        if workers is not None and scheduler is not None:
            raise InputError("give --workers or --scheduler, not both")
        if workers is not None and workers < 1:
            raise InputError(f"--workers must be at least 1, got {workers}")
        plan = _plan(config, worlds, starts, strategies, robots, runs, seed,
                     list(settings), list(axes)).with_plugins(plugin)
        bar.header = f"plan: {plan.describe()}"
        with signals_interrupt(), bar:
            summary = run_batch(plan, out, workers=workers or os.cpu_count() or 1,
                                scheduler=scheduler, progress=bar, retry_failed=retry_failed)
    except InputError as exc:
        raise fail(str(exc)) from None
    except KeyboardInterrupt as exc:
        click.echo(f"interrupted after {bar.done} of {bar.total} runs; finished runs are kept in "
                   f"{out}; run the same command again to resume", err=True)
        raise SystemExit(exit_code_of(exc)) from None
    if summary.removed_temps:
        click.echo(f"removed {summary.removed_temps} leftover temporary folder(s) in {out}", err=True)
    click.echo(f"{summary.total} runs ({summary.skipped} already done, {summary.ran} run now, "
               f"{summary.failed} failed) -> {summary.results}")
    if summary.failed:
        click.echo(f"error: {summary.failed} of {summary.total} runs failed; see "
                   f"{summary.results} / the error.txt of each", err=True)
        raise SystemExit(EXIT_RUNS_FAILED)
