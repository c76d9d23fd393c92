"""Strategy registry: a plain dict from name to :class:`StrategySpec`.

A user strategy is one file and one registration::

    from mrexplore.strategies import StrategySpec, register
    register(StrategySpec("mine", "my coordination idea", MyParams, MyStrategy))

``factory(params)`` must return a fresh :class:`~mrexplore.strategies.base.Strategy`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from mrexplore.params import ParameterError, did_you_mean, replace_checked
from mrexplore.strategies.base import (
    DebugSink,
    GoalStatus,
    Observation,
    Strategy,
    TeamInfo,
)

__all__ = [
    "REGISTRY",
    "DebugSink",
    "GoalStatus",
    "Observation",
    "Strategy",
    "StrategySpec",
    "TeamInfo",
    "make_strategy",
    "register",
    "strategy_params",
]


@dataclasses.dataclass(frozen=True)
class StrategySpec:
    """A registered strategy.

    Attributes:
        name: what ``--strategy`` takes.
        summary: one line for ``mrexplore strategies``.
        params_cls: frozen dataclass of the strategy's parameters (fields made with ``param``).
        factory: ``factory(params) -> Strategy``.
        preset: parameter values that this name sets over the dataclass defaults
            (``cfe-thesis`` is ``cfe`` with the thesis' Appendix F values).
    """

    name: str
    summary: str
    params_cls: type
    factory: Callable[[Any], Strategy]
    preset: tuple[tuple[str, Any], ...] = ()


REGISTRY: dict[str, StrategySpec] = {}


def register(spec: StrategySpec) -> StrategySpec:
    """Add ``spec`` to the registry (a later registration of the same name replaces it)."""
    REGISTRY[spec.name] = spec
    return spec


def get_spec(name: str) -> StrategySpec:
    try:
        return REGISTRY[name]
    except KeyError:
        raise ParameterError(
            f"unknown strategy '{name}'{did_you_mean(name, REGISTRY)}; "
            f"known: {', '.join(sorted(REGISTRY))}"
        ) from None


def strategy_params(name: str, overrides: dict[str, Any] | None = None):
    """The parameter dataclass of strategy ``name`` with its preset and ``overrides`` applied."""
    spec = get_spec(name)
    params = replace_checked(spec.params_cls(), dict(spec.preset), name)
    return replace_checked(params, overrides or {}, name)


def make_strategy(name: str, overrides: dict[str, Any] | None = None) -> Strategy:
    """A fresh strategy ``name`` with parameter ``overrides`` (checked, with "did you mean")."""
    return get_spec(name).factory(strategy_params(name, overrides))


def _register_builtins() -> None:
    from mrexplore.strategies import cfe, nearest, rrt

    for module in (nearest, cfe, rrt):
        module.register_all(register)


_register_builtins()
