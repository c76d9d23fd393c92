"""Settings: ``--set key=value`` items and scenario YAML files applied to a :class:`Scenario`.

A key is ``section.name`` for a simulator section (:data:`mrexplore.config.SECTIONS`), a top-level
scenario key (``world``, ``seed``, ...), or a strategy parameter: bare (``c_weight=3``, for the
scenario's strategy) or under the strategy's name (``cfe.c_weight=3``). Unknown keys are refused
with a "did you mean" that searches every section and suggests the full key
(``goal_tolerance`` -> ``nav.goal_tolerance``); values outside their declared range are refused
with one line naming the key, the value and the range.
"""

from __future__ import annotations

import dataclasses
import difflib
from pathlib import Path
from typing import Any

from mrexplore.config import SECTIONS, TOP_KEYS, Scenario
from mrexplore.errors import InputError
from mrexplore.params import ParameterError, did_you_mean, field_names, replace_checked
from mrexplore.strategies import get_spec, known_names, load_plugin, strategy_params
from mrexplore.world import parse_poses

PLUGINS_KEY = "plugins"


def _strategy_keys(strategy: str) -> list[str]:
    """``strategy.name`` for every parameter of ``strategy`` (none for an unknown strategy)."""
    try:
        return [f"{strategy}.{name}" for name in field_names(strategy_params(strategy))]
    except InputError:
        return []


def all_keys(strategy: str | None = None) -> list[str]:
    """Every settable key: top-level ones, ``section.name`` of every section, and ``strategy``'s."""
    keys = list(TOP_KEYS)
    keys += [f"{section}.{name}" for section, cls in SECTIONS.items() for name in field_names(cls)]
    return keys + (_strategy_keys(strategy) if strategy else [])


def suggest_key(name: str, strategy: str | None = None, prefer: str = "") -> str:
    """`` (did you mean 'nav.goal_tolerance'?)`` for a key that is unknown where it was given.

    Searches every section (and ``strategy``'s parameters): a key of that name elsewhere wins,
    else the closest name; among equals, one in section ``prefer``. Empty when nothing is close.
    """
    keys = all_keys(strategy)
    bare = {key: key.rsplit(".", 1)[-1] for key in keys}
    exact = [key for key, short in bare.items() if short == name]
    if not exact:
        close = difflib.get_close_matches(name, sorted(set(bare.values())), n=1, cutoff=0.6)
        exact = [key for key, short in bare.items() if close and short == close[0]]
    if not exact:
        return ""
    exact.sort(key=lambda key: not key.startswith(f"{prefer}."))
    return f" (did you mean '{exact[0]}'?)"


def _unknown(section: str, name: str, strategy: str | None) -> ParameterError:
    return ParameterError(f"unknown parameter '{section}.{name}'"
                          f"{suggest_key(name, strategy, prefer=section)}")


def _set_top(scenario: Scenario, key: str, value: Any) -> Scenario:
    if key in ("robots", "seed"):
        return replace_checked(scenario, {key: value})  # the type and the range (seed >= 0 ...)
    return dataclasses.replace(scenario, **{key: str(value)})  # type: ignore[arg-type]


def _check_same_strategy(key: str, named: str, strategy: str) -> None:
    """Refuse ``rrt.rate=...`` in a run of another strategy (``cfe.x`` reaches ``cfe-thesis``)."""
    if named != strategy and get_spec(named).params_cls is not get_spec(strategy).params_cls:
        raise ParameterError(f"'{key}' is a parameter of strategy '{named}', but the run uses "
                             f"strategy '{strategy}'")


def _team_of(start: Any) -> int | None:
    """The number of poses of an explicit start (``"x,y,yaw;..."``), None for near / far."""
    text = str(start).strip()
    return None if text.lower() in ("near", "far") else len(parse_poses(text))


def apply_settings(scenario: Scenario, settings: dict[str, Any]) -> Scenario:
    """Apply ``{"section.key": value}`` settings (and top-level keys) to ``scenario``.

    A key without a section that is not a top-level key is a parameter of the scenario's
    strategy (``c_weight=3``); ``cfe.c_weight=3`` names the strategy explicitly. Strategy keys are
    checked against the strategy's parameters by :func:`check_scenario`. A ``start`` of N explicit
    poses sets ``robots`` to N unless the same settings give ``robots``.

    Raises:
        ParameterError: an unknown section or key, or a value of the wrong type or out of range.
    """
    strategy_names = known_names()

    section_changes: dict[str, dict[str, Any]] = {}
    strategy_changes: dict[str, Any] = dict(scenario.strategy_params)
    named: dict[str, str] = {}  # strategy named in a key -> the key
    for raw_key, value in settings.items():
        key = raw_key.strip()
        if "." not in key:
            if key in TOP_KEYS:
                scenario = _set_top(scenario, key, value)
            else:
                strategy_changes[key] = value
            continue
        section, name = key.split(".", 1)
        if section in SECTIONS:
            if name not in field_names(SECTIONS[section]):
                raise _unknown(section, name, str(settings.get("strategy", scenario.strategy)))
            section_changes.setdefault(section, {})[name] = value
        elif section in strategy_names or section == "strategy":
            strategy_changes[name] = value
            if section != "strategy":
                named.setdefault(section, key)
        else:
            choices = list(SECTIONS) + strategy_names
            raise ParameterError(f"unknown section '{section}' in '{key}'"
                                 f"{did_you_mean(section, choices)}")
    for section, key in named.items():
        _check_same_strategy(key, section, scenario.strategy)
    given = {raw_key.strip() for raw_key in settings}
    if "start" in given and "robots" not in given:
        team = _team_of(scenario.start)
        if team is not None:
            scenario = dataclasses.replace(scenario, robots=team)
    changes: dict[str, Any] = {}
    for section, values in section_changes.items():
        changes[section] = replace_checked(getattr(scenario, section), values, section)
    changes["strategy_params"] = tuple(sorted(strategy_changes.items()))
    return dataclasses.replace(scenario, **changes)


def check_scenario(scenario: Scenario) -> Scenario:
    """Check everything a run will use before its first step; returns ``scenario``.

    Every value against its range and the rules between keys (:meth:`Scenario.check`), then the
    strategy and its parameters (an unknown one gets a "did you mean" over every section).

    Raises:
        ParameterError: one line naming the key, the value and what it must be.
    """
    scenario.check()
    overrides = scenario.strategy_overrides()
    known = field_names(strategy_params(scenario.strategy))  # refuses an unknown strategy
    for name in overrides:
        if name not in known:
            raise _unknown(scenario.strategy, name, scenario.strategy)
    strategy_params(scenario.strategy, overrides)
    return scenario


def parse_set_options(options: list[str]) -> dict[str, str]:
    """``["a.b=1", "c=x"]`` -> ``{"a.b": "1", "c": "x"}``; refuses items without ``=``."""
    settings: dict[str, str] = {}
    for item in options:
        if "=" not in item:
            raise ParameterError(f"--set expects key=value, got '{item}'")
        key, value = item.split("=", 1)
        if not key.strip():
            raise ParameterError(f"--set expects key=value, got '{item}'")
        settings[key.strip()] = value.strip()
    return settings


def flatten(mapping: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"nav": {"goal_tolerance": 0.3}}`` -> ``{"nav.goal_tolerance": 0.3}``.

    ``strategy_params`` and a mapping named after a strategy flatten to bare strategy keys.
    """
    flat: dict[str, Any] = {}
    for key, value in mapping.items():
        if isinstance(value, dict):
            inner = "" if key == "strategy_params" else f"{prefix}{key}."
            flat.update(flatten(value, inner))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def scenario_from_dict(data: dict[str, Any], base: Scenario | None = None) -> Scenario:
    """Build a scenario from a (YAML) mapping; unknown keys are refused."""
    if not isinstance(data, dict):
        raise ParameterError("a scenario file must hold a mapping of keys to values")
    return apply_settings(base or Scenario(), flatten(data))


def plugin_paths(value: Any, where: str, folder: Path) -> list[Path]:
    """The files of a ``plugins: [a.py, ...]`` key, relative paths taken from ``folder``."""
    if value is None:
        return []
    items = [value] if isinstance(value, str) else value
    if not isinstance(items, list | tuple) or not all(isinstance(v, str) for v in items):
        raise ParameterError(f"{where}: '{PLUGINS_KEY}' must be a list of Python files, got {value!r}")
    return [(folder / item).resolve() if not Path(item).is_absolute() else Path(item) for item in items]


def load_scenario(path: str | Path, base: Scenario | None = None) -> Scenario:
    """Read a scenario YAML file (same keys as :meth:`Scenario.to_dict`).

    A ``plugins: [mine.py]`` key (paths relative to the file) loads strategy files first, so the
    scenario may name their strategies.
    """
    path = Path(path)
    import yaml  # only map and scenario files need it

    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ParameterError(f"scenario file not found: {path}") from None
    except IsADirectoryError:
        raise ParameterError(f"scenario file {path} is a folder") from None
    except UnicodeDecodeError:
        raise ParameterError(f"scenario file {path} is not a text file") from None
    except yaml.YAMLError as exc:
        raise ParameterError(f"scenario file {path} is not valid YAML: "
                             f"{' '.join(str(exc).split())}") from None
    data = data or {}
    if isinstance(data, dict) and PLUGINS_KEY in data:
        data = dict(data)
        for plugin in plugin_paths(data.pop(PLUGINS_KEY), str(path), path.parent):
            load_plugin(plugin)
    return scenario_from_dict(data, base)
