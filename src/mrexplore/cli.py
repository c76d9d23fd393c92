"""The ``mrexplore`` command line: thin commands that parse, call one library function, print."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from mrexplore.errors import InputError

app = typer.Typer(add_completion=False, no_args_is_help=False,
                  help="mrexplore: multi-robot exploration test-simulator.")
out_console = Console()
err_console = Console(stderr=True)

DEFAULT_STRATEGY = "cfe"


def fail(message: str) -> typer.Exit:
    err_console.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    return typer.Exit(code=2)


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
    from mrexplore.config import Scenario, apply_settings, load_scenario, parse_set_options

    scenario = load_scenario(config) if config else Scenario(strategy=DEFAULT_STRATEGY)
    given = {k: v for k, v in options.items() if v is not None}
    if params is not None:
        from mrexplore.strategies.cfe import params_from_ros_yaml

        given.update({f"strategy.{k}": v for k, v in params_from_ros_yaml(params).items()})
    given.update(parse_set_options(sets))
    return apply_settings(scenario, given)


@app.command()
def run(
    world: Annotated[str | None, typer.Option(help="built-in world name or a map_server .yaml")] = None,
    start: Annotated[str | None, typer.Option(help="near | far | 'x,y,yaw;x,y,yaw;...'")] = None,
    robots: Annotated[int | None, typer.Option(help="team size")] = None,
    strategy: Annotated[str | None, typer.Option(help="strategy name (see 'strategies')")] = None,
    seed: Annotated[int | None, typer.Option(help="random seed of the run")] = None,
    stop_at: Annotated[float | None, typer.Option(help="completeness that ends the run")] = None,
    max_time: Annotated[float | None, typer.Option(help="simulated time limit [s]")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", help="key=value, repeatable")] = None,
    config: Annotated[Path | None, typer.Option(help="scenario YAML file")] = None,
    params: Annotated[Path | None, typer.Option(
        help="strategy parameter YAML shaped like 2d_frontier_exploration.yaml")] = None,
    out: Annotated[Path | None, typer.Option(help="output folder [runs/NAME]")] = None,
    json_: Annotated[bool, typer.Option("--json", help="print metrics.json to stdout")] = False,
    quiet: Annotated[bool, typer.Option(help="no progress bar, no summary")] = False,
    debug: Annotated[Path | None, typer.Option(help="write the strategy's insides here")] = None,
    plugin: Annotated[list[Path] | None, typer.Option(
        help="a Python file that registers a strategy, repeatable")] = None,
) -> None:
    """Run one exploration and write its files (default: office, near, 3 robots, cfe)."""
    from mrexplore.outputs import metrics_json, write_run
    from mrexplore.simulation import Simulation

    try:
        use_plugins(plugin or [])
    except InputError as exc:
        raise fail(str(exc)) from None

    options = {"world": world, "start": start, "robots": robots, "strategy": strategy,
               "seed": seed, "sim.stop_at": stop_at, "sim.max_time": max_time}
    try:
        scenario = build_scenario(config, options, set_ or [], params)
        simulation = Simulation(scenario, debug_dir=debug)
    except InputError as exc:
        raise fail(str(exc)) from None
    folder = out or Path("runs") / scenario.name()
    result = _run_with_progress(simulation, scenario, quiet or json_)
    write_run(result, folder)
    if json_:
        sys.stdout.write(metrics_json(result.metrics) + "\n")
    elif not quiet:
        _print_summary(result.metrics, folder)


def _run_with_progress(simulation, scenario, quiet: bool):
    if quiet:
        return simulation.run()
    columns = [TextColumn("[bold]{task.description}"), BarColumn(),
               TextColumn("t={task.completed:>6.1f}s  completeness {task.fields[c]:.3f}"),
               TimeElapsedColumn()]
    with Progress(*columns, console=err_console, transient=False) as bar:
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


def _print_summary(metrics: dict, folder: Path) -> None:
    table = Table(title=f"{metrics['run_name']}: {metrics['stop_reason']}", show_header=False)
    for key in ("stop_reason", "exploration_time_s", "completeness", "explored_area_m2",
                "seed_explored_ratio", "distance_m", "total_distance_m", "efficiency_m2_per_m",
                "time_per_area_s_per_m2", "map_overlap", "map_accuracy", "sim_time_s",
                "wall_time_s", "real_time_factor", "error"):
        if key == "error" and not metrics.get(key):
            continue
        table.add_row(key, _fmt(metrics.get(key)))
    out_console.print(table)
    out_console.print(f"files: {folder}")


@app.command()
def worlds() -> None:
    """List the built-in worlds with size and free / occupied area."""
    from mrexplore.worlds import list_worlds

    table = Table("world", "size [m]", "cells", "Free_Area", "Occupied_Area", "Total_Area")
    for w in list_worlds():
        table.add_row(w["name"], f"{w['size_m'][0]:g} x {w['size_m'][1]:g}",
                      f"{w['cells'][1]} x {w['cells'][0]}", f"{w['Free_Area']:.2f}",
                      f"{w['Occupied_Area']:.2f}", f"{w['Total_Area']:.2f}")
    out_console.print(table)


@app.command("world-stats")
def world_stats(map_yaml: Annotated[str, typer.Argument(help="map_server .yaml or world name")]):
    """Print Free_Area, Occupied_Area, Total_Area of a map (the thesis' env_stats)."""
    from mrexplore.worlds import load_world
    from mrexplore.worlds import world_stats as stats

    try:
        values = stats(load_world(map_yaml).truth)
    except InputError as exc:
        raise fail(str(exc)) from None
    for key in ("Free_Area", "Occupied_Area", "Total_Area"):
        out_console.print(f"{key}: {values[key]:.2f}", highlight=False)


@app.command()
def strategies(name: Annotated[str | None, typer.Argument(help="show this one's parameters")] = None):
    """List the strategies, or one strategy's parameters with defaults and meaning."""
    from mrexplore.params import describe
    from mrexplore.strategies import all_specs, get_spec, strategy_params

    if name is None:
        table = Table("strategy", "what it does")
        for key, spec in sorted(all_specs().items()):
            table.add_row(key, spec.summary)
        out_console.print(table)
        return
    try:
        params = strategy_params(name)
    except InputError as exc:
        raise fail(str(exc)) from None
    table = Table("parameter", "default", "meaning", title=f"{name}: {get_spec(name).summary}")
    for key, value, text in describe(params):
        table.add_row(key, json.dumps(value) if not isinstance(value, str) else value, text)
    out_console.print(table)


def _register_more() -> None:
    from mrexplore import cli_batch

    cli_batch.register(app)


_register_more()


def main() -> None:
    app()


if __name__ == "__main__":
    main()
