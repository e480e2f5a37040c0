import math

import numpy as np
import pytest

from drrac_gym.control import (
    LAW_NAMES,
    ConstantDamping,
    LinWuDamping,
    ResolvedAccelerationController,
    darac_acceleration,
    drrac_acceleration,
    rac_acceleration,
    wampler_leifer_acceleration,
)

DT = 0.003


@pytest.fixture
def problem():
    rng = np.random.default_rng(7)
    U, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    V, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    J = (U * np.array([1.2, 0.4, 0.03])) @ V.T
    return J, rng.standard_normal(3), rng.standard_normal(3)


C_MATRIX = np.diag([16.0, 20.0, 30.0])

REFERENCE = {
    "rac": lambda J, a, qd, d: rac_acceleration(J, a),
    "darac": lambda J, a, qd, d: darac_acceleration(J, a, d),
    "drrac": lambda J, a, qd, d: drrac_acceleration(J, a, qd, d, DT),
    "wampler_leifer": lambda J, a, qd, d: wampler_leifer_acceleration(J, a, qd, d, C_MATRIX),
}


@pytest.mark.parametrize("law", LAW_NAMES)
@pytest.mark.parametrize("damping", [LinWuDamping(), 0.05], ids=["lin_wu", "float"])
def test_dispatch_equals_law_function(problem, law, damping):
    J, a, qd = problem
    ctrl = ResolvedAccelerationController(law, damping=damping, dt=DT, C=C_MATRIX)
    got = ctrl(J, a, qd)
    expected = REFERENCE[law](J, a, qd, damping)
    np.testing.assert_array_equal(got.qdd, expected.qdd)
    np.testing.assert_array_equal(got.sigma, expected.sigma)
    assert got.rho == expected.rho


def test_scalar_C(problem):
    J, a, qd = problem
    ctrl = ResolvedAccelerationController("wampler_leifer", damping=0.02, dt=DT, C=1.0 / DT)
    np.testing.assert_allclose(
        ctrl(J, a, qd).qdd, drrac_acceleration(J, a, qd, 0.02, DT).qdd, rtol=1e-12
    )


def test_defaults_and_attributes():
    ctrl = ResolvedAccelerationController("drrac")
    assert ctrl.law == "drrac"
    assert ctrl.damping == LinWuDamping()
    assert ctrl.dt == 0.005
    assert ResolvedAccelerationController("darac", damping=0.01).damping == ConstantDamping(0.01)
    with pytest.raises(AttributeError):
        ctrl.extra = 1  # __slots__


@pytest.mark.parametrize("law", ["DRRAC", "pinv", ""])
def test_unknown_law(law):
    with pytest.raises(ValueError, match=r"controller.*rac.*darac.*drrac.*wampler_leifer"):
        ResolvedAccelerationController(law)


@pytest.mark.parametrize("dt", [0.0, -0.005, math.nan, math.inf, True, "0.005"])
def test_bad_dt(dt):
    with pytest.raises(ValueError, match="control_period"):
        ResolvedAccelerationController("drrac", dt=dt)


def test_wampler_leifer_requires_C():
    with pytest.raises(ValueError, match="C"):
        ResolvedAccelerationController("wampler_leifer")


@pytest.mark.parametrize("C", [math.nan, np.ones((2, 3)), np.ones(3), [[1.0, math.inf], [0, 1]]])
def test_bad_C(C):
    with pytest.raises(ValueError, match="C must be"):
        ResolvedAccelerationController("wampler_leifer", C=C)


@pytest.mark.parametrize("damping", [-0.1, math.nan])
def test_bad_damping(damping):
    with pytest.raises(ValueError, match="damping"):
        ResolvedAccelerationController("darac", damping=damping)


def test_bad_damping_type():
    with pytest.raises(TypeError, match="damping"):
        ResolvedAccelerationController("darac", damping="lin_wu")
