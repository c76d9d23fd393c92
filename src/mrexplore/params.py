"""Parameters as frozen dataclasses: help text, typed overrides, and "did you mean".

Every tunable number in mrexplore lives in a frozen dataclass field with its default in one place and
a help text in ``metadata["help"]`` and its valid values in ``metadata["range"]`` (use
:func:`param`). Overrides come from YAML files or from ``--set key=value`` and go through
:func:`replace_checked`, which refuses unknown keys with a suggestion, converts strings to the
field's type and refuses values outside the field's :class:`Range` with one line naming the key,
the value and the range::

    lidar.beams = -5 is out of range: must be an integer >= 1
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
from typing import Any, get_type_hints

from mrexplore.errors import InputError


class ParameterError(InputError):
    """A parameter name or value that cannot be used; the message names it."""


@dataclasses.dataclass(frozen=True)
class Range:
    """The valid values of a parameter: bounds for a number, or a tuple of choices.

    ``gt`` / ``ge`` are the lower bound (open / closed), ``lt`` / ``le`` the upper one; a number
    must also be finite. ``choices`` lists every valid value (strings, or a few numbers).

    Examples:
        >>> Range(gt=0.0, le=1.0).text()
        'in (0, 1]'
        >>> Range(ge=1).text(), Range(choices=("own", "merged")).text()
        ('>= 1', "one of 'own', 'merged'")
        >>> Range(ge=0.0).contains(0.0), Range(gt=0.0).contains(0.0)
        (True, False)
    """

    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    choices: tuple[Any, ...] | None = None

    def __post_init__(self) -> None:
        if self.gt is not None and self.ge is not None or self.lt is not None and self.le is not None:
            raise ValueError("give one lower bound (gt or ge) and one upper bound (lt or le)")
        if self.choices is not None and self.bounds():
            raise ValueError("a range has bounds or choices, not both")

    def bounds(self) -> list[tuple[str, float]]:
        return [(op, b) for op, b in ((">", self.gt), (">=", self.ge), ("<", self.lt),
                                      ("<=", self.le)) if b is not None]

    def contains(self, value: Any) -> bool:
        if self.choices is not None:
            return value in self.choices and type(value) is not bool
        if not math.isfinite(value):
            return False
        return ((self.gt is None or value > self.gt) and (self.ge is None or value >= self.ge)
                and (self.lt is None or value < self.lt) and (self.le is None or value <= self.le))

    def text(self) -> str:
        """The valid values in a few characters: ``> 0``, ``in [0, 1]``, ``one of 'a', 'b'``."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        low = (self.gt, "(") if self.gt is not None else (self.ge, "[")
        high = (self.lt, ")") if self.lt is not None else (self.le, "]")
        if low[0] is not None and high[0] is not None:
            return f"in {low[1]}{low[0]:g}, {high[0]:g}{high[1]}"
        return " ".join(f"{op} {b:g}" for op, b in self.bounds())


def param(default: Any, help: str, *, gt: float | None = None,  # noqa: A002 - argparse's name
          ge: float | None = None, lt: float | None = None, le: float | None = None,
          choices: tuple[Any, ...] | None = None) -> Any:
    """A dataclass field with a default, a help text and (optionally) its valid range.

    Examples:
        ``param(0.3, "max forward speed [m/s] (max_vel_x)", gt=0.0)``;
        ``param("cell", "discount per unknown cell", choices=("cell", "area"))``.
    """
    metadata: dict[str, Any] = {"help": help}
    if any(b is not None for b in (gt, ge, lt, le, choices)):
        metadata["range"] = Range(gt=gt, ge=ge, lt=lt, le=le, choices=choices)
    return dataclasses.field(default=default, metadata=metadata)


def field_range(obj_or_cls, name: str) -> Range | None:
    """The :class:`Range` declared for field ``name``, or None."""
    for f in dataclasses.fields(obj_or_cls):
        if f.name == name:
            return f.metadata.get("range")
    raise KeyError(name)


def range_text(obj_or_cls, name: str) -> str:
    """The valid values of field ``name`` as one phrase (``an integer >= 1``, ``true or false``)."""
    hint = get_type_hints(obj_or_cls if isinstance(obj_or_cls, type) else type(obj_or_cls))[name]
    valid = field_range(obj_or_cls, name)
    if hint is bool:
        return "true or false"
    if valid is None:
        return {int: "an integer", float: "a number", str: "a text"}.get(hint, "any value")
    if valid.choices is not None:
        return valid.text()
    return f"{'an integer' if hint is int else 'a number'} {valid.text()}"


def check_range(obj_or_cls, name: str, value: Any, label: str) -> None:
    """Refuse ``value`` for field ``name`` when it lies outside the field's declared range.

    Raises:
        ParameterError: ``lidar.beams = -5 is out of range: must be an integer >= 1``.
    """
    valid = field_range(obj_or_cls, name)
    if valid is not None and not valid.contains(value):
        raise ParameterError(f"{label} = {value!r} is out of range: must be "
                             f"{range_text(obj_or_cls, name)}")


def check_ranges(obj, where: str = "") -> None:
    """Check every field value of the dataclass instance ``obj`` against its declared range."""
    for f in dataclasses.fields(obj):
        check_range(obj, f.name, getattr(obj, f.name), f"{where}.{f.name}" if where else f.name)


_UNIT = re.compile(r"\s*\[([^\]]+)\]")


def split_unit(help_text: str) -> tuple[str, str]:
    """``("m/s", "max forward speed (max_vel_x)")`` from ``"max forward speed [m/s] (max_vel_x)"``.

    The first bracketed part of a help text is its unit (the project's rule: units in brackets);
    a help text without one has the unit ``""``.
    """
    found = _UNIT.search(help_text)
    if found is None:
        return "", help_text
    meaning = (help_text[:found.start()] + help_text[found.end():]).strip()
    return found.group(1), re.sub(r"\s+([,;:)])", r"\1", meaning)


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
        ParameterError: an unknown key (with a suggestion), a value of the wrong type, or one
        outside the field's declared :class:`Range`.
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
        check_range(obj, key, changes[key], label)  # before replace: its __post_init__ runs then
    return dataclasses.replace(obj, **changes)
