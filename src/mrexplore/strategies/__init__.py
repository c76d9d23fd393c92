"""Strategy registry: a plain dict from name to :class:`StrategySpec`.

A user strategy is one file and one registration::

    from mrexplore.strategies import StrategySpec, register
    register(StrategySpec("mine", "my coordination idea", MyParams, MyStrategy))

``factory(params)`` must return a fresh :class:`~mrexplore.strategies.base.Strategy`. The command
line finds such a file with ``--plugin FILE.py``, which also puts it on ``MREXPLORE_PLUGINS``
(paths separated by ``os.pathsep``) so that batch worker processes load it too.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from pathlib import Path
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
    "all_specs",
    "get_spec",
    "known_names",
    "load_plugin",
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

# Built-in strategies register themselves when first asked for, so a run imports only the
# strategy it uses (a strategy may pull in heavy dependencies).
_BUILTIN_MODULES = {"nearest": "nearest", "cfe": "cfe", "cfe-thesis": "cfe", "rrt": "rrt"}


def register(spec: StrategySpec) -> StrategySpec:
    """Add ``spec`` to the registry (a later registration of the same name replaces it)."""
    REGISTRY[spec.name] = spec
    return spec


def _load_builtin(module_name: str) -> None:
    import importlib

    module = importlib.import_module(f"mrexplore.strategies.{module_name}")
    module.register_all(register)


def known_names() -> list[str]:
    """Every strategy name: the built-ins, the plugins and whatever was registered."""
    _load_env_plugins()
    return sorted(set(_BUILTIN_MODULES) | set(REGISTRY))


def all_specs() -> dict[str, StrategySpec]:
    """Every strategy, importing the built-ins that were not loaded yet."""
    for module_name in sorted(set(_BUILTIN_MODULES.values())):
        _load_builtin(module_name)
    return dict(REGISTRY)


PLUGINS_ENV = "MREXPLORE_PLUGINS"
_loaded_plugins: set[str] = set()


def load_plugin(path: str | os.PathLike) -> None:
    """Import a strategy file (it registers itself); each file is imported once."""
    import importlib.util

    file = Path(path).resolve()
    if str(file) in _loaded_plugins:
        return
    if not file.is_file():
        raise ParameterError(f"strategy plugin not found: {path}")
    spec = importlib.util.spec_from_file_location(f"mrexplore_plugin_{file.stem}", file)
    if spec is None or spec.loader is None:
        raise ParameterError(f"strategy plugin {path} is not a Python file")
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as exc:
        raise ParameterError(f"strategy plugin {path} failed to import: "
                             f"{type(exc).__name__}: {exc}") from None
    _loaded_plugins.add(str(file))


def _load_env_plugins() -> None:
    for item in os.environ.get(PLUGINS_ENV, "").split(os.pathsep):
        if item.strip():
            load_plugin(item.strip())


def get_spec(name: str) -> StrategySpec:
    if name not in REGISTRY and name in _BUILTIN_MODULES:
        _load_builtin(_BUILTIN_MODULES[name])
    if name not in REGISTRY:
        _load_env_plugins()
    try:
        return REGISTRY[name]
    except KeyError:
        names = known_names()
        raise ParameterError(
            f"unknown strategy '{name}'{did_you_mean(name, names)}; known: {', '.join(names)}"
        ) from None


def strategy_params(name: str, overrides: dict[str, Any] | None = None):
    """The parameter dataclass of strategy ``name`` with its preset and ``overrides`` applied."""
    spec = get_spec(name)
    params = replace_checked(spec.params_cls(), dict(spec.preset), name)
    return replace_checked(params, overrides or {}, name)


def make_strategy(name: str, overrides: dict[str, Any] | None = None) -> Strategy:
    """A fresh strategy ``name`` with parameter ``overrides`` (checked, with "did you mean")."""
    return get_spec(name).factory(strategy_params(name, overrides))
