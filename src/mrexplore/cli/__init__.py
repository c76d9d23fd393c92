"""The ``mrexplore`` command line: thin commands that parse, call one library function, print.

Built on click (the library Typer is built on) rather than Typer itself: Typer 0.2x imports
pydantic to convert every option, which costs a tenth of a second at each start, and a run of
the default world takes under two seconds. ``rich`` is imported only when a bar or a table is shown.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from mrexplore.errors import InputError

DEFAULT_STRATEGY = "cfe"
EXIT_INPUT = 2


def fail(message: str) -> SystemExit:
    """One line on stderr naming the problem; the caller raises the returned exit."""
    click.echo(f"error: {message}", err=True)
    return SystemExit(EXIT_INPUT)


def use_plugins(paths: list[Path]) -> None:
    """Load strategy plugin files here and, through the environment, in worker processes."""
    import os

    from mrexplore.strategies import PLUGINS_ENV, load_plugin

    for path in paths:
        load_plugin(path)
    if paths:
        current = [p for p in os.environ.get(PLUGINS_ENV, "").split(os.pathsep) if p]
        os.environ[PLUGINS_ENV] = os.pathsep.join(current + [str(p.resolve()) for p in paths])


def build_scenario(config: Path | None, options: dict, sets: list[str], params: Path | None):
    """Scenario from defaults, then ``--config``, then explicit options, then ``--set``."""
    from mrexplore.config import Scenario
    from mrexplore.experiments.settings import apply_settings, load_scenario, parse_set_options

    scenario = load_scenario(config) if config else Scenario(strategy=DEFAULT_STRATEGY)
    given = {k: v for k, v in options.items() if v is not None}
    if params is not None:
        from mrexplore.strategies.cfe import params_from_ros_yaml

        given.update({f"strategy.{k}": v for k, v in params_from_ros_yaml(params).items()})
    given.update(parse_set_options(sets))
    return apply_settings(scenario, given)


@click.group(help="mrexplore: multi-robot exploration test-simulator.")
def app() -> None:
    """The command group."""


PathType = click.Path(path_type=Path)


@app.command()
@click.option("--world", help="built-in world name or a map_server .yaml [office]")
@click.option("--start", help="near | far | 'x,y,yaw;x,y,yaw;...' [near]")
@click.option("--robots", type=int, help="team size [3]")
@click.option("--strategy", help="strategy name (see 'strategies') [cfe]")
@click.option("--seed", type=int, help="random seed of the run [1]")
@click.option("--stop-at", type=float, help="completeness that ends the run [0.95]")
@click.option("--max-time", type=float, help="simulated time limit [s] [1800]")
@click.option("--set", "sets", multiple=True, help="key=value, repeatable (e.g. nav.goal_tolerance=0.3)")
@click.option("--config", type=PathType, help="scenario YAML file")
@click.option("--params", type=PathType,
              help="strategy parameter YAML shaped like 2d_frontier_exploration.yaml")
@click.option("--out", type=PathType, help="output folder [runs/NAME]")
@click.option("--json", "json_", is_flag=True, help="print metrics.json to stdout")
@click.option("--quiet", is_flag=True, help="no progress bar, no summary")
@click.option("--debug", type=PathType, help="write the strategy's insides here")
@click.option("--plugin", type=PathType, multiple=True,
              help="a Python file that registers a strategy, repeatable")
def run(world, start, robots, strategy, seed, stop_at, max_time, sets, config, params, out,
        json_, quiet, debug, plugin) -> None:
    """Run one exploration and write its files (default: office, near, 3 robots, cfe)."""
    from mrexplore.io.runfolder import metrics_json, write_run
    from mrexplore.sim.loop import Simulation

    options = {"world": world, "start": start, "robots": robots, "strategy": strategy,
               "seed": seed, "sim.stop_at": stop_at, "sim.max_time": max_time}
    try:
        use_plugins(list(plugin))
        scenario = build_scenario(config, options, list(sets), params)
        simulation = Simulation(scenario, debug_dir=debug)
    except InputError as exc:
        raise fail(str(exc)) from None
    folder = out or Path("runs") / scenario.name()
    result = simulation.run() if quiet or json_ else _run_with_progress(simulation, scenario)
    write_run(result, folder)
    if json_:
        sys.stdout.write(metrics_json(result.metrics) + "\n")
    elif not quiet:
        _print_summary(result.metrics, folder)


def _run_with_progress(simulation, scenario):
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    columns = [TextColumn("[bold]{task.description}"), BarColumn(),
               TextColumn("t={task.completed:>6.1f}s  completeness {task.fields[c]:.3f}"),
               TimeElapsedColumn()]
    with Progress(*columns, console=Console(stderr=True), transient=False) as bar:
        task = bar.add_task(scenario.name(), total=scenario.sim.max_time, c=0.0)

        def progress(t: float, completeness: float) -> None:
            bar.update(task, completed=t, c=completeness)

        result = simulation.run(progress)
        end = result.metrics["sim_time_s"]
        bar.update(task, total=max(end, 1e-9), completed=end)
    return result


def _fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.3f}"
    if isinstance(value, list):
        return ", ".join(_fmt(v) for v in value)
    if isinstance(value, dict):
        return ", ".join(f"{k} {_fmt(v)}" for k, v in value.items())
    return str(value)


def _table(*columns: str, title: str | None = None, show_header: bool = True):
    from rich.table import Table

    return Table(*columns, title=title, show_header=show_header)


def _print(renderable) -> None:
    from rich.console import Console

    Console().print(renderable)


def _print_summary(metrics: dict, folder: Path) -> None:
    from rich.markup import escape

    from mrexplore.evaluation.record import METRICS

    table = _table(title=f"{metrics['run_name']}: {metrics['stop_reason']}", show_header=False)
    shown = [m.key for m in METRICS if m.summary]
    for key in ("stop_reason", *shown, "error"):
        if key == "error" and not metrics.get(key):
            continue
        table.add_row(key, escape(_fmt(metrics.get(key))))
    _print(table)
    click.echo(f"files: {folder}")


@app.command()
def worlds() -> None:
    """List the built-in worlds with size and free / occupied area."""
    from mrexplore.world import list_worlds

    table = _table("world", "size [m]", "cells", "Free_Area", "Occupied_Area", "Total_Area")
    for w in list_worlds():
        table.add_row(w["name"], f"{w['size_m'][0]:g} x {w['size_m'][1]:g}",
                      f"{w['cells'][1]} x {w['cells'][0]}", f"{w['Free_Area']:.2f}",
                      f"{w['Occupied_Area']:.2f}", f"{w['Total_Area']:.2f}")
    _print(table)


@app.command("world-stats")
@click.argument("map_yaml")
def world_stats(map_yaml: str) -> None:
    """Print Free_Area, Occupied_Area, Total_Area of a map (the thesis' env_stats)."""
    from mrexplore.world import load_world
    from mrexplore.world import world_stats as stats

    try:
        values = stats(load_world(map_yaml).truth)
    except InputError as exc:
        raise fail(str(exc)) from None
    for key in ("Free_Area", "Occupied_Area", "Total_Area"):
        click.echo(f"{key}: {values[key]:.2f}")


@app.command()
@click.argument("name", required=False)
def strategies(name: str | None) -> None:
    """List the strategies, or one strategy's parameters with defaults and meaning."""
    import json

    from rich.markup import escape  # help texts hold units in brackets, like "[m]"

    from mrexplore.params import describe
    from mrexplore.strategies import all_specs, get_spec, strategy_params

    if name is None:
        table = _table("strategy", "what it does")
        for key, spec in sorted(all_specs().items()):
            table.add_row(key, escape(spec.summary))
        _print(table)
        return
    try:
        params = strategy_params(name)
    except InputError as exc:
        raise fail(str(exc)) from None
    table = _table("parameter", "default", "meaning",
                   title=escape(f"{name}: {get_spec(name).summary}"))
    for key, value, text in describe(params):
        shown = json.dumps(value) if not isinstance(value, str) else value
        table.add_row(key, escape(shown), escape(text))
    _print(table)


def _register_more() -> None:
    from mrexplore.cli import batch

    batch.register(app)


_register_more()


def main() -> None:
    app()


if __name__ == "__main__":
    main()
