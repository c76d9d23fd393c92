"""A conformance check that any strategy can be run against.

    from mrexplore.experiments.conformance import check_strategy
    check_strategy("mine")             # a registered name
    check_strategy(lambda: Mine(...))  # or a factory

or from the command line, ``mrexplore check mine.py`` (every strategy the file registers).

It runs the strategy in the real simulator on a small built-in scenario twice with the same seed and
once with another, and checks the contract of :mod:`mrexplore.strategies.base`: a positive
``rate_hz``; ``decide`` returns a dict from robot index to a point on the map or None; the run ends
with a stop reason other than ``error``; the same seed gives the same goals and metrics. It raises
:class:`ConformanceError` naming the first broken rule.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

from mrexplore.config import Scenario, SimConfig
from mrexplore.evaluation.record import MACHINE_DEPENDENT
from mrexplore.sim.loop import Simulation
from mrexplore.strategies import make_strategy
from mrexplore.strategies.base import Observation, Strategy, TeamInfo
from mrexplore.strategies.wrappers import StrategyWrapper


class ConformanceError(AssertionError):
    """A strategy broke the contract; the message says how."""


class _Recorder(StrategyWrapper):
    """Wraps a strategy, checks every answer and records the goals it sent."""

    def __init__(self, inner: Strategy):
        super().__init__(inner)
        self.goals: list[tuple[float, int, tuple[float, float] | None]] = []
        self.team: TeamInfo | None = None

    def reset(self, team: TeamInfo, rng) -> None:
        self.team = team
        super().reset(team, rng)

    def decide(self, obs: Observation):
        answer = self.inner.decide(obs)
        if not isinstance(answer, dict):
            raise ConformanceError(f"decide() returned {type(answer).__name__}, not a dict")
        for index, goal in sorted(answer.items(), key=lambda kv: kv[0]):
            if not isinstance(index, int) or not 0 <= index < len(obs.poses):
                raise ConformanceError(f"decide() returned a goal for robot {index!r}")
            if goal is None:
                self.goals.append((obs.time, index, None))
                continue
            x, y = float(goal[0]), float(goal[1])
            if not (math.isfinite(x) and math.isfinite(y) and obs.spec.contains_point(x, y)):
                raise ConformanceError(f"decide() sent robot {index} to ({x}, {y}), off the map")
            self.goals.append((obs.time, index, (x, y)))
        return answer


def _run(factory: Callable[[], Strategy], scenario: Scenario) -> tuple[dict, list]:
    strategy = factory()
    rate = getattr(strategy, "rate_hz", None)
    if not isinstance(rate, int | float) or not rate > 0:
        raise ConformanceError(f"rate_hz must be a positive number, got {rate!r}")
    recorder = _Recorder(strategy)
    result = Simulation(scenario, strategy=recorder).run()
    return result.metrics, recorder.goals


def check_strategy(strategy: str | Callable[[], Strategy], world: str = "warehouse",
                   max_time: float = 60.0) -> dict:
    """Run the contract checks; returns the metrics of the first run.

    Args:
        strategy: a registered name, or a zero-argument factory of fresh strategies.
        world: a built-in world or map file for the runs (small and quick by default).
        max_time: simulated seconds per run.
    """
    if isinstance(strategy, str):
        name = strategy

        def factory() -> Strategy:
            return make_strategy(name)
    else:
        name, factory = getattr(strategy, "__name__", "strategy"), strategy
    scenario = Scenario(world=world, start="near", strategy=name, seed=7,
                        sim=SimConfig(max_time=max_time))
    first, goals = _run(factory, scenario)
    if first["stop_reason"] == "error":
        raise ConformanceError(f"the run ended in an error: {first['error']}")
    if not goals:
        raise ConformanceError("the strategy never sent a goal")
    again, goals_again = _run(factory, scenario)
    if goals_again != goals:
        raise ConformanceError("the same seed gave different goals: is a global RNG in use?")
    if _headline(again) != _headline(first):
        raise ConformanceError("the same seed gave different metrics")
    _run(factory, dataclasses.replace(scenario, seed=8))
    return first


def _headline(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if k not in MACHINE_DEPENDENT}
