"""Every registered strategy passes the shipped conformance check (contract and determinism)."""

from __future__ import annotations

import pytest

from mrexplore.experiments.conformance import ConformanceError, check_strategy
from mrexplore.strategies import known_names, make_strategy


@pytest.mark.slow
@pytest.mark.parametrize("name", known_names())
def test_conformance(name):
    metrics = check_strategy(name)
    assert metrics["stop_reason"] != "error"


def test_conformance_catches_a_global_rng():
    import random

    class Random:
        rate_hz = 1.0

        def reset(self, team, rng):
            self.team = team

        def decide(self, obs):
            x0, x1, y0, y1 = obs.spec.bounds
            return {0: (random.uniform(x0 + 1, x1 - 1), random.uniform(y0 + 1, y1 - 1))}

    with pytest.raises(ConformanceError, match="same seed"):
        check_strategy(Random, max_time=20.0)


def test_conformance_catches_a_goal_off_the_map():
    class Off:
        rate_hz = 1.0

        def reset(self, team, rng):
            pass

        def decide(self, obs):
            return {0: (1e6, 0.0)}

    with pytest.raises(ConformanceError, match="off the map"):
        check_strategy(Off, max_time=5.0)


def test_unknown_parameter_has_a_suggestion():
    with pytest.raises(ValueError, match="did you mean 'c_weight'"):
        make_strategy("cfe", {"c_wieght": 1.0})
