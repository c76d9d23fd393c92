"""Strategy registry: one mapping from name to :class:`StrategySpec`, or to a lazy entry point.

A user strategy is one file and one registration::

    from mrexplore.strategies import StrategySpec, register
    register(StrategySpec("mine", "my coordination idea", MyParams, MyStrategy))

``factory(params)`` must return a fresh :class:`~mrexplore.strategies.base.Strategy`. The built-in
strategies are entry points ``"module:attribute"`` in the same mapping, imported the first time
their name is asked for, so a run imports only the strategy it uses. The command line finds a
plugin file with ``--plugin FILE.py``, which also puts it on ``MREXPLORE_PLUGINS`` (paths separated
by ``os.pathsep``) so that worker processes on this machine load it too. Workers that do not share
the file system (Dask) get the file's text with each task and load it with
:func:`load_plugin_source`.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import sys
import tempfile
import threading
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
    "load_plugin_source",
    "plugin_source",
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
    "greedy": "mrexplore.strategies.greedy:SPEC",
    "burgard": "mrexplore.strategies.burgard:SPEC",
    "minpos": "mrexplore.strategies.minpos:SPEC",
    "hungarian": "mrexplore.strategies.hungarian:SPEC",
    "mmpf": "mrexplore.strategies.mmpf:SPEC",
    "fplus": "mrexplore.strategies.fplus:SPEC",
}


# names registered while a plugin file is being imported (load_plugin collects them)
_registering: list[str] | None = None


def register(spec: StrategySpec) -> StrategySpec:
    """Add ``spec`` to the registry (a later registration of the same name replaces it)."""
    REGISTRY[spec.name] = spec
    if _registering is not None:
        _registering.append(spec.name)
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
_loaded_plugins: dict[str, tuple[str, ...]] = {}  # resolved path -> names it registered
_loaded_sources: dict[str, tuple[str, ...]] = {}  # sha256 of the text -> names it registered
_plugin_texts: dict[str, str] = {}  # resolved path -> the text that was imported
# a Dask worker runs tasks in threads: one import at a time, so names go to the right file
_plugin_lock = threading.RLock()


def load_plugin(path: str | os.PathLike) -> tuple[str, ...]:
    """Import a strategy file (it registers itself); returns the names it registered.

    Each file, and each file text, is imported once: loading it again (or a copy of it, as a
    worker does with :func:`load_plugin_source`) returns the names of the first import.

    Raises:
        ParameterError: the file is missing, is not Python, or raises while it is imported.
    """
    with _plugin_lock:
        return _load_plugin(path)


def _load_plugin(path: str | os.PathLike) -> tuple[str, ...]:
    global _registering
    file = Path(path).expanduser().resolve()
    if str(file) in _loaded_plugins:
        return _loaded_plugins[str(file)]
    if not file.is_file():
        raise ParameterError(f"strategy plugin not found: {path}")
    try:
        text = file.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"strategy plugin {path} cannot be read ({exc})") from None
    digest = hashlib.sha256(text.encode()).hexdigest()
    if digest in _loaded_sources:
        _loaded_plugins[str(file)] = _loaded_sources[digest]
        _plugin_texts[str(file)] = text
        return _loaded_sources[digest]
    name = f"mrexplore_plugin_{file.stem}_{digest[:12]}"
    spec = importlib.util.spec_from_file_location(name, file)
    if spec is None or spec.loader is None or file.suffix != ".py":
        raise ParameterError(f"strategy plugin {path} is not a Python file (*.py)")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses and pickle look classes up by their module
    outer, _registering = _registering, []
    try:
        exec(compile(text, str(file), "exec"), module.__dict__)  # the text read above, once
    except Exception as exc:
        del sys.modules[name]
        raise ParameterError(f"strategy plugin {path} failed to import: "
                             f"{type(exc).__name__}: {' '.join(str(exc).split())}") from None
    finally:
        names, _registering = tuple(dict.fromkeys(_registering)), outer
    _loaded_plugins[str(file)] = _loaded_sources[digest] = names
    _plugin_texts[str(file)] = text
    return names


def plugin_source(path: str | os.PathLike) -> tuple[str, str]:
    """``(file name, text)`` of a plugin file as it was imported (it is imported if it was not)."""
    load_plugin(path)
    file = Path(path).expanduser().resolve()
    return file.name, _plugin_texts[str(file)]


def load_plugin_source(file_name: str, text: str) -> tuple[str, ...]:
    """Import a plugin from its text (a worker's copy of :func:`plugin_source`); returns its names.

    The text is written to a private temporary folder named after its hash and imported from
    there, so tracebacks show the plugin's own lines; the same text is imported once per process.
    """
    digest = hashlib.sha256(text.encode()).hexdigest()
    with _plugin_lock:
        if digest in _loaded_sources:
            return _loaded_sources[digest]
    user = os.getuid() if hasattr(os, "getuid") else 0  # one folder per user: no shared writes
    folder = Path(tempfile.gettempdir()) / f"mrexplore-plugins-{user}" / digest[:16]
    folder.mkdir(parents=True, exist_ok=True, mode=0o700)
    file = folder / Path(file_name).name
    if not file.is_file() or file.read_text(encoding="utf-8") != text:
        temp = folder / f".{file.name}.{os.getpid()}.{threading.get_ident()}.tmp"
        temp.write_text(text, encoding="utf-8")
        os.replace(temp, file)  # another worker process may write the same file at once
    return load_plugin(file)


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
