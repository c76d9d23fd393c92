"""``mrexplore bound``: the exploration time bound of a world, start set and team."""

from __future__ import annotations

from pathlib import Path

import click

from mrexplore.cli.common import fail, print_table, table
from mrexplore.errors import InputError


@click.command("bound")
@click.option("--world", default="office", show_default=True, help="built-in world or MAP.yaml")
@click.option("--start", default="near", show_default=True, help="near, far or 'x,y,yaw;...'")
@click.option("--robots", type=int, help="team size [default: 3, or the number of --start poses]")
@click.option("--seed", type=int, help="seed of the start placement rule (other team sizes)")
@click.option("--fraction", type=float, help="share of the explorable cells to see "
              "[default: sim.stop_at]")
@click.option("--set", "sets", multiple=True, help="key=value, repeatable (e.g. lidar.range_max=10)")
@click.option("--cache", type=click.Path(path_type=Path), help="cache folder "
              "[default: $MREXPLORE_CACHE_DIR or ~/.cache/mrexplore/bounds]")
def bound(world: str, start: str, robots: int | None, seed: int | None, fraction: float | None,
          sets: tuple[str, ...], cache: Path | None) -> None:
    """Lower bound and cover-and-tour estimate of the exploration time (docs/bound.md).

    The lower bound holds for any strategy in this simulator (within the model's stated
    discretisation); the estimate is a feasible plan of omnidirectional robots that know the map
    and sense only at their viewpoints: not a bound (real runs can beat it). Computed once per
    scenario and cached.
    """
    from mrexplore.cli.run import build_scenario
    from mrexplore.experiments.bound import scenario_bound

    try:
        if fraction is not None and not 0.0 < fraction <= 1.0:
            raise InputError(f"--fraction = {fraction!r} is out of range: must be in (0, 1]")
        options = {"world": world, "start": start, "robots": robots, "seed": seed}
        scenario = build_scenario(None, options, list(sets), None)
        result, cached = scenario_bound(scenario, fraction, cache)
        assert result is not None  # computed when not cached
    except InputError as exc:
        raise fail(str(exc)) from None
    from rich.markup import escape  # the labels hold units in brackets

    summary = table("part", "value", title=f"{scenario.world} {scenario.start}, "
                    f"{scenario.robots} robots, {result.fraction:g} of "
                    f"{result.explorable_cells} explorable cells")
    summary.add_row(escape("lower bound [s]"), f"{result.lower_bound_s:.1f}")
    summary.add_row(escape("lower bound distance [m]"), f"{result.lower_bound_m:.2f}")
    summary.add_row(escape("estimate (cover + tour) [s]"), f"{result.estimate_s:.1f}")
    summary.add_row(escape("cover size [viewpoints]"), str(result.cover_size))
    for number, length in enumerate(result.route_lengths_m, start=1):
        summary.add_row(escape(f"robot {number} tour [m]"), f"{length:.2f} ({len(result.routes[number - 1])} "
                        "viewpoints)")
    summary.add_row(escape("tour"), "optimal for the cover" if result.tour_exact else "heuristic")
    summary.add_row(escape("compute time [s]"), f"{result.compute_s:.1f}" + (" (cached)" if cached else ""))
    print_table(summary)
