"""``mrexplore run``: one exploration, its files, a progress bar and a summary."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from mrexplore.cli.common import (
    EXIT_RUN_ERROR,
    PathType,
    exit_code_of,
    fail,
    fmt,
    print_table,
    signals_interrupt,
    table,
)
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
    """Scenario from defaults, then ``--config``, then explicit options, then ``--set``; checked.

    A ``--start`` of N poses sets the team size to N when ``--robots`` is not given. Every value
    is checked against its range, and the rules between keys, before the run is built.
    """
    from mrexplore.config import Scenario
    from mrexplore.experiments.settings import (
        apply_settings,
        check_scenario,
        load_scenario,
        parse_set_options,
    )

    scenario = load_scenario(config) if config else Scenario(strategy=DEFAULT_STRATEGY)
    given = {k: v for k, v in options.items() if v is not None}
    if params is not None:
        from mrexplore.strategies.cfe import params_from_ros_yaml

        given.update({f"strategy.{k}": v for k, v in params_from_ros_yaml(params).items()})
    given.update(parse_set_options(sets))
    return check_scenario(apply_settings(scenario, given))


@click.command()
@click.option("--world", help="built-in world name or a map_server .yaml [office]")
@click.option("--start", help="near | far | 'x,y,yaw;x,y,yaw;...' (N poses: a team of N) [near]")
@click.option("--robots", type=int, help="team size [3, or the number of --start poses]")
@click.option("--strategy", help="strategy name (see 'strategies') [cfe]")
@click.option("--seed", type=int, help="random seed of the run [1]")
@click.option("--stop-at", type=float, help="completeness that ends the run [0.95]")
@click.option("--max-time", type=float, help="simulated time limit [s] [1800]")
@click.option("--set", "sets", multiple=True, help="key=value, repeatable (e.g. nav.goal_tolerance=0.3)")
@click.option("--config", type=PathType, help="scenario YAML file")
@click.option("--params", type=PathType,
              help="strategy parameter YAML shaped like 2d_frontier_exploration.yaml")
@click.option("--out", type=PathType,
              help="output folder [runs/NAME, NAME with a digest of the changed settings]")
@click.option("--replace", is_flag=True, help="replace an earlier run folder at --out (atomically)")
@click.option("--json", "json_", is_flag=True, help="print metrics.json to stdout")
@click.option("--quiet", is_flag=True, help="no progress bar, no summary")
@click.option("--debug", type=PathType, help="write the strategy's insides here")
@click.option("--plugin", type=PathType, multiple=True,
              help="a Python file that registers a strategy, repeatable")
@click.option("--animate", type=PathType, help="draw the run into FILE.gif or FILE.mp4 (mp4: the viz extra)")
@click.option("--view", is_flag=True, help="show the run in a window while it runs (needs a display)")
@click.option("--fps", type=float, help="animation frames per second [10]")
@click.option("--speedup", type=float, help="animation: simulated seconds per video second [10]")
@click.option("--frame-scale", type=int, help="animation: pixels per map cell [2]")
@click.option("--mcap", type=PathType, help="log the run as ROS 2 messages into FILE.mcap (Foxglove, RViz)")
def run(world, start, robots, strategy, seed, stop_at, max_time, sets, config, params, out, replace,
        json_, quiet, debug, plugin, animate, view, fps, speedup, frame_scale, mcap) -> None:
    """Run one exploration and write its files (default: office, near, 3 robots, cfe).

    Exit codes: 0 when the run ended explored, stalled or time_limit; 3 when it ended in error
    (its folder is still written); 2 for bad input; 130 (143, 129) when interrupted.
    --replace also replaces an existing --animate or --mcap file.
    """
    from mrexplore.cli.record import Recording, RecordOptions, check_options
    from mrexplore.io.atomic import check_output_path, remove_stale_temps
    from mrexplore.io.runfolder import check_run_folder, metrics_json, run_folder_name, write_run
    from mrexplore.sim.loop import Simulation

    options = {"world": world, "start": start, "robots": robots, "strategy": strategy,
               "seed": seed, "sim.stop_at": stop_at, "sim.max_time": max_time}
    try:
        use_plugins(list(plugin))
        scenario = build_scenario(config, options, list(sets), params)
        folder = out or Path("runs") / run_folder_name(scenario)
        check_run_folder(folder, replace=replace)  # before the run: its results are not lost
        if debug is not None:
            check_output_path(debug, "--debug", into=True)
        recording_options = RecordOptions(animate, view, mcap, fps, speedup, frame_scale, replace)
        check_options(recording_options)
        simulation = Simulation(scenario, debug_dir=debug)
    except InputError as exc:
        raise fail(str(exc)) from None
    recording = Recording(simulation, recording_options) if recording_options.any else None
    removed = remove_stale_temps(folder.parent)
    if removed and not quiet:
        click.echo(f"removed {removed} leftover temporary folder(s) in {folder.parent}", err=True)
    try:
        with signals_interrupt():
            result = simulation.run() if quiet or json_ else _run_with_progress(simulation, scenario)
            write_run(result, folder, replace=replace)
            if recording is not None:
                recording.finish()
    except InputError as exc:  # the folder changed while the run ran
        if recording is not None:
            recording.abort()
        raise fail(str(exc)) from None
    except KeyboardInterrupt as exc:
        if recording is not None:
            recording.abort()
        click.echo(f"interrupted; {folder} was not written", err=True)
        raise SystemExit(exit_code_of(exc)) from None
    if json_:
        sys.stdout.write(metrics_json(result.metrics) + "\n")
    elif not quiet:
        _print_summary(result.metrics, folder)
    if result.metrics["stop_reason"] == "error":
        click.echo(f"error: run ended in error: {result.metrics.get('error')}", err=True)
        raise SystemExit(EXIT_RUN_ERROR)


def _run_with_progress(simulation, scenario):
    """Run with a bar of completeness / stop_at on stderr (:func:`progress_fields`)."""
    import time

    from rich.console import Console
    from rich.markup import escape
    from rich.progress import BarColumn, Progress, TextColumn
    from rich.table import Column

    stop_at, max_time = scenario.sim.stop_at, scenario.sim.max_time
    console = Console(stderr=True)
    console.print(f"[bold]{escape(scenario.name())}[/bold]: the bar is completeness / stop_at "
                  f"({stop_at:g}); the run also ends at max_time ({max_time:g} s simulated)",
                  highlight=False)
    # the numbers fold onto a second line in a narrow terminal instead of being cut off
    columns = [BarColumn(bar_width=24),
               TextColumn("{task.fields[text]}", markup=False,
                          table_column=Column(no_wrap=False, overflow="fold"))]
    began = time.perf_counter()
    with Progress(*columns, console=console, transient=False) as bar:
        start = progress_fields(0.0, 0.0, stop_at, max_time, 0.0)
        task = bar.add_task(scenario.name(), total=1.0, text=start["text"])
        since: list[tuple[float, float, float]] = []  # (wall, t, completeness) of the first report

        def progress(t: float, completeness: float) -> None:
            wall = time.perf_counter() - began
            if not since:
                since.append((wall, t, completeness))
            fields = progress_fields(t, completeness, stop_at, max_time, wall, since[0])
            bar.update(task, completed=fields["fraction"], text=fields["text"])

        result = simulation.run(progress)
        metrics = result.metrics
        end = progress_fields(metrics.get("sim_time_s") or 0.0, metrics.get("completeness") or 0.0,
                              stop_at, max_time, time.perf_counter() - began,
                              ended=metrics.get("stop_reason"))
        bar.update(task, completed=end["fraction"], text=end["text"])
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
    if isinstance(metrics.get("scenario"), dict):
        changed = scenario_overrides(metrics["scenario"])
        click.echo("overrides: " + (", ".join(f"{k}={v}" for k, v in changed.items())
                                    or "none (every parameter at its default)"))
    click.echo(f"files: {folder}")


def _clock(seconds: float) -> str:
    """A wall duration [s]: ``12.3 s`` under a minute (most runs), else ``h:mm:ss``."""
    if seconds < 59.95:
        return f"{max(seconds, 0.0):.1f} s"
    whole = int(round(seconds))
    return f"{whole // 3600}:{whole // 60 % 60:02d}:{whole % 60:02d}"


def progress_fields(t: float, completeness: float, stop_at: float, max_time: float, wall: float,
                    since: tuple[float, float, float] = (0.0, 0.0, 0.0),
                    ended: str | None = None) -> dict:
    """The numbers the progress bar of ``mrexplore run`` shows at one evaluation.

    The bar is completeness / stop_at (the run ends as ``explored`` at 1). The ETA [wall s] is
    the sooner of two linear extrapolations from ``since`` (wall [s], t [s], completeness at the
    first report): the completeness rate toward ``stop_at``, and the simulated-time rate toward
    ``max_time``; ``eta_by`` names the one used. Completeness grows ever slower as the last
    corners are left, so the first estimate is optimistic.

    Args:
        t: simulated time [s].
        completeness: merged-map completeness, 0..1.
        stop_at: completeness that ends the run.
        max_time: simulated time limit [s].
        wall: wall time since the run started [s].
        since: the reference point of the rates.
        ended: the stop reason once the run is over (no ETA then).

    >>> f = progress_fields(10.0, 0.5, 0.95, 100.0, 2.0, since=(1.0, 0.0, 0.3))
    >>> f["fraction"], f["eta_by"], round(f["eta_s"], 2)  # (0.95 - 0.5) / (0.2 / 1 s)
    (0.5263157894736842, 'completeness', 2.25)
    """
    fraction = min(max(completeness / stop_at, 0.0), 1.0) if stop_at > 0 else 1.0
    estimates: dict[str, float] = {}
    wall0, t0, c0 = since
    if ended is None and wall > wall0:
        if completeness > c0:
            estimates["completeness"] = max(stop_at - completeness, 0.0) * (wall - wall0) / (
                completeness - c0)
        if t > t0:
            estimates["time limit"] = max(max_time - t, 0.0) * (wall - wall0) / (t - t0)
    eta_by = min(estimates, key=estimates.__getitem__) if estimates else None
    eta = estimates[eta_by] if eta_by else None
    if ended is not None:
        eta_text = f"done: {ended}"
    elif eta is None:
        eta_text = "ETA -"
    else:
        target = f"stop_at {stop_at:g}" if eta_by == "completeness" else f"max_time {max_time:g} s"
        eta_text = f"ETA {_clock(eta)} (rate toward {target})"
    text = (f"completeness {completeness:.3f}/{stop_at:g}  sim {t:.1f}/{max_time:g} s  "
            f"wall {_clock(wall)}  {eta_text}")
    return {"fraction": fraction, "sim_time_s": t, "wall_s": wall, "eta_s": eta,
            "eta_by": eta_by, "text": text}


def scenario_overrides(scenario: dict) -> dict:
    """Every parameter of a run's scenario (``metrics.json``'s ``scenario``) that differs from
    the defaults: ``section.key`` for ``Scenario()``'s sections, ``robots``, and
    ``<strategy>.key`` for the strategy's parameters (its defaults with its preset). World,
    start, strategy and seed name the run and are left out."""
    import dataclasses

    from mrexplore.config import SECTIONS, Scenario
    from mrexplore.experiments.settings import flatten
    from mrexplore.params import ParameterError
    from mrexplore.strategies import strategy_params

    default = Scenario().to_dict()
    robots = scenario.get("robots", default["robots"])
    changed = {"robots": robots} if robots != default["robots"] else {}
    defaults = flatten({section: default[section] for section in SECTIONS})
    ours = flatten({section: scenario.get(section, {}) for section in SECTIONS})
    changed.update({k: v for k, v in ours.items() if k not in defaults or v != defaults[k]})
    name = str(scenario.get("strategy"))
    try:
        base, used = strategy_params(name), strategy_params(name, scenario.get("strategy_params"))
    except ParameterError:  # a plugin strategy not loaded here: nothing to compare with
        return changed
    for field in dataclasses.fields(used):
        if getattr(used, field.name) != getattr(base, field.name):
            changed[f"{name}.{field.name}"] = getattr(used, field.name)
    return changed
