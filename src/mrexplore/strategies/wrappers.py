"""Strategy wrappers: a strategy around another one, like Gymnasium's ``Wrapper``.

A wrapper forwards the contract (``rate_hz``, ``reset``, ``decide``) to the strategy it wraps; a
subclass overrides what it changes (record the goals, check the answers, delay them, drop some).
The conformance check's recorder is one (:mod:`mrexplore.experiments.conformance`).
"""

from __future__ import annotations

import numpy as np

from mrexplore.grid import Point
from mrexplore.strategies.base import Observation, Strategy, TeamInfo


class StrategyWrapper:
    """Forwards everything to ``inner``; subclasses override ``reset`` / ``decide``."""

    def __init__(self, inner: Strategy):
        self.inner = inner
        self.rate_hz = inner.rate_hz

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        self.inner.reset(team, rng)

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        return self.inner.decide(obs)
