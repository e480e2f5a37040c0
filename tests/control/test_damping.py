import math

import numpy as np
import pytest

from drrac_gym.control import (
    ConstantDamping,
    LinWuDamping,
    NakamuraDamping,
    as_damping,
)

SIGMAS = np.linspace(0.0, 1.0, 2001)


@pytest.mark.parametrize(
    ("sigma", "expected"),
    [(0.0, 0.02), (0.02, 0.02), (0.08, 0.02 * math.exp(-1250 * 0.06**2))],
)
def test_lin_wu_knots(sigma, expected):
    assert LinWuDamping()(sigma) == pytest.approx(expected, rel=1e-12)


def test_lin_wu_knot_value_is_e_minus_4_5():
    assert LinWuDamping()(0.08) == pytest.approx(0.02 * math.exp(-4.5), rel=1e-12)


@pytest.mark.parametrize(
    ("sigma", "expected"),
    [(0.0, 0.02), (0.02, 0.02 * math.sqrt(0.75)), (0.04, 0.0), (1.0, 0.0)],
)
def test_nakamura_knots(sigma, expected):
    assert NakamuraDamping()(sigma) == pytest.approx(expected, rel=1e-12, abs=0.0)


def test_constant():
    assert ConstantDamping(0.03)(0.0) == ConstantDamping(0.03)(5.0) == 0.03


@pytest.mark.parametrize(
    "schedule",
    [LinWuDamping(), NakamuraDamping(), ConstantDamping(0.01), LinWuDamping(0.1, 0.0, 10)],
)
def test_monotone_non_increasing_and_non_negative(schedule):
    rho = np.array([schedule(float(s)) for s in SIGMAS])
    assert np.all(rho >= 0.0)
    assert np.all(np.diff(rho) <= 0.0)


@pytest.mark.parametrize(
    ("cls", "kwargs", "name"),
    [
        (LinWuDamping, {"rho_max": -1.0}, "rho_max"),
        (LinWuDamping, {"rho_max": math.nan}, "rho_max"),
        (LinWuDamping, {"sigma_0": math.inf}, "sigma_0"),
        (LinWuDamping, {"k": 0.0}, "k"),
        (LinWuDamping, {"k": -5.0}, "k"),
        (ConstantDamping, {"rho": -0.1}, "rho"),
        (NakamuraDamping, {"rho_0": -0.1}, "rho_0"),
        (NakamuraDamping, {"epsilon": 0.0}, "epsilon"),
    ],
)
def test_bad_parameters_raise_naming_them(cls, kwargs, name):
    with pytest.raises(ValueError, match=rf"{cls.__name__}: {name} must be a finite number"):
        cls(**kwargs)


def test_schedules_are_frozen():
    with pytest.raises(AttributeError):
        LinWuDamping().rho_max = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("value", [0, 0.02, np.float64(0.5)])
def test_as_damping_number_is_constant(value):
    schedule = as_damping(value)
    assert isinstance(schedule, ConstantDamping)
    assert schedule(0.3) == float(value)


def test_as_damping_passes_callables_through():
    schedule = LinWuDamping()
    assert as_damping(schedule) is schedule

    def fn(s: float) -> float:
        return 0.0

    assert as_damping(fn) is fn


@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf])
def test_as_damping_bad_number(value):
    with pytest.raises(ValueError, match="damping"):
        as_damping(value)


@pytest.mark.parametrize("value", [True, "0.02", None, [0.02]])
def test_as_damping_bad_type(value):
    with pytest.raises(TypeError, match="damping"):
        as_damping(value)


def _raises(sigma):
    raise RuntimeError("no")


@pytest.mark.parametrize("value, error", [
    (LinWuDamping, TypeError),  # the class, not an instance
    (lambda sigma: None, TypeError), (lambda sigma: "0.02", TypeError), (_raises, TypeError),
    (lambda sigma: -0.01, ValueError), (lambda sigma: math.nan, ValueError),
])
def test_as_damping_checks_what_a_callable_returns(value, error):
    with pytest.raises(error, match="damping"):
        as_damping(value)
