"""Parameters as frozen dataclasses: help text, typed overrides, and "did you mean".

Every tunable number in mrexplore lives in a frozen dataclass field with its default in one place and
a help text in ``metadata["help"]`` (use :func:`param`). Overrides come from YAML files or from
``--set key=value`` and go through :func:`replace_checked`, which refuses unknown keys with a
suggestion and converts strings to the field's type.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from typing import Any, get_type_hints

from mrexplore.errors import InputError


class ParameterError(InputError):
    """A parameter name or value that cannot be used; the message names it."""


def param(default: Any, help: str) -> Any:  # noqa: A002 - mirrors argparse's name
    """A dataclass field with a default and a help text."""
    return dataclasses.field(default=default, metadata={"help": help})


def did_you_mean(name: str, choices) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices``, or an empty string."""
    close = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def field_names(cls) -> list[str]:
    return [f.name for f in dataclasses.fields(cls)]


def describe(obj_or_cls) -> list[tuple[str, Any, str]]:
    """``(name, default, help)`` of each field, in declaration order."""
    rows = []
    for f in dataclasses.fields(obj_or_cls):
        value = getattr(obj_or_cls, f.name) if not isinstance(obj_or_cls, type) else f.default
        rows.append((f.name, value, f.metadata.get("help", "")))
    return rows


def to_int(value: Any) -> int:
    """An exact int from an int, an integral float or a decimal string ("3", "3.0", "1e3").

    Raises:
        ValueError: for fractions, booleans and text that is not a number.
    """
    if isinstance(value, bool):
        raise ValueError("a boolean is not an int")
    if isinstance(value, int):
        return value
    if isinstance(value, str):
        text = value.strip()
        try:
            return int(text)  # exact, also beyond 2**53
        except ValueError:
            value = float(text)
    if isinstance(value, float) and value.is_integer():
        return int(value)
    raise ValueError(f"{value!r} is not a whole number")


def _convert(value: Any, target: Any, where: str) -> Any:
    """Convert ``value`` (often a string from the command line) to the annotated type."""
    text = value.strip() if isinstance(value, str) else None
    try:
        if target is bool:
            if isinstance(value, bool):
                return value
            if text is not None and text.lower() in ("true", "yes", "1", "on"):
                return True
            if text is not None and text.lower() in ("false", "no", "0", "off"):
                return False
            raise ValueError
        if target is int:
            if isinstance(value, bool):
                raise ValueError
            return to_int(value)
        if target is float:
            if isinstance(value, bool):
                raise ValueError
            result = float(value)
            if math.isnan(result):
                raise ValueError
            return result
        if target is str:
            return str(value)
    except (TypeError, ValueError):
        name = getattr(target, "__name__", str(target))
        raise ParameterError(f"{where}: {value!r} is not a valid {name}") from None
    return value


def replace_checked(obj, overrides: dict[str, Any], where: str = ""):
    """A copy of the frozen dataclass ``obj`` with ``overrides`` applied and checked.

    Raises:
        ParameterError: an unknown key (with a suggestion) or a value of the wrong type.
    """
    if not overrides:
        return obj
    hints = get_type_hints(type(obj))
    names = field_names(obj)
    changes = {}
    for key, value in overrides.items():
        label = f"{where}.{key}" if where else key
        if key not in names:
            raise ParameterError(f"unknown parameter '{label}'{did_you_mean(key, names)}")
        changes[key] = _convert(value, hints[key], label)
    return dataclasses.replace(obj, **changes)
