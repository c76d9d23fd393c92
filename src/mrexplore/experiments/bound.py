"""The exploration bound of a scenario (:mod:`mrexplore.sim.bound`), computed once and cached.

The cache holds one JSON file per scenario, named by a SHA-256 digest of everything the bound
reads: the truth grid and its geometry, the start poses, the model (radius, v_max, sensing range,
sensor offset, fraction), the planner's costmap parameters and the method's version and constants.
Any change to one of them is a new file; nothing is ever overwritten with a different result. The
cache lives in the user's cache folder (``$MREXPLORE_CACHE_DIR``, else
``$XDG_CACHE_HOME/mrexplore/bounds``, else ``~/.cache/mrexplore/bounds``), or wherever the caller
says (the report keeps one beside the batch's output).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from pathlib import Path

from mrexplore.config import Scenario
from mrexplore.io.atomic import atomic_write_json
from mrexplore.sim import bound as method
from mrexplore.sim.bound import Bound, Model, exploration_bound
from mrexplore.world import load_world, resolve_starts


def default_cache_dir() -> Path:
    """Where bounds are cached unless the caller names a folder."""
    if os.environ.get("MREXPLORE_CACHE_DIR"):
        return Path(os.environ["MREXPLORE_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "mrexplore" / "bounds"


def bound_key(scenario: Scenario, fraction: float | None = None) -> tuple[str, dict]:
    """The cache digest of a scenario's bound and the readable inputs stored beside it.

    Raises:
        InputError, StartError: an unknown world, a bad map, or start poses that do not fit.
    """
    world = load_world(scenario.world)
    starts = resolve_starts(world, scenario.start, scenario.robots, scenario.robot.radius,
                            scenario.seed)
    truth = world.truth
    inputs = {
        "world": scenario.world, "start": scenario.start, "robots": scenario.robots,
        "starts": [list(p) for p in starts], "grid": dataclasses.asdict(truth.spec),
        "model": dataclasses.asdict(Model.of(scenario, fraction)),
        "nav": dataclasses.asdict(scenario.nav),
        "method": [method.METHOD_VERSION, method.LB_RAYS, method.COVER_RAYS, method.COVER_STRIDE_M],
    }
    digest = hashlib.sha256(json.dumps(inputs, sort_keys=True).encode())
    digest.update(truth.data.tobytes())
    return digest.hexdigest()[:24], inputs


def scenario_bound(scenario: Scenario, fraction: float | None = None,
                   cache_dir: str | Path | None = None, compute: bool = True
                   ) -> tuple[Bound | None, bool]:
    """The scenario's bound, from the cache or computed (and then cached).

    Args:
        scenario: the scenario (world, starts, team and parameters).
        fraction: share of the explorable cells (default ``scenario.sim.stop_at``).
        cache_dir: the cache folder (default :func:`default_cache_dir`).
        compute: compute a bound that is not cached; False: return None for it.

    Returns:
        ``(bound, cached)``: ``cached`` is True when it was read from the cache.
    """
    key, inputs = bound_key(scenario, fraction)
    path = Path(cache_dir if cache_dir is not None else default_cache_dir()) / f"bound_{key}.json"
    try:
        return Bound.from_dict(json.loads(path.read_text("utf-8"))["bound"]), True
    except (OSError, ValueError, KeyError, TypeError):
        pass  # no file, or a damaged one: compute again (and replace it atomically)
    if not compute:
        return None, False
    world = load_world(scenario.world)
    starts = tuple(resolve_starts(world, scenario.start, scenario.robots, scenario.robot.radius,
                                  scenario.seed))
    result = exploration_bound(world.truth, starts, scenario, fraction)
    atomic_write_json(path, {"inputs": inputs, "bound": result.to_dict()})
    return result, False
