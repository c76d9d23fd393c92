"""``mrexplore generate``: a seeded map (building, loop, corridor) written as a map_server map."""

from __future__ import annotations

from pathlib import Path

import click

from mrexplore.cli.common import PathType, fail
from mrexplore.errors import InputError


@click.command()
@click.argument("kind", type=click.Choice(["building", "loop", "corridor"]))
@click.option("--size", default=None, help="WIDTHxHEIGHT [m] (building 60x40, loop 25, corridor "
              "20x2: length x width)")
@click.option("--seed", type=int, default=0, show_default=True, help="building layout seed")
@click.option("--out", type=PathType, required=True, help="the map's .yaml (a .pgm is written "
              "beside it)")
def generate(kind: str, size: str | None, seed: int, out: Path) -> None:
    """Write a generated map, to run on with --world OUT.yaml."""
    from mrexplore.world import write_map
    from mrexplore.world.generate import building, corridor, loop

    try:
        numbers = [float(v) for v in size.lower().split("x")] if size else []
        if any(not v > 0 for v in numbers) or len(numbers) > 2:
            raise ValueError
    except ValueError:
        raise fail(f"--size {size!r}: expected WIDTHxHEIGHT in metres, e.g. 60x40") from None
    try:
        size_args = dict(zip(("a", "b"), numbers, strict=False))
        if kind == "building":
            grid = building(size_args.get("a", 60.0), size_args.get("b", 40.0), seed)
        elif kind == "loop":
            grid = loop(size_args.get("a", 25.0))
        else:
            grid = corridor(size_args.get("a", 20.0), size_args.get("b", 2.0))
        if out.suffix.lower() not in (".yaml", ".yml"):
            raise InputError(f"--out {out}: give the map's .yaml file name")
        _, yaml_path = write_map(out, grid)
    except InputError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        raise fail(f"cannot write {out}: {exc.strerror or exc}") from None
    click.echo(f"{yaml_path} ({grid.spec.width_m:g} m x {grid.spec.height_m:g} m)")
