"""Argument checks, in one place: each bad value raises :class:`~drrac_gym.errors.InvalidArgumentError`
(a ``ValueError``) or, for a wrong kind of value, :class:`~drrac_gym.errors.ArgumentTypeError` (a
``TypeError``), with a message that names the parameter and what is allowed."""

from __future__ import annotations

import difflib
import inspect
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from drrac_gym.errors import ArgumentTypeError, InvalidArgumentError, UnknownArgumentError

#: Most physics steps per control tick (``control_period / physics_timestep``).
MAX_SUBSTEPS = 10_000


def keyword_arguments(cls: type) -> list[str]:
    """The keyword arguments of ``cls(...)``: the named parameters of every ``__init__`` along
    its MRO (a subclass passing ``**kwargs`` on to its base accepts the base's too)."""
    names: dict[str, None] = {}
    for klass in cls.__mro__:
        init = vars(klass).get("__init__")
        if init is None or klass is object:
            continue
        for name, p in inspect.signature(init).parameters.items():
            if name != "self" and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD):
                names[name] = None
    return list(names)


def no_unknown_kwargs(cls: type, unknown: Mapping[str, Any]) -> None:
    """``TypeError`` naming each unknown keyword argument of ``cls(...)``, with the closest known
    name when there is one (a misspelling; case is ignored), and the allowed names."""
    if not unknown:
        return
    allowed = keyword_arguments(cls)
    raise UnknownArgumentError(
        f"{cls.__name__} got unknown keyword argument(s) {unknown_names(unknown, allowed)}; "
        f"allowed: {', '.join(sorted(allowed))}"
    )


def unknown_names(names: Iterable[Any], allowed: Iterable[str]) -> str:
    """``'gaol' (did you mean 'goal'?), 'x'``: each unknown name quoted, with the closest allowed
    name when there is one (a misspelling; case is ignored)."""
    by_lower = {name.lower(): name for name in allowed}
    parts = []
    for name in names:
        close = difflib.get_close_matches(str(name).lower(), by_lower, n=1)
        parts.append(f"{name!r}" + (f" (did you mean {by_lower[close[0]]!r}?)" if close else ""))
    return ", ".join(parts)


def choice(name: str, value: Any, allowed: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise InvalidArgumentError(f"{name} must be one of {', '.join(map(repr, allowed))}; got {value!r}")
    return value


def positive(name: str, value: Any, *, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ArgumentTypeError(f"{name} must be a real number, got {type(value).__name__}")
    value = float(value)
    if not math.isfinite(value) or value < 0.0 or (value == 0.0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise InvalidArgumentError(f"{name} must be a finite number {bound}, got {value!r}")
    return value


def flag(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ArgumentTypeError(f"{name} must be True or False, got {type(value).__name__} {value!r}")
    return bool(value)


def positive_int(name: str, value: Any) -> int:
    return _integer_at_least(name, value, 1)


def non_negative_int(name: str, value: Any) -> int:
    return _integer_at_least(name, value, 0)


def integer_in(name: str, value: Any, low: int, high: int) -> int:
    """An integer in ``[low, high]``."""
    value = _integer_at_least(name, value, low)
    if value > high:
        raise InvalidArgumentError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    return value


def frequency(name: str, value: Any) -> int:
    """Timesteps between two events (evaluations, checkpoints): an integer >= 0, 0 for none."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value < 0:
        raise InvalidArgumentError(f"{name} must be an integer >= 0 (0: none), got {value!r}")
    return non_negative_int(name, value)


def _integer_at_least(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ArgumentTypeError(
            f"{name} must be an integer >= {low}, got {type(value).__name__} {value!r}"
        )
    if value < low:
        raise InvalidArgumentError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def seed(value: Any) -> int | None:
    """A reset seed: None or an integer >= 0 (NumPy integers too, which Gymnasium refuses)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ArgumentTypeError(f"seed must be None or an integer >= 0, got {type(value).__name__} {value!r}")
    if value < 0:
        raise InvalidArgumentError(f"seed must be None or an integer >= 0, got {value!r}")
    return int(value)


def fraction(name: str, value: Any) -> float:
    value = positive(name, value, allow_zero=True)
    if value > 1.0:
        raise InvalidArgumentError(f"{name} must be in [0, 1], got {value!r}")
    return value


def gains(name: str, value: Any, size: int) -> np.ndarray:
    """A positive scalar or a per-axis array of ``size`` positive numbers → (size,) floats."""
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        value = np.full(size, float(value))
    arr = finite_vector(name, value, size)
    if np.any(arr <= 0.0):
        raise InvalidArgumentError(f"{name} must be > 0 (a scalar or {size} per-axis values), got {arr.tolist()}")
    return arr


def finite_vector(name: str, value: Any, size: int) -> np.ndarray:
    """A finite float vector of shape (size,), from integers or floats (not strings, booleans,
    complex numbers or objects)."""
    return finite_array(name, value, (size,))


def finite_array(name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    """A finite float array of ``shape``, from integers or floats (not strings, booleans,
    complex numbers or objects)."""
    numbers = f"{shape[0]} finite numbers" if len(shape) == 1 else f"finite numbers of shape {shape}"
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.dtype.kind not in "iuf":
        raise InvalidArgumentError(f"{name} must be numeric: {numbers}, got {value!r}")
    arr = arr.astype(float)
    if arr.shape != tuple(shape):
        raise InvalidArgumentError(f"{name} must have shape {tuple(shape)}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidArgumentError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def finite_rows(name: str, value: Any, size: int) -> tuple[np.ndarray, bool]:
    """``size`` finite numbers, or a batch of them: (size,) or (batch, size) → (batch, size)
    floats, and whether one row was given."""
    arr = np.asarray(value) if not isinstance(value, str) else np.asarray([])
    if arr.ndim not in (1, 2) or arr.shape[-1] != size:
        raise InvalidArgumentError(
            f"{name} must have shape ({size},) or (batch, {size}), got shape {arr.shape}")
    if arr.dtype.kind not in "iuf":
        raise InvalidArgumentError(f"{name} must be numeric, got {arr.dtype} values")
    arr = arr.astype(float)
    if not np.all(np.isfinite(arr)):
        raise InvalidArgumentError(f"{name} must be finite")
    return arr.reshape(-1, size), arr.ndim == 1


def sampling_ratio(period_name: str, period: float, step_name: str, step: float) -> int:
    """How many ``step`` fit in ``period``: ``period`` must be an integer multiple of ``step``,
    at most :data:`MAX_SUBSTEPS` times."""
    ratio = period / step
    if not ratio <= MAX_SUBSTEPS:
        raise InvalidArgumentError(
            f"{period_name} ({period:g} s) must be at most {MAX_SUBSTEPS} times {step_name} "
            f"({step:g} s), got {ratio:g} times"
        )
    steps = round(ratio)
    if steps < 1 or abs(steps * step - period) > 1e-9 * period:
        raise InvalidArgumentError(
            f"{period_name} ({period:g} s) must be an integer multiple of {step_name} ({step:g} s)"
        )
    return steps


def camera(value: Any, names: Sequence[str]) -> str | int:
    """A camera of the model: one of its ``names``, its id (0 … len(names) − 1), or -1 for
    MuJoCo's free camera."""
    allowed = f"one of {', '.join(map(repr, names))}, an id 0..{len(names) - 1}, or -1 (free camera)"
    if isinstance(value, str):
        if value not in names:
            raise InvalidArgumentError(f"camera must be {allowed}; got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not (
        -1 <= value < len(names)
    ):
        raise InvalidArgumentError(f"camera must be {allowed}; got {value!r}")
    return int(value)
