"""examples/baselines.yaml: every shipped strategy on the four worlds, near and far."""

from __future__ import annotations

from pathlib import Path

from mrexplore.experiments.plan import load_plan
from mrexplore.strategies import all_specs


def test_the_baselines_experiment_runs_every_shipped_strategy():
    plan = load_plan(Path(__file__).parents[2] / "examples" / "baselines.yaml")
    # the shipped ones (other tests register their own); cfe-thesis is cfe with other values
    shipped = {name for name, spec in all_specs().items()
               if getattr(spec.factory, "__module__", "").startswith("mrexplore.strategies.")}
    assert set(plan.strategies) == shipped - {"cfe-thesis"}
    assert plan.worlds == ("blocks", "maze", "office", "warehouse") and plan.starts == ("near", "far")
    assert plan.robots == (3,) and plan.runs == 3
    assert len(plan.expand()) == 9 * 8 * 3
