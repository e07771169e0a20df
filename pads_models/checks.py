"""How the library's configuration dataclasses check themselves (``__post_init__``): a value
that the study schema would refuse is refused here too, naming the field, so the API and the
command line accept the same things."""

from __future__ import annotations

import math


def number(name: str, value) -> float:
    """A finite real number (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return float(value)


def positive(name: str, value) -> float:
    if not number(name, value) > 0:
        raise ValueError(f"{name}: expected a positive number, got {value!r}")
    return value


def non_negative(name: str, value) -> float:
    if number(name, value) < 0:
        raise ValueError(f"{name}: expected a non-negative number, got {value!r}")
    return value


def between(name: str, value, low: float, high: float) -> float:
    if not low <= number(name, value) <= high:
        raise ValueError(f"{name}: expected a number from {low:g} to {high:g}, got {value!r}")
    return value


def whole(name: str, value, low: int = 0, high: int | None = None) -> int:
    if (
        isinstance(value, bool)
        or not isinstance(value, int)
        or value < low
        or (high is not None and value > high)
    ):
        span = f"from {low} to {high}" if high is not None else f"of at least {low}"
        raise ValueError(f"{name}: expected a whole number {span}, got {value!r}")
    return value


def choice(name: str, value, choices) -> str:
    if value not in choices:
        raise ValueError(f"{name}: expected one of {', '.join(map(str, choices))}, got {value!r}")
    return value


def vector(name: str, value, n: int = 3) -> tuple:
    try:
        items = tuple(value)
    except TypeError:
        raise ValueError(f"{name}: expected {n} numbers, got {value!r}") from None
    if len(items) != n:
        raise ValueError(f"{name}: expected {n} numbers, got {len(items)}")
    for i, v in enumerate(items):
        number(f"{name}[{i}]", v)
    return items


def fields(obj, rule, *names: str) -> None:
    """Apply one rule (``positive``, ``non_negative``, ...) to several fields of ``obj``."""
    for name in names:
        rule(name, getattr(obj, name))
