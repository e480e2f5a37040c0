"""Control laws against the paper's equations (eqs. 9–14, 20–27, 29–36)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from drrac_gym.control import (
    ConstantDamping,
    LinWuDamping,
    damped_pinv,
    darac_acceleration,
    drrac_acceleration,
    laws,
    lyapunov_function,
    rac_acceleration,
    wampler_leifer_acceleration,
)

DT = 0.005
RHO = 0.02

# Singular-value sets (descending): exactly singular, numerically singular, near rho, large.
SPECTRA = {
    "zero": (2.0, 1.0, 0.0),
    "tiny": (2.0, 1.0, 1e-12),
    "near_rho": (2.0, 0.5, 0.02),
    "large": (50.0, 10.0, 3.0),
    "redundant_2x3": (1.5, 0.01),
}
DAMPINGS = {"const": RHO, "lin_wu": LinWuDamping(), "const_schedule": ConstantDamping(0.05)}


def build_jacobian(sigma, n, rng):
    """J = U diag(sigma) V_mᵀ with random orthogonal U (m×m), V (n×n); returns (J, V)."""
    m = len(sigma)
    U, _ = np.linalg.qr(rng.standard_normal((m, m)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return (U * np.asarray(sigma)) @ V[:, :m].T, V


def case(name, seed=0):
    rng = np.random.default_rng(seed)
    sigma = SPECTRA[name]
    n = 3
    J, V = build_jacobian(sigma, n, rng)
    return J, V, rng.standard_normal(len(sigma)), rng.standard_normal(n)


def rho_of(damping, J):
    smin = np.linalg.svd(J, compute_uv=False)[-1]
    return damping(smin) if callable(damping) else damping


def residual_ok(lhs, rhs, scale):
    return np.linalg.norm(lhs - rhs) <= 1e-11 * scale


@pytest.mark.parametrize("spectrum", SPECTRA)
@pytest.mark.parametrize("damping", DAMPINGS.values(), ids=DAMPINGS.keys())
def test_darac_normal_equations(spectrum, damping):
    J, _, a, _ = case(spectrum)
    res = darac_acceleration(J, a, damping)
    rho = rho_of(damping, J)
    assert res.rho == rho
    A = J.T @ J + rho**2 * np.eye(3)
    scale = np.linalg.norm(A, 2) * np.linalg.norm(res.qdd) + np.linalg.norm(J) * np.linalg.norm(a)
    assert residual_ok(A @ res.qdd, J.T @ a, scale)


@pytest.mark.parametrize("spectrum", SPECTRA)
@pytest.mark.parametrize("damping", DAMPINGS.values(), ids=DAMPINGS.keys())
def test_drrac_normal_equations_eq23(spectrum, damping):
    J, _, a, qd = case(spectrum)
    res = drrac_acceleration(J, a, qd, damping, DT)
    rho = rho_of(damping, J)
    A = J.T @ J + rho**2 * np.eye(3)
    qd_star = qd + DT * res.qdd
    rhs = J.T @ (DT * a + J @ qd)
    scale = np.linalg.norm(A, 2) * np.linalg.norm(qd_star) + np.linalg.norm(J) * np.linalg.norm(
        DT * a + J @ qd
    )
    assert residual_ok(A @ qd_star, rhs, scale)


@pytest.mark.parametrize("spectrum", SPECTRA)
@pytest.mark.parametrize("C", [7.0, "matrix"])
def test_wampler_leifer_normal_equations(spectrum, C):
    J, _, a, qd = case(spectrum)
    if C == "matrix":
        C = np.random.default_rng(1).standard_normal((3, 3)) * 10.0
    res = wampler_leifer_acceleration(J, a, qd, RHO, C)
    A = J.T @ J + RHO**2 * np.eye(3)
    Cqd = C @ qd if isinstance(C, np.ndarray) else C * qd
    rhs = J.T @ a - RHO**2 * Cqd
    scale = np.linalg.norm(A, 2) * np.linalg.norm(res.qdd) + np.linalg.norm(rhs)
    assert residual_ok(A @ res.qdd, rhs, scale)


@pytest.mark.parametrize("spectrum", SPECTRA)
def test_rac_is_pseudo_inverse(spectrum):
    J, _, a, _ = case(spectrum)
    res = rac_acceleration(J, a)
    assert res.rho == 0.0
    np.testing.assert_allclose(res.qdd, np.linalg.pinv(J) @ a, rtol=1e-9, atol=1e-12)


def test_rac_blows_up_near_singularity_while_damped_laws_stay_bounded():
    J, *_ = case("tiny")
    u3 = np.linalg.svd(J)[0][:, -1]
    assert np.linalg.norm(rac_acceleration(J, u3).qdd) > 1e11
    # |σ/(σ²+ρ²)| <= 1/(2ρ) for every σ (eq. 11).
    assert np.linalg.norm(darac_acceleration(J, u3, RHO).qdd) <= 1.0 / (2 * RHO)


@pytest.mark.parametrize("spectrum", SPECTRA)
@pytest.mark.parametrize("rho", [0.0, RHO, 1.0])
def test_damped_pinv(spectrum, rho):
    J, *_ = case(spectrum)
    expected = (
        np.linalg.pinv(J) if rho == 0.0 else np.linalg.solve(J.T @ J + rho**2 * np.eye(3), J.T)
    )
    assert damped_pinv(J, rho).shape == (3, len(SPECTRA[spectrum]))
    np.testing.assert_allclose(damped_pinv(J, rho), expected, rtol=1e-9, atol=1e-10)


@pytest.mark.parametrize("spectrum", ["zero", "near_rho", "large", "redundant_2x3"])
@pytest.mark.parametrize("seed", range(3))
def test_eq24_eq25_eq26_agree(spectrum, seed):
    J, _, a, qd = case(spectrum, seed)
    A_inv = np.linalg.inv(J.T @ J + RHO**2 * np.eye(3))
    J_dag = A_inv @ J.T
    q24 = J_dag @ (a + J @ qd / DT) - qd / DT
    q25 = J_dag @ a - (RHO**2 / DT) * A_inv @ qd
    q26 = drrac_acceleration(J, a, qd, RHO, DT).qdd
    scale = np.linalg.norm(qd) / DT + np.linalg.norm(a) / (2 * RHO)
    np.testing.assert_allclose(q24, q25, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(q26, q25, rtol=0, atol=1e-9 * scale)


def test_result_carries_the_svd_and_schedule_value():
    J, _, a, qd = case("near_rho")
    res = drrac_acceleration(J, a, qd, LinWuDamping(), DT)
    _, s, Vt = np.linalg.svd(J)
    np.testing.assert_allclose(res.sigma, s, rtol=1e-12)
    np.testing.assert_allclose(np.abs(res.Vt @ Vt.T), np.eye(3), atol=1e-9)
    assert res.rho == LinWuDamping()(s[-1])


def test_one_svd_and_one_schedule_call(monkeypatch):
    J, _, a, qd = case("near_rho")
    calls = {"svd": 0, "schedule": []}
    batch_svd = laws.batch_svd

    def counting_svd(*args, **kwargs):
        calls["svd"] += 1
        return batch_svd(*args, **kwargs)

    def schedule(sigma_min):
        calls["schedule"].append(sigma_min)
        return RHO

    monkeypatch.setattr(laws, "batch_svd", counting_svd)
    res = drrac_acceleration(J, a, qd, schedule, DT)
    assert calls["svd"] == 1
    assert calls["schedule"] == [res.sigma[-1]]


@pytest.mark.parametrize("seed", range(5))
def test_drrac_tends_to_darac_far_from_singularities(seed):
    """‖q̈_dr − q̈_da‖ = ‖q̈_c‖ <= (1/Δt)·ρ²/σ_min²·‖q̇‖ by eq. (26); equality-ish along v_min."""
    J, V, a, qd = case("large", seed)
    diff = drrac_acceleration(J, a, qd, RHO, DT).qdd - darac_acceleration(J, a, RHO).qdd
    sigma_min = SPECTRA["large"][-1]
    bound = RHO**2 / (DT * sigma_min**2) * np.linalg.norm(qd)
    assert np.linalg.norm(diff) <= bound * (1 + 1e-9)
    v_min = V[:, -1]
    diff_v = drrac_acceleration(J, a, v_min, RHO, DT).qdd - darac_acceleration(J, a, RHO).qdd
    expected = RHO**2 / (DT * (sigma_min**2 + RHO**2))
    assert np.linalg.norm(diff_v) == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("spectrum", ["zero", "redundant_2x3"])
@pytest.mark.parametrize("damping", [RHO, LinWuDamping()], ids=["const", "lin_wu"])
def test_singular_direction_removed_in_one_sample(spectrum, damping):
    """Eq. (27): at σ_j = 0 DRRAC gives v_jᵀ(q̇ + Δt q̈) = 0; DARAC gives v_jᵀq̈ = 0 (eq. 12)."""
    J, V, a, qd = case(spectrum)
    v = V[:, -1]
    assert abs(v @ qd) > 0.1
    q_dr = drrac_acceleration(J, a, qd, damping, DT).qdd
    q_da = darac_acceleration(J, a, damping).qdd
    assert abs(v @ (qd + DT * q_dr)) <= 1e-10 * np.linalg.norm(qd)
    assert abs(v @ q_da) <= 1e-10 * np.linalg.norm(a)
    assert abs(v @ (qd + DT * q_da)) == pytest.approx(abs(v @ qd), abs=1e-10)


def test_zero_damping_is_the_rho_to_zero_limit():
    """ρ = 0 exactly: q̈ = J⁺a* − (I − J⁺J)q̇/Δt (eq. 24 with J⁺), the limit of ρ → 0⁺."""
    J = np.diag([2.0, 1.0, 0.0])[:, [2, 0, 1]]
    a, qd = np.array([1.0, -2.0, 3.0]), np.array([0.5, 1.0, -1.5])
    q0 = drrac_acceleration(J, a, qd, 0.0, DT).qdd
    P = np.linalg.pinv(J)
    np.testing.assert_allclose(q0, P @ a - (np.eye(3) - P @ J) @ qd / DT, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(q0, drrac_acceleration(J, a, qd, 1e-9, DT).qdd, atol=1e-12)


@pytest.mark.parametrize("spectrum", SPECTRA)
@pytest.mark.parametrize("damping", DAMPINGS.values(), ids=DAMPINGS.keys())
def test_wampler_leifer_with_C_identity_over_dt_is_drrac(spectrum, damping):
    J, _, a, qd = case(spectrum)
    q_dr = drrac_acceleration(J, a, qd, damping, DT).qdd
    for C in (np.eye(3) / DT, 1.0 / DT):
        q_wl = wampler_leifer_acceleration(J, a, qd, damping, C).qdd
        np.testing.assert_allclose(q_wl, q_dr, rtol=1e-12, atol=1e-12 * np.linalg.norm(q_dr))


# --- Stability (eqs. 29-36) on the paper's planar two-link arm -------------------------------

L1, L2 = 0.55, 0.45
KP, KD = 100.0, 20.0


def fk(q):
    return np.array(
        [L1 * np.cos(q[0]) + L2 * np.cos(q[0] + q[1]), L1 * np.sin(q[0]) + L2 * np.sin(q[0] + q[1])]
    )


def jac(q):
    s1, c1 = np.sin(q[0]), np.cos(q[0])
    s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    return np.array([[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12]])


def jdot_qdot(q, qd):
    w1, w12 = qd[0] ** 2, (qd[0] + qd[1]) ** 2
    c1, s1 = np.cos(q[0]), np.sin(q[0])
    c12, s12 = np.cos(q[0] + q[1]), np.sin(q[0] + q[1])
    return np.array([-L1 * c1 * w1 - L2 * c12 * w12, -L1 * s1 * w1 - L2 * s12 * w12])


def ik(p, elbow=1.0):
    c2 = (p @ p - L1**2 - L2**2) / (2 * L1 * L2)
    q2 = elbow * np.arccos(np.clip(c2, -1, 1))
    return np.array(
        [np.arctan2(p[1], p[0]) - np.arctan2(L2 * np.sin(q2), L1 + L2 * np.cos(q2)), q2]
    )


def qdd_of(law, q, qd, target):
    J = jac(q)
    a = KP * (target - fk(q)) - KD * (J @ qd) - jdot_qdot(q, qd)
    if law == "drrac":
        return drrac_acceleration(J, a, qd, RHO, DT).qdd
    return darac_acceleration(J, a, RHO).qdd


def lyap(q, qd, target):
    return lyapunov_function(target - fk(q), 0.0, qd, jac(q), RHO, KP)


def simulate_lyapunov(law, q, qd, target, t_end=0.6, h=2e-4):
    """RK4 of q̈ = law(q, q̇) with the law re-evaluated at every stage (ideal computed torque)."""
    values = [lyap(q, qd, target)]
    for _ in range(round(t_end / h)):
        k1q, k1v = qd, qdd_of(law, q, qd, target)
        k2q = qd + 0.5 * h * k1v
        k2v = qdd_of(law, q + 0.5 * h * k1q, k2q, target)
        k3q = qd + 0.5 * h * k2v
        k3v = qdd_of(law, q + 0.5 * h * k2q, k3q, target)
        k4q = qd + h * k3v
        k4v = qdd_of(law, q + h * k3q, k4q, target)
        q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        qd = qd + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        values.append(lyap(q, qd, target))
    return np.array(values), qd


def random_start_and_target(seed):
    rng = np.random.default_rng(seed)
    radius = rng.uniform(0.2, 0.95)
    angle = rng.uniform(-np.pi, np.pi)
    target = radius * np.array([np.cos(angle), np.sin(angle)])
    q0 = np.array([rng.uniform(-np.pi, np.pi), rng.uniform(0.3, 2.5)])
    return q0, rng.standard_normal(2), target


PAPER_FIG3 = (ik(np.array([0.0, 0.5])), np.zeros(2), np.array([0.0, 1.2]))


@pytest.mark.parametrize(
    "scenario",
    [random_start_and_target(s) for s in range(3)] + [PAPER_FIG3],
    ids=["random0", "random1", "random2", "paper_fig3_outside"],
)
def test_drrac_lyapunov_never_increases(scenario):
    """Eq. (35): with constant ρ = ρ_r, dL/dt = −q̇ᵀJᵀK_D Jq̇ − (ρ_r²/Δt)‖q̇‖² <= 0."""
    q0, qd0, target = scenario
    values, _ = simulate_lyapunov("drrac", q0, qd0, target)
    assert np.all(np.diff(values) <= 1e-10 * values[0])
    assert values[-1] < 0.5 * values[0]


def numerical_lyapunov_rate(law, q, qd, target, h=1e-5):
    """dL/dt = ∂L/∂q·q̇ + ∂L/∂q̇·q̈ by central differences (independent of eqs. 35-36).

    L is quadratic in q̇, so a unit step gives ∂L/∂q̇ exactly (no rounding blow-up against a
    large q̈).
    """
    qdd = qdd_of(law, q, qd, target)
    grad_q = np.array(
        [(lyap(q + h * e, qd, target) - lyap(q - h * e, qd, target)) / (2 * h) for e in np.eye(2)]
    )
    grad_qd = np.array([(lyap(q, qd + e, target) - lyap(q, qd - e, target)) / 2 for e in np.eye(2)])
    return grad_q @ qd + grad_qd @ qdd


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("law", ["drrac", "darac"])
def test_lyapunov_rate_matches_eq35_eq36(seed, law):
    q, qd, target = random_start_and_target(seed + 10)
    Jqd = jac(q) @ qd
    expected = -KD * Jqd @ Jqd - (RHO**2 / DT * qd @ qd if law == "drrac" else 0.0)
    rate = numerical_lyapunov_rate(law, q, qd, target)
    assert rate == pytest.approx(expected, rel=1e-5, abs=1e-6)


def test_darac_lyapunov_rate_vanishes_along_null_direction_at_singularity():
    """Eq. (36): at q2 = 0 with q̇ along the null direction v_2, DARAC's dL/dt = 0, DRRAC's < 0."""
    q = np.array([np.pi / 2, 0.0])
    v2 = np.array([L2, -(L1 + L2)]) / np.hypot(L2, L1 + L2)
    assert np.linalg.norm(jac(q) @ v2) < 1e-15
    qd = 2.0 * v2
    target = np.array([0.0, 1.2])
    assert numerical_lyapunov_rate("darac", q, qd, target) == pytest.approx(0.0, abs=1e-6)
    assert numerical_lyapunov_rate("drrac", q, qd, target) == pytest.approx(
        -(RHO**2) / DT * qd @ qd, rel=1e-5
    )


# ---------------------------------------------------------------------------- fast paths
def plain_law(J, a, rho, w):
    """Reference: eq. (26) written out with NumPy's SVD (the laws' shared SVD form), rho > 0."""
    U, s, Vt = np.linalg.svd(J)
    m, n = J.shape
    s_full = np.r_[s, np.zeros(n - m)]
    gain = np.r_[s / (s**2 + rho**2), np.zeros(n - m)]
    removal = rho**2 / (s_full**2 + rho**2)
    return Vt.T @ (gain * np.r_[U.T @ a, np.zeros(n - m)] - removal * (Vt @ w))


def random_jacobian(rng, m, n, smallest):
    """Random J (m, n) with singular values in [0.1, 2] and the smallest one set."""
    sigma = np.sort(rng.uniform(0.1, 2.0, m))[::-1]
    sigma[-1] = smallest
    return build_jacobian(sigma, n, rng)[0]


SHAPES = [(2, 2), (3, 3), (6, 6), (2, 3)]
SMALLEST = [0.5, 1e-3, 1e-9, 0.0]


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("smallest", SMALLEST)
def test_svd_agrees_with_numpy(shape, smallest):
    rng = np.random.default_rng(7)
    for _ in range(20):
        J = random_jacobian(rng, *shape, smallest)
        U, s, Vt = laws.svd(J)
        U0, s0, _ = np.linalg.svd(J)
        np.testing.assert_allclose(s, s0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(laws.singular_values(J), s0, rtol=0, atol=1e-12)
        np.testing.assert_allclose((U * s) @ Vt[: shape[0]], J, rtol=0, atol=1e-12)
        np.testing.assert_allclose(Vt @ Vt.T, np.eye(shape[1]), rtol=0, atol=1e-12)
        # C order, as NumPy returns them: products with U and Vᵀ then take NumPy's kernels.
        assert U.flags.c_contiguous and Vt.flags.c_contiguous
        if smallest > 0.0:  # distinct singular values: the vectors are unique up to sign
            np.testing.assert_allclose(np.abs(U.T @ U0), np.eye(shape[0]), atol=1e-9)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
@pytest.mark.parametrize("fn", [laws.svd, laws.singular_values])
def test_svd_of_a_non_finite_jacobian_raises(fn, bad):
    with pytest.raises(np.linalg.LinAlgError):
        fn(np.array([[1.0, bad], [0.0, 1.0]]))


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("smallest", SMALLEST)
def test_laws_agree_with_the_plain_svd_form(shape, smallest):
    """DARAC, DRRAC and Wampler–Leifer through the fast SVD against eq. (26) with NumPy's SVD,
    on random states including singular ones; RAC against NumPy's pinv."""
    rng = np.random.default_rng(11)
    m, n = shape
    for _ in range(20):
        J = random_jacobian(rng, m, n, smallest)
        a, qd = rng.standard_normal(m) * 10.0, rng.standard_normal(n)
        rho = LinWuDamping()(np.linalg.svd(J, compute_uv=False)[-1])
        if rho > 0.0:
            cases = [
                (darac_acceleration(J, a, LinWuDamping()), np.zeros(n)),
                (drrac_acceleration(J, a, qd, LinWuDamping(), DT), qd / DT),
                (wampler_leifer_acceleration(J, a, qd, LinWuDamping(), 20.0), 20.0 * qd),
            ]
            for result, w in cases:  # |q̈*| <= |a|·max σ/(σ² + ρ²) + |w|
                scale = np.linalg.norm(a) / max(2.0 * rho, smallest) + np.linalg.norm(w)
                np.testing.assert_allclose(result.qdd, plain_law(J, a, rho, w), rtol=0,
                                           atol=1e-10 * scale)
        if smallest > 1e-6:
            np.testing.assert_allclose(rac_acceleration(J, a).qdd, np.linalg.pinv(J) @ a,
                                       rtol=0, atol=1e-10 * np.linalg.norm(a) / smallest)


# ----------------------------------------------------------------------------- fuzzing
# Singular values of the kinds that matter: exactly singular, numerically singular, near ρ, large.
SINGULAR_VALUES = st.one_of(st.just(0.0), st.just(1e-12), st.floats(0.5 * RHO, 2.0 * RHO),
                            st.floats(1.0, 1e3))


@settings(max_examples=60, deadline=None)
@given(sigma=st.lists(SINGULAR_VALUES, min_size=1, max_size=4), extra_joints=st.integers(0, 1),
       seed=st.integers(0, 2**32 - 1), damping=st.sampled_from([RHO, LinWuDamping(), 0.0]))
def test_laws_on_random_jacobians_with_chosen_singular_values(sigma, extra_joints, seed, damping):
    """Every law gives a finite q̈* that solves its normal equations; the damped ones stay within
    ‖a‖/(2ρ) (+ the removed ‖w‖), RAC is exact wherever J is numerically invertible."""
    sigma = sorted(sigma, reverse=True)
    rng = np.random.default_rng(seed)
    J, _ = build_jacobian(sigma, len(sigma) + extra_joints, rng)
    n = J.shape[1]
    a, qd = rng.standard_normal(len(sigma)), rng.standard_normal(n)
    results = {
        "rac": (rac_acceleration(J, a), None),
        "darac": (darac_acceleration(J, a, damping), None),
        "drrac": (drrac_acceleration(J, a, qd, damping, DT), qd / DT),
        "wampler_leifer": (wampler_leifer_acceleration(J, a, qd, damping, 7.0), 7.0 * qd),
    }
    for name, (res, w) in results.items():
        assert np.all(np.isfinite(res.qdd)), name
        np.testing.assert_allclose(res.sigma, sigma, atol=1e-12 * max(1.0, sigma[0]))
        rho = res.rho
        if name != "rac" and rho > 0.0:
            A = J.T @ J + rho**2 * np.eye(n)
            rhs = J.T @ a - (0.0 if w is None else rho**2 * w)
            scale = np.linalg.norm(A, 2) * np.linalg.norm(res.qdd) + np.linalg.norm(rhs)
            assert residual_ok(A @ res.qdd, rhs, scale), name
            bound = np.linalg.norm(a) / (2 * rho) + (0.0 if w is None else np.linalg.norm(w))
            assert np.linalg.norm(res.qdd) <= bound * (1 + 1e-9), name
        elif name == "darac":  # ρ = 0 exactly: the pseudo-inverse limit, RAC itself
            np.testing.assert_array_equal(res.qdd, results["rac"][0].qdd)
    if extra_joints == 0 and sigma[-1] > 1e-6 * sigma[0]:
        np.testing.assert_allclose(J @ results["rac"][0].qdd, a, atol=1e-6 * np.linalg.norm(a))
