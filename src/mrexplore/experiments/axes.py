"""Parameter axes of a batch: any ``--set`` key varied over a list of values.

An *axis* is a key that ``mrexplore params`` lists (``lidar.beams``, ``robot.acc_lin``, or a
strategy's ``cfe.c_weight``) with a list of values. Every value is parsed and checked exactly like
``--set key=value`` (the same conversion and range check, :func:`~mrexplore.experiments.settings
.apply_settings`), so ``lidar.beams=-5`` is refused as on the command line. A batch crosses its
axes with its built-in ones: ``worlds x starts x strategies x robots x axis 1 x axis 2 ... x runs``
(run ``r`` of every cell keeps seed ``seed + r - 1``, also across axis values: common random
numbers). World, start, strategy, team size and seed have their own keys and cannot be axes.

On the command line an axis is ``--axis key=v1,v2,...``; in experiment YAML a mapping::

    axes:
      lidar.beams: [180, 360, 720]
      robot: {acc_lin: [0.2, 0.4]}     # nested like settings
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

from mrexplore.config import SECTIONS, TOP_KEYS, Scenario
from mrexplore.experiments.settings import _unknown, apply_settings
from mrexplore.params import ParameterError, did_you_mean, field_names
from mrexplore.strategies import get_spec, known_names, strategy_params

__all__ = ["AxisValues", "axis_label", "axis_values", "check_axis_collisions", "combinations",
           "parse_axes", "parse_axis_options"]

# One axis value per axis, in the plan's axis order: ``(("lidar.beams", 180), ...)``
AxisValues = tuple[tuple[str, Any], ...]

# The keys a batch already varies, and the experiment keys (and options) that vary them
BUILTIN_AXES = {"world": "worlds", "worlds": "worlds", "start": "starts", "starts": "starts",
                "strategy": "strategies", "strategies": "strategies", "robots": "robots",
                "seed": "seed and runs", "seeds": "seed and runs", "runs": "seed and runs",
                "run": "seed and runs", "run_name": "the plan (it names every run folder)"}


def parse_axis_options(options: Sequence[str]) -> dict[str, list[str]]:
    """``["lidar.beams=180,360"]`` -> ``{"lidar.beams": ["180", "360"]}``.

    Raises:
        ParameterError: an item without ``=`` or without values, or a key given twice.
    """
    axes: dict[str, list[str]] = {}
    for item in options:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ParameterError(f"--axis expects key=value,value,..., got '{item}'")
        if key in axes:
            raise ParameterError(f"--axis '{key}' is given twice; list all its values in one "
                                 f"--axis {key}=...")
        values = [part.strip() for part in text.split(",")]
        if not any(values):
            raise ParameterError(f"--axis {key} lists no values (give {key}=value,value,...)")
        if not all(values):
            raise ParameterError(f"--axis {key}: an empty value in '{text}'")
        axes[key] = values
    return axes


def axis_values(raw: Any, key: str) -> list[Any]:
    """The values of axis ``key`` from experiment YAML: a list, a comma-separated text or one value.

    Raises:
        ParameterError: no values, or a value that is a list or mapping.
    """
    if isinstance(raw, str):
        raw = [part.strip() for part in raw.split(",") if part.strip()]
    elif not isinstance(raw, list | tuple):
        raw = [raw]
    if not raw:
        raise ParameterError(f"axis '{key}' lists no values")
    for value in raw:
        if value is None or isinstance(value, list | tuple | dict):
            raise ParameterError(f"axis '{key}': {value!r} is not a single value")
    return list(raw)


def _check_key(key: str, strategies: Sequence[str]) -> None:
    """Refuse a key that is no ``--set`` key, a built-in axis, or a strategy key that would not
    reach every run of the plan."""
    if key in BUILTIN_AXES:
        raise ParameterError(f"axis '{key}' duplicates a built-in axis of a batch: set it "
                             f"through the experiment's {BUILTIN_AXES[key]}")
    if key in TOP_KEYS:  # a top-level scenario key not covered above
        raise ParameterError(f"axis '{key}' cannot vary in a batch")
    if "." not in key:
        raise ParameterError(f"axis '{key}': name its section or strategy (for example "
                             f"'{strategies[0]}.{key}' or 'sim.{key}'; mrexplore params lists them)")
    head, name = key.split(".", 1)
    if head in SECTIONS:
        if name not in field_names(SECTIONS[head]):
            raise _unknown(head, name, strategies[0])
        return
    names = known_names()
    if head not in names:
        raise ParameterError(f"unknown section '{head}' in axis '{key}'"
                             f"{did_you_mean(head, [*SECTIONS, *names])}")
    if name not in field_names(get_spec(head).params_cls):
        raise _unknown(head, name, head)
    others = [s for s in strategies if get_spec(s).params_cls is not get_spec(head).params_cls]
    if others:
        raise ParameterError(f"axis '{key}' is a parameter of strategy '{head}', but the "
                             f"experiment also runs {', '.join(repr(s) for s in others)}: an axis "
                             "must reach every run (vary it in a batch of that strategy alone)")


def _typed(key: str, value: Any) -> Any:
    """``value`` of axis ``key`` converted and range-checked exactly as ``--set key=value``."""
    head, name = key.split(".", 1)
    if head in SECTIONS:
        scenario = apply_settings(Scenario(), {key: value})
        return getattr(getattr(scenario, head), name)
    return getattr(strategy_params(head, {name: value}), name)


def axis_label(value: Any) -> str:
    """A file-name-safe form of an axis value: ``180``, ``0.2``, ``true``, ``own``."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return repr(value)  # repr is exact: two different floats never share a label
    return re.sub(r"[^A-Za-z0-9.+-]+", "-", str(value)).strip("-") or "x"


def _parse_axis(key: str, raw: Sequence[Any], strategies: Sequence[str]) -> tuple[Any, ...]:
    _check_key(key, strategies)
    values: list[Any] = []
    for item in raw:
        try:
            value = _typed(key, item)
        except ParameterError as exc:  # "lidar.beams = -5 is ..." -> "axis lidar.beams = -5 is ..."
            message = str(exc)
            message = message[len(key):] if message.startswith((f"{key} =", f"{key}:")) else f": {message}"
            raise ParameterError(f"axis {key}{message}") from None
        if isinstance(value, float) and not math.isfinite(value):
            raise ParameterError(f"axis {key}: {item!r} is not a finite number")
        if value in values:
            raise ParameterError(f"axis {key} lists the value {value!r} twice")
        values.append(value)
    labels = [axis_label(v) for v in values]
    if len(set(labels)) != len(labels):
        raise ParameterError(f"axis {key}: the values {values!r} give the same run folder names "
                             f"({labels}); choose values that differ in letters or digits")
    return tuple(values)


def parse_axes(raw: Mapping[str, Any], strategies: Sequence[str]) -> dict[str, tuple[Any, ...]]:
    """Every axis of a plan with typed, checked, distinct values, in the given order.

    Raises:
        ParameterError: an unknown or built-in key, a value of the wrong type or out of range, a
        value listed twice, a strategy key that would not reach every strategy of the plan.
    """
    return {key.strip(): _parse_axis(key.strip(), axis_values(values, key), strategies)
            for key, values in raw.items()}


def check_axis_collisions(axes: dict[str, Any], settings: dict[str, Any],
                          strategy_settings: dict[str, dict[str, Any]]) -> None:
    """Refuse an axis whose key is also a setting for every run or for one strategy's runs."""
    for key in axes:
        head, name = key.split(".", 1)
        if key in settings:
            raise ParameterError(f"'{key}' is both an axis and a setting; keep one of them")
        for strategy, chosen in strategy_settings.items():
            if key in chosen or (head == strategy and name in chosen):
                raise ParameterError(f"'{key}' is both an axis and a strategy_settings key of "
                                     f"'{strategy}'; keep one of them")


def combinations(axes: dict[str, tuple[Any, ...]]) -> list[AxisValues]:
    """Every combination of axis values, the last axis varying fastest (one empty one without
    axes)."""
    keys = list(axes)
    return [tuple(zip(keys, values, strict=True)) for values in itertools.product(*axes.values())]
