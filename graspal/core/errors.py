"""Errors from bad input, which the command reports in one line instead of a traceback."""

from __future__ import annotations

from typing import Any


class InputError(ValueError):
    """A config value or an input file is not what graspal expects; the message names it."""


class ConfigError(InputError):
    """A config value is missing, of the wrong type, out of range or unknown."""


def require(ok: bool, key: str, value: Any, expected: str) -> None:
    """Raise :class:`ConfigError` naming ``key``, ``value`` and what was ``expected`` unless ``ok``."""
    if not ok:
        raise ConfigError(f"{key}={value!r}: expected {expected}")
