"""Information commands: ``worlds``, ``world-stats``, ``strategies``, ``params``, ``check``."""

from __future__ import annotations

from pathlib import Path

import click

from mrexplore.cli.common import PathType, fail, print_table, table
from mrexplore.errors import InputError

EXIT_CHECK_FAILED = 1


@click.command()
def worlds() -> None:
    """List the built-in worlds with size and free / occupied area."""
    from mrexplore.world import list_worlds

    summary = table("world", "size [m]", "cells", "Free_Area", "Occupied_Area", "Total_Area")
    for w in list_worlds():
        summary.add_row(w["name"], f"{w['size_m'][0]:g} x {w['size_m'][1]:g}",
                      f"{w['cells'][1]} x {w['cells'][0]}", f"{w['Free_Area']:.2f}",
                      f"{w['Occupied_Area']:.2f}", f"{w['Total_Area']:.2f}")
    print_table(summary)


@click.command("world-stats")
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


@click.command()
@click.argument("name", required=False)
def strategies(name: str | None) -> None:
    """List the strategies, or one strategy's parameters with defaults and meaning."""
    import json

    from rich.markup import escape  # help texts hold units in brackets, like "[m]"

    from mrexplore.params import describe
    from mrexplore.strategies import all_specs, get_spec, strategy_params

    if name is None:
        summary = table("strategy", "what it does", "runs as")
        for key, spec in sorted(all_specs().items()):
            # under limited communication (docs/conditions.md) every robot runs its own instance
            summary.add_row(key, escape(spec.summary), "one node per robot" if spec.decentralised
                            else "central node")
        print_table(summary)
        return
    try:
        params = strategy_params(name)
    except InputError as exc:
        raise fail(str(exc)) from None
    spec = get_spec(name)
    summary = table("parameter", "default", "meaning", title=escape(f"{name}: {spec.summary}"))
    for key, value, text in describe(params):
        shown = json.dumps(value) if not isinstance(value, str) else value
        summary.add_row(key, escape(shown), escape(text))
    print_table(summary)
    if spec.source:
        click.echo(f"source: {spec.source}")




def _key_table(title: str, rows: list[tuple[str, str, str, str, str]]):
    from rich.markup import escape  # help texts hold brackets
    from rich.table import Column, Table

    listing = Table(Column("key", no_wrap=True), Column("default", no_wrap=True),
                    Column("unit", no_wrap=True), Column("valid"), Column("meaning"),
                    title=escape(title), title_justify="left")
    for row in rows:
        listing.add_row(*(escape(cell) for cell in row))
    return listing


def _rows(obj, prefix: str, only: tuple[str, ...] = ()) -> list[tuple[str, str, str, str, str]]:
    import json

    from mrexplore.params import describe, range_text, split_unit

    rows = []
    for name, value, text in describe(obj):
        if only and name not in only:
            continue
        unit, meaning = split_unit(text)
        shown = value if isinstance(value, str) else json.dumps(value)
        rows.append((f"{prefix}{name}", shown, unit, range_text(obj, name), meaning))
    return rows


@click.command()
@click.argument("name", required=False)
@click.option("--strategy", "strategy_option", help="also list this strategy's keys")
@click.option("--plugin", type=PathType, multiple=True,
              help="a Python file that registers a strategy, repeatable")
def params(name: str | None, strategy_option: str | None, plugin: tuple[Path, ...]) -> None:
    """List every --set key of every section, with default, unit, valid values and meaning.

    NAME (or --strategy NAME) adds that strategy's keys (bare on --set: c_weight=2, or
    cfe.c_weight=2). Top-level keys (world, start, robots, strategy, seed) are set by their own
    options or as key=value.
    """
    from mrexplore.config import SECTIONS, Scenario
    from mrexplore.strategies import get_spec, load_plugin, strategy_params

    chosen = name or strategy_option
    try:
        if name and strategy_option and name != strategy_option:
            raise InputError(f"two strategies given: '{name}' and --strategy '{strategy_option}'")
        for path in plugin:
            load_plugin(path)
        strategy = (get_spec(chosen), strategy_params(chosen)) if chosen else None
    except InputError as exc:
        raise fail(str(exc)) from None
    top = _rows(Scenario(), "", ("world", "start", "robots", "strategy", "seed"))
    print_table(_key_table("scenario: top-level keys", top))
    for section, cls in SECTIONS.items():
        print_table(_key_table(f"{section}: {(cls.__doc__ or '').split(chr(10))[0]}",
                               _rows(cls(), f"{section}.")))
    if strategy is not None:
        spec, values = strategy
        print_table(_key_table(f"{chosen}: {spec.summary} (bare keys, or {chosen}.KEY)",
                               _rows(values, f"{chosen}.")))
    else:
        click.echo("Strategy keys: mrexplore params STRATEGY (mrexplore strategies lists them).")


@click.command()
@click.argument("plugin", type=PathType)
@click.option("--world", default="warehouse", show_default=True, help="world of the check runs")
@click.option("--max-time", type=float, default=60.0, show_default=True,
              help="simulated time of each check run [s]")
def check(plugin: Path, world: str, max_time: float) -> None:
    """Run the conformance check on every strategy that PLUGIN.py registers.

    Prints PASS or FAIL (with the broken rule) per strategy. Exit code 0 when all pass, 1 when any
    fails, 2 for a file that cannot be loaded or registers no strategy.
    """
    from mrexplore.experiments.conformance import ConformanceError, check_strategy
    from mrexplore.strategies import load_plugin

    try:
        if not max_time > 0:
            raise InputError(f"--max-time = {max_time!r} is out of range: must be a number > 0")
        names = load_plugin(plugin)
        if not names:
            raise InputError(f"strategy plugin {plugin} registers no strategy (it should call "
                             "mrexplore.strategies.register(StrategySpec(...)))")
    except InputError as exc:
        raise fail(str(exc)) from None
    failed = 0
    for name in names:
        try:
            check_strategy(name, world=world, max_time=max_time)
        except ConformanceError as exc:
            problem = str(exc)
        except Exception as exc:  # a strategy that raises breaks the contract too
            problem = f"it raised {type(exc).__name__}: {' '.join(str(exc).split())}"
        else:
            click.echo(f"PASS {name}")
            continue
        failed += 1
        click.echo(f"FAIL {name}: {problem}")
    if failed:
        raise SystemExit(EXIT_CHECK_FAILED)
