"""Strategy registry: one mapping from name to :class:`StrategySpec`, or to a lazy entry point.

A user strategy is one file and one registration::

    from mrexplore.strategies import StrategySpec, register
    register(StrategySpec("mine", "my coordination idea", MyParams, MyStrategy))

``factory(params)`` must return a fresh :class:`~mrexplore.strategies.base.Strategy`. The built-in
strategies are entry points ``"module:attribute"`` in the same mapping, imported the first time
their name is asked for, so a run imports only the strategy it uses. The command line finds a
plugin file with ``--plugin FILE.py``, which also puts it on ``MREXPLORE_PLUGINS`` (paths separated
by ``os.pathsep``) so that batch worker processes load it too.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path
from typing import Any

from mrexplore.params import ParameterError, did_you_mean, replace_checked
from mrexplore.strategies.base import (
    HOOKS,
    GoalStatus,
    Observation,
    Strategy,
    StrategySpec,
    TeamInfo,
)

__all__ = [
    "HOOKS",
    "PLUGINS_ENV",
    "REGISTRY",
    "GoalStatus",
    "Observation",
    "Strategy",
    "StrategySpec",
    "TeamInfo",
    "all_specs",
    "get_spec",
    "known_names",
    "load_plugin",
    "make_strategy",
    "register",
    "strategy_params",
]

# name -> a registered spec, or the "module:attribute" entry point of a built-in one
REGISTRY: dict[str, StrategySpec | str] = {
    "nearest": "mrexplore.strategies.nearest:SPEC",
    "cfe": "mrexplore.strategies.cfe.strategy:SPEC",
    "cfe-thesis": "mrexplore.strategies.cfe.strategy:THESIS_SPEC",
    "rrt": "mrexplore.strategies.rrt.strategy:SPEC",
}


def register(spec: StrategySpec) -> StrategySpec:
    """Add ``spec`` to the registry (a later registration of the same name replaces it)."""
    REGISTRY[spec.name] = spec
    return spec


def _resolve(name: str) -> StrategySpec:
    entry = REGISTRY[name]
    if isinstance(entry, str):
        module_name, attribute = entry.split(":")
        entry = getattr(importlib.import_module(module_name), attribute)
        assert isinstance(entry, StrategySpec) and entry.name == name, entry
        REGISTRY[name] = entry
    return entry


def known_names() -> list[str]:
    """Every strategy name: the built-ins, the plugins and whatever was registered."""
    _load_env_plugins()
    return sorted(REGISTRY)


def all_specs() -> dict[str, StrategySpec]:
    """Every strategy, importing the built-ins that were not loaded yet."""
    return {name: _resolve(name) for name in known_names()}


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
    if name not in REGISTRY:
        _load_env_plugins()
    if name not in REGISTRY:
        names = known_names()
        raise ParameterError(
            f"unknown strategy '{name}'{did_you_mean(name, names)}; known: {', '.join(names)}"
        )
    return _resolve(name)


def strategy_params(name: str, overrides: dict[str, Any] | None = None):
    """The parameter dataclass of strategy ``name`` with its preset and ``overrides`` applied."""
    spec = get_spec(name)
    params = replace_checked(spec.params_cls(), dict(spec.preset), name)
    return replace_checked(params, overrides or {}, name)


def make_strategy(name: str, overrides: dict[str, Any] | None = None) -> Strategy:
    """A fresh strategy ``name`` with parameter ``overrides`` (checked, with "did you mean")."""
    return get_spec(name).factory(strategy_params(name, overrides))
