"""Shared parameter checks: every check names the parameter and its allowed range."""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable

import numpy as np


class ParameterError(ValueError):
    """A parameter is outside its allowed range (raised before any work is done)."""


def real(name: str, value: float) -> float:
    """Return ``value`` as a float; only real numbers (not bools or strings) are accepted."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} must be a real number, got {value!r}")
    x = float(value)
    if math.isnan(x):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return x


def finite(name: str, value: float) -> float:
    """Return ``value`` as a float, rejecting NaN, ±inf and non-numbers."""
    x = real(name, value)
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return x


def positive(name: str, value: float, unit: str = "") -> float:
    """Finite and > 0."""
    x = finite(name, value)
    if x <= 0.0:
        raise ParameterError(f"{name} must be > 0{(' ' + unit) if unit else ''}, got {x!r}")
    return x


def in_open_interval(name: str, value: float, low: float, high: float) -> float:
    """Finite and in the open interval (low, high)."""
    x = finite(name, value)
    if not low < x < high:
        raise ParameterError(f"{name} must lie in ({low:g}, {high:g}), got {x!r}")
    return x


def temperature(name: str, value: float) -> float:
    """A thermodynamic temperature: finite and > 0 K."""
    x = finite(name, value)
    if x <= 0.0:
        raise ParameterError(f"{name} must be > 0 K (absolute temperature), got {x!r}")
    return x


def choice(name: str, value: str, allowed: Iterable[str]) -> str:
    """One of a fixed set of names."""
    options = tuple(allowed)
    if value not in options:
        raise ParameterError(f"unknown {name} {value!r}; allowed: {', '.join(options)}")
    return value


def integer_at_least(name: str, value: int, low: int) -> int:
    """An integer (not a bool) ≥ low."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ParameterError(f"{name} must be an integer >= {low}, got {value!r}")
    if value < low:
        raise ParameterError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def expansion_factor(alpha: float, t: float, t_ref: float, name: str = "temperature") -> float:
    """Check 1 + α(T − T_ref) > 0, i.e. α(T − T_ref) > −1, so a radius stays positive."""
    x = alpha * (t - t_ref)
    if not x > -1.0:
        raise ParameterError(
            f"{name}: alpha*(T - T_ref) must be > -1 (radius stays positive), got {x!r}"
        )
    return 1.0 + x
