"""Settings: ``--set key=value`` items and scenario YAML files applied to a :class:`Scenario`.

A key is ``section.name`` for a simulator section (:data:`mrexplore.config.SECTIONS`), a top-level
scenario key (``world``, ``seed``, ...), or a strategy parameter: bare (``c_weight=3``, for the
scenario's strategy) or under the strategy's name (``cfe.c_weight=3``). Unknown keys are refused
with a "did you mean".
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from mrexplore.config import SECTIONS, TOP_KEYS, Scenario
from mrexplore.params import ParameterError, did_you_mean, replace_checked, to_int
from mrexplore.strategies import known_names


def _set_top(scenario: Scenario, key: str, value: Any) -> Scenario:
    if key in ("robots", "seed"):
        try:
            number = to_int(value)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError(f"{key}: {value!r} is not a valid int") from None
        if key == "robots" and number < 1:
            raise ParameterError(f"robots: need at least 1 robot, got {number}")
        return dataclasses.replace(scenario, **{key: number})  # type: ignore[arg-type]
    return dataclasses.replace(scenario, **{key: str(value)})  # type: ignore[arg-type]


def apply_settings(scenario: Scenario, settings: dict[str, Any]) -> Scenario:
    """Apply ``{"section.key": value}`` settings (and top-level keys) to ``scenario``.

    A key without a section that is not a top-level key is a parameter of the scenario's
    strategy (``c_weight=3``); ``cfe.c_weight=3`` names the strategy explicitly. Strategy keys are
    checked against the strategy's parameters when the strategy is built.

    Raises:
        ParameterError: an unknown section or key, or a value of the wrong type.
    """
    strategy_names = known_names()

    section_changes: dict[str, dict[str, Any]] = {}
    strategy_changes: dict[str, Any] = dict(scenario.strategy_params)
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
            section_changes.setdefault(section, {})[name] = value
        elif section in strategy_names or section == "strategy":
            strategy_changes[name] = value
        else:
            choices = list(SECTIONS) + strategy_names
            raise ParameterError(f"unknown section '{section}' in '{key}'"
                                 f"{did_you_mean(section, choices)}")
    changes: dict[str, Any] = {}
    for section, values in section_changes.items():
        changes[section] = replace_checked(getattr(scenario, section), values, section)
    changes["strategy_params"] = tuple(sorted(strategy_changes.items()))
    return dataclasses.replace(scenario, **changes)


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


def load_scenario(path: str | Path, base: Scenario | None = None) -> Scenario:
    """Read a scenario YAML file (same keys as :meth:`Scenario.to_dict`)."""
    path = Path(path)
    import yaml  # only map and scenario files need it

    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ParameterError(f"scenario file not found: {path}") from None
    except yaml.YAMLError as exc:
        raise ParameterError(f"scenario file {path} is not valid YAML: {exc}") from None
    return scenario_from_dict(data or {}, base)
