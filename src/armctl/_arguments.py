"""The checks of the public functions' arguments: a wrong type is one :class:`InputError` line.

Python would raise a ``TypeError`` from deep inside (or, for a string where a list of
strings belongs, iterate it character by character); these checks name the function, the
argument, what it takes and what it got, before anything runs.
"""

import math
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from ._safe_eval import shown_value
from .errors import InputError


def _got(value: Any) -> str:
    """``str 'abc'``, ``float 1.5``, ``list``: what a value is, briefly and on one line."""
    kind = type(value).__name__
    if isinstance(value, str | bytes | int | float | bool) or value is None:
        return f"{kind} {shown_value(value)}"
    return kind


def path_arg(fn: str, name: str, value: Any, *, optional: bool = False) -> Path | None:
    """A folder or file argument: a ``str`` or ``os.PathLike`` (or None if ``optional``)."""
    if value is None and optional:
        return None
    if isinstance(value, str | os.PathLike) and not isinstance(value, bytes):
        text = os.fspath(value)
        if isinstance(text, str) and text and "\0" not in text:
            return Path(text)
    raise InputError(
        f"{fn}: {name} must be a folder path (a str or pathlib.Path), got {_got(value)}"
    )


def bool_arg(fn: str, name: str, value: Any) -> bool:
    """``True`` or ``False`` (not 0, 1 or "yes")."""
    if not isinstance(value, bool):
        raise InputError(f"{fn}: {name} must be True or False, got {_got(value)}")
    return value


def int_arg(fn: str, name: str, value: Any, *, minimum: int | None = None,
            optional: bool = False) -> int | None:  # fmt: skip
    """A whole number (not a bool, not a float), at least ``minimum``."""
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(f"{fn}: {name} must be a whole number, got {_got(value)}")
    if minimum is not None and value < minimum:
        raise InputError(f"{fn}: {name} must be at least {minimum}, got {value}")
    return value


def number_arg(fn: str, name: str, value: Any, *, positive: bool = False,
               nonnegative: bool = False) -> float:  # fmt: skip
    """A finite real number (int or float, not a bool), positive if asked."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{fn}: {name} must be a number, got {_got(value)}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{fn}: {name} must be finite, got {value}")
    if positive and not v > 0:
        raise InputError(f"{fn}: {name} must be positive, got {value}")
    if nonnegative and v < 0:
        raise InputError(f"{fn}: {name} must be non-negative, got {value}")
    return v


def choice_arg(fn: str, name: str, value: Any, choices: Iterable[str]) -> str:
    """One of ``choices`` (a string)."""
    choices = tuple(choices)
    if not isinstance(value, str) or value not in choices:
        raise InputError(f"{fn}: {name} must be one of {', '.join(choices)}, got {_got(value)}")
    return value


def overrides_arg(fn: str, value: Any) -> list[str]:
    """``overrides``: a list (or tuple) of ``"section.key=value"`` strings, or None."""
    if value is None:
        return []
    if isinstance(value, str | bytes):
        raise InputError(
            f"{fn}: overrides must be a list of 'section.key=value' strings, got one string "
            f"{shown_value(value)} (write [{shown_value(value)}])"
        )
    if isinstance(value, Mapping) or not isinstance(value, Iterable):
        raise InputError(
            f"{fn}: overrides must be a list of 'section.key=value' strings, got {_got(value)}"
        )
    value = list(value)
    for item in value:
        if not isinstance(item, str):
            raise InputError(
                f"{fn}: overrides must be a list of 'section.key=value' strings; an entry is "
                f"{_got(item)}"
            )
    return value
