"""Checks of constructor arguments and reset options: each bad value raises a ``ValueError`` (or
``TypeError`` for a wrong kind of value) whose message names the parameter and what is allowed."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np


def choice(name: str, value: Any, allowed: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}; got {value!r}")
    return value


def positive(name: str, value: Any, *, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value) or value < 0.0 or (value == 0.0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be a finite number {bound}, got {value!r}")
    return value


def positive_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


def fraction(name: str, value: Any) -> float:
    value = positive(name, value, allow_zero=True)
    if value > 1.0:
        raise ValueError(f"{name} must be in [0, 1], got {value!r}")
    return value


def gains(name: str, value: Any, size: int) -> np.ndarray:
    """A positive scalar or a per-axis array of ``size`` positive numbers → (size,) floats."""
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        value = np.full(size, float(value))
    arr = finite_vector(name, value, size)
    if np.any(arr <= 0.0):
        raise ValueError(f"{name} must be > 0 (a scalar or {size} per-axis values), got {arr.tolist()}")
    return arr


def finite_vector(name: str, value: Any, size: int) -> np.ndarray:
    """A finite float vector of shape (size,)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {size} finite numbers, got {value!r}")
    if arr.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def sampling_ratio(period_name: str, period: float, step_name: str, step: float) -> int:
    """How many ``step`` fit in ``period``; ``period`` must be an integer multiple of ``step``."""
    ratio = round(period / step)
    if ratio < 1 or abs(ratio * step - period) > 1e-9 * period:
        raise ValueError(
            f"{period_name} ({period:g} s) must be an integer multiple of {step_name} ({step:g} s)"
        )
    return ratio
