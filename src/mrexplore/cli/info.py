"""Information commands: ``worlds``, ``world-stats``, ``strategies``."""

from __future__ import annotations

import click

from mrexplore.cli.common import fail, print_table, table
from mrexplore.errors import InputError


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
        summary = table("strategy", "what it does")
        for key, spec in sorted(all_specs().items()):
            summary.add_row(key, escape(spec.summary))
        print_table(summary)
        return
    try:
        params = strategy_params(name)
    except InputError as exc:
        raise fail(str(exc)) from None
    summary = table("parameter", "default", "meaning",
                   title=escape(f"{name}: {get_spec(name).summary}"))
    for key, value, text in describe(params):
        shown = json.dumps(value) if not isinstance(value, str) else value
        summary.add_row(key, escape(shown), escape(text))
    print_table(summary)


