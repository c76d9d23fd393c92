"""``mrexplore run``: one exploration, its files, a progress bar and a summary."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from mrexplore.cli.common import PathType, fail, fmt, print_table, table
from mrexplore.errors import InputError

DEFAULT_STRATEGY = "cfe"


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


@click.command()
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


def _print_summary(metrics: dict, folder: Path) -> None:
    from rich.markup import escape

    from mrexplore.evaluation.record import METRICS

    summary = table(title=f"{metrics['run_name']}: {metrics['stop_reason']}", show_header=False)
    shown = [m.key for m in METRICS if m.summary]
    for key in ("stop_reason", *shown, "error"):
        if key == "error" and not metrics.get(key):
            continue
        summary.add_row(key, escape(fmt(metrics.get(key))))
    print_table(summary)
    click.echo(f"files: {folder}")


