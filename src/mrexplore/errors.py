"""Errors that are the user's input, not a bug: the CLI prints their message as one line."""

from __future__ import annotations


class InputError(ValueError):
    """Bad input (a map, a start pose, a parameter, a strategy name): the message names it."""


class MapError(InputError):
    """A map file that is missing, truncated or malformed."""


class StartError(InputError):
    """A start pose in a wall, off the map, or overlapping another robot."""


class StrategyError(RuntimeError):
    """A strategy that raised or returned an unusable goal during a run."""
