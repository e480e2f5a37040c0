"""Task command (eq. 6), speed constraint (eqs. 37-38), orientation error and energy (eqs. 29-31)."""

import math

import numpy as np
import pytest

from drrac_gym.control import (
    ORIENTATION_FORMS,
    lyapunov_function,
    orientation_energy,
    orientation_error,
    quat_conjugate,
    quat_multiply,
    task_acceleration,
)

F = {
    "theta": lambda t: t,
    "tan_half": lambda t: math.tan(t / 2),
    "sin": math.sin,
    "sin_half": lambda t: math.sin(t / 2),
}


@pytest.fixture
def rng():
    return np.random.default_rng(42)


@pytest.mark.parametrize("gains", ["scalar", "per_axis"])
def test_task_acceleration_eq6(rng, gains):
    e, xdot, jdqd, xd_d, xdd_d = rng.standard_normal((5, 6))
    kp, kd = (64.0, 16.0) if gains == "scalar" else (rng.uniform(1, 100, 6), rng.uniform(1, 20, 6))
    expected = xdd_d + kd * (xd_d - xdot) + kp * e - jdqd
    got = task_acceleration(e, xdot, jdqd, kp, kd, xd_d=xd_d, xdd_d=xdd_d)
    np.testing.assert_allclose(got, expected, rtol=1e-14)
    np.testing.assert_allclose(
        task_acceleration(e, xdot, jdqd, kp, kd), -kd * xdot + kp * e - jdqd, rtol=1e-14
    )


def implied_speed(a, xdot, jdqd, kd):
    """‖K_D⁻¹ K_P V e‖ recovered from a* = −K_D ẋ + V K_P e − J̇q̇ (eq. 37)."""
    return np.linalg.norm((a + kd * xdot + jdqd) / kd)


@pytest.mark.parametrize("gains", ["scalar", "per_axis"])
def test_speed_constraint_large_error_saturates_at_vmax(rng, gains):
    kp, kd = (
        (64.0, 16.0) if gains == "scalar" else (np.array([64.0, 30, 10]), np.array([16.0, 8, 4]))
    )
    e = np.array([0.25, -0.1, 0.3])
    xdot, jdqd = rng.standard_normal((2, 3))
    assert np.linalg.norm(kp / kd * e) > 0.1
    a = task_acceleration(e, xdot, jdqd, kp, kd, max_speed=0.1)
    assert implied_speed(a, xdot, jdqd, kd) == pytest.approx(0.1, rel=1e-12)
    direction = (a + kd * xdot + jdqd) / kp
    np.testing.assert_allclose(direction / np.linalg.norm(direction), e / np.linalg.norm(e))


def test_speed_constraint_scalar_matches_paper_formula(rng):
    kp, kd, vmax = 64.0, 16.0, 0.1
    e, xdot, jdqd = rng.standard_normal((3, 3))
    V = min(1.0, vmax / (kp / kd * np.linalg.norm(e)))
    expected = kd * (-xdot + kp / kd * V * e) - jdqd
    np.testing.assert_allclose(
        task_acceleration(e, xdot, jdqd, kp, kd, max_speed=vmax), expected, rtol=1e-13
    )


def test_speed_constraint_small_error_is_eq6(rng):
    e = np.array([0.001, -0.002, 0.0005])
    xdot, jdqd = rng.standard_normal((2, 3))
    a = task_acceleration(e, xdot, jdqd, 64.0, 16.0, max_speed=0.1)
    np.testing.assert_array_equal(a, task_acceleration(e, xdot, jdqd, 64.0, 16.0))


def test_speed_constraint_only_on_speed_rows(rng):
    e = np.array([0.5, 0.5, 0.5, 1.0, -1.0, 0.5])
    xdot, jdqd = rng.standard_normal((2, 6))
    a = task_acceleration(e, xdot, jdqd, 64.0, 16.0, max_speed=0.1, speed_rows=slice(0, 3))
    free = task_acceleration(e, xdot, jdqd, 64.0, 16.0)
    np.testing.assert_array_equal(a[3:], free[3:])
    assert implied_speed(a[:3], xdot[:3], jdqd[:3], 16.0) == pytest.approx(0.1, rel=1e-12)


def test_zero_error_with_speed_constraint_is_finite():
    a = task_acceleration(np.zeros(3), np.ones(3), np.zeros(3), 64.0, 16.0, max_speed=0.1)
    np.testing.assert_array_equal(a, -16.0 * np.ones(3))


# --- quaternions and orientation error -------------------------------------------------------


def axis_angle_quat(u, theta):
    return np.concatenate([[math.cos(theta / 2)], math.sin(theta / 2) * np.asarray(u)])


def quat_to_matrix(q):
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def rodrigues(u, theta):
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return np.eye(3) + math.sin(theta) * K + (1 - math.cos(theta)) * K @ K


def random_unit(rng, n):
    v = rng.standard_normal(n)
    return v / np.linalg.norm(v)


def test_quat_multiply_basis_and_conjugate(rng):
    i, j, k = np.eye(4)[1:]
    np.testing.assert_array_equal(quat_multiply(i, j), k)
    np.testing.assert_array_equal(quat_multiply(j, i), -k)
    q = random_unit(rng, 4)
    np.testing.assert_allclose(quat_multiply(q, quat_conjugate(q)), [1, 0, 0, 0], atol=1e-15)
    p = random_unit(rng, 4)
    np.testing.assert_allclose(
        quat_to_matrix(quat_multiply(p, q)), quat_to_matrix(p) @ quat_to_matrix(q), atol=1e-14
    )


@pytest.mark.parametrize("form", ORIENTATION_FORMS)
@pytest.mark.parametrize("theta", [0.3, 1.5, 3.0])
def test_orientation_error_against_axis_angle(rng, form, theta):
    u = random_unit(rng, 3)
    q_c = random_unit(rng, 4)
    q_d = quat_multiply(axis_angle_quat(u, theta), q_c)
    # q_d is q_c rotated by (u, θ) in the base frame.
    np.testing.assert_allclose(
        quat_to_matrix(q_d), rodrigues(u, theta) @ quat_to_matrix(q_c), atol=1e-13
    )
    np.testing.assert_allclose(
        orientation_error(q_d, q_c, form), F[form](theta) * u, rtol=1e-10, atol=1e-12
    )


@pytest.mark.parametrize("form", ORIENTATION_FORMS)
def test_orientation_error_takes_shortest_rotation(rng, form):
    u, q_c = random_unit(rng, 3), random_unit(rng, 4)
    q_d = quat_multiply(axis_angle_quat(u, 4.0), q_c)
    np.testing.assert_allclose(
        orientation_error(q_d, q_c, form), F[form](2 * math.pi - 4.0) * -u, rtol=1e-10
    )


@pytest.mark.parametrize("form", ORIENTATION_FORMS)
@pytest.mark.parametrize("theta", [0.0, 1e-15, 1e-9, 1e-6])
def test_orientation_error_near_zero_is_finite(rng, form, theta):
    u, q_c = random_unit(rng, 3), random_unit(rng, 4)
    q_d = quat_multiply(axis_angle_quat(u, theta), q_c)
    e = orientation_error(q_d, q_c, form)
    assert np.all(np.isfinite(e))
    np.testing.assert_allclose(e, F[form](theta) * u, rtol=0, atol=1e-15 + 1e-6 * theta)
    if theta == 0.0:
        np.testing.assert_allclose(orientation_error(q_c, q_c, form), 0.0, atol=1e-15)


@pytest.mark.parametrize("form", ORIENTATION_FORMS)
def test_orientation_error_sign_invariant(rng, form):
    q_c, q_d = random_unit(rng, 4), random_unit(rng, 4)
    e = orientation_error(q_d, q_c, form)
    for a, b in [(-q_d, q_c), (q_d, -q_c), (-q_d, -q_c)]:
        np.testing.assert_allclose(orientation_error(a, b, form), e, rtol=1e-12, atol=1e-14)


def test_orientation_error_unknown_form():
    with pytest.raises(ValueError, match=r"orientation_error.*theta.*sin_half"):
        orientation_error(np.array([1.0, 0, 0, 0]), np.array([1.0, 0, 0, 0]), "euler")


def simpson(f, b, n=2000):
    x = np.linspace(0.0, b, n + 1)
    y = np.array([f(t) for t in x])
    return (b / n) / 3 * (y[0] + y[-1] + 4 * y[1:-1:2].sum() + 2 * y[2:-1:2].sum())


@pytest.mark.parametrize("form", ORIENTATION_FORMS)
@pytest.mark.parametrize("theta", [0.0, 0.4, 1.7, 3.0])
def test_orientation_energy_is_integral_of_f(form, theta):
    """Eq. (31): E(θ) = ∫₀^θ f(φ) dφ (Simpson; error ~ h⁴, far below the tolerance)."""
    assert orientation_energy(theta, form) == pytest.approx(
        simpson(F[form], theta), rel=1e-9, abs=1e-15
    )


def test_orientation_energy_unknown_form():
    with pytest.raises(ValueError, match="orientation_energy"):
        orientation_energy(0.1, "quat")


def test_lyapunov_function_eq29_by_hand():
    e_r = np.array([0.1, -0.2, 0.3])
    qd = np.array([1.0, -1.0, 0.5])
    J = np.array([[1.0, 0, 0], [0, 2.0, 0], [0, 0, 0]])
    rho, kp_r, kp_o, theta = 0.1, 64.0, 10.0, 0.5
    kinetic = 0.5 * (1.0 + 4.0 + 0.0 + rho**2 * (1 + 1 + 0.25))
    expected = 0.5 * kp_r * 0.14 + kp_o * 2 * (1 - math.cos(0.25)) + kinetic
    got = lyapunov_function(e_r, theta, qd, J, rho, kp_r, kp_o)
    assert got == pytest.approx(expected, rel=1e-14)
    assert lyapunov_function(e_r, theta, qd, J, rho, kp_r, kp_o, form="theta") == pytest.approx(
        expected - kp_o * 2 * (1 - math.cos(0.25)) + kp_o * 0.125, rel=1e-14
    )
