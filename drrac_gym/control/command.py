"""Cartesian command: task acceleration a* (eq. 6), speed constraint (eqs. 37–38), orientation
error forms and their energies (eqs. 29–31), and the Lyapunov function of eq. (29).

Quaternions are unit quaternions ``[w, x, y, z]`` (MuJoCo's order), shape (4,); their algebra is
in :mod:`drrac_gym.control.rotations`.
"""

from __future__ import annotations

import math

import numpy as np

from .rotations import quat_conjugate, quat_multiply

__all__ = [
    "ORIENTATION_FORMS",
    "lyapunov_function",
    "orientation_energy",
    "orientation_error",
    "orientation_terms",
    "row_dot",
    "task_acceleration",
]

ORIENTATION_FORMS: tuple[str, ...] = ("theta", "tan_half", "sin", "sin_half")

_SMALL = 1e-8


def task_acceleration(
    error: np.ndarray,
    xdot: np.ndarray,
    jdot_qdot: np.ndarray,
    kp: float | np.ndarray,
    kd: float | np.ndarray,
    max_speed: float | None = None,
    speed_rows: slice | None = None,
    xd_d: np.ndarray | None = None,
    xdd_d: np.ndarray | None = None,
) -> np.ndarray:
    """Commanded task acceleration a* of eq. (6), optionally with Khatib's speed constraint.

    a* = ẍ_d + K_D (ẋ_d − ẋ) + K_P e − J̇q̇

    With ``max_speed`` = V_max, eqs. (37)–(38) on the rows ``speed_rows``: there K_P e is scaled
    by V = min(1, V_max / ‖K_D⁻¹ K_P e‖), so the speed the PD term drives towards,
    K_D⁻¹ K_P V e, has norm at most V_max (for scalar gains V = min(1, V_max/(k_p/k_d ‖e‖))).
    Feed-forward terms ẍ_d, K_D ẋ_d, if given, are added unscaled (they vanish for the paper's
    constant targets, where this is exactly eq. 37).

    Args:
        error: (m,) task error e = [e_r; e_o] (m, and the orientation form's units), or a stack
            (N, m) of N arms' errors (then xdot, jdot_qdot, xd_d, xdd_d are (N, m) too, and
            each arm gets the bits it would get alone).
        xdot: (m,) task velocity ẋ = J q̇.
        jdot_qdot: (m,) drift term J̇ q̇.
        kp, kd: scalars or (m,) per-axis gains K_P [1/s²], K_D [1/s].
        max_speed: V_max (task units/s, m/s for position rows) or None for no constraint.
        speed_rows: the rows the constraint applies to (default all).
        xd_d, xdd_d: (m,) desired task velocity and acceleration, or None for zero.

    Returns:
        (m,) or (N, m) a* (task units/s²).
    """
    pe = kp * error
    if max_speed is not None:
        rows = slice(None) if speed_rows is None else speed_rows
        kd_rows = kd[rows] if np.ndim(kd) else kd
        u = pe[..., rows] / kd_rows
        speed = np.sqrt(row_dot(u, u))
        fast = speed > max_speed
        if fast.any():
            pe = np.array(pe, dtype=float)
            scale = np.divide(max_speed, speed, out=np.ones_like(speed), where=fast)
            pe[..., rows] *= scale[..., None]
    a = pe - kd * xdot if xd_d is None else pe + kd * (xd_d - xdot)
    a -= jdot_qdot
    if xdd_d is not None:
        a += xdd_d
    return a


def row_dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """uᵀv over the last axis of (..., k) stacks, each row as one BLAS dot product (the bits of
    ``u @ v`` for one row, whatever the stack's size)."""
    return np.matmul(u[..., None, :], v[..., :, None])[..., 0, 0]


def _check_form(form: str, who: str) -> None:
    if form not in ORIENTATION_FORMS:
        raise ValueError(f"{who}: form must be one of {ORIENTATION_FORMS}, got {form!r}")


def orientation_error(
    quat_desired: np.ndarray, quat_current: np.ndarray, form: str = "sin_half"
) -> np.ndarray:
    """Orientation error e_o = f(θ) u of eq. (6) (section 2).

    (θ, u) is the rotation taking the current orientation to the desired one,
    q_e = q_d ⊗ q_c*, expressed in the base (world) frame like MuJoCo's spatial angular velocity;
    q_e is normalised and its sign chosen so w >= 0 (shortest rotation, θ ∈ [0, π]).

    f(θ): ``"theta"`` θ; ``"tan_half"`` tan(θ/2) (Rodrigues; unbounded as θ → π);
    ``"sin"`` sin θ (Luh et al.); ``"sin_half"`` sin(θ/2) (the vector part of q_e).

    Args:
        quat_desired, quat_current: (4,) unit quaternions ``[w, x, y, z]``.
        form: one of ``ORIENTATION_FORMS``.

    Returns:
        (3,) e_o; zeros at θ = 0.
    """
    return orientation_terms(quat_desired, quat_current, form)[0]


def orientation_terms(
    quat_desired: np.ndarray, quat_current: np.ndarray, form: str = "sin_half"
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`orientation_error` e_o (..., 3) and the angle θ = 2·atan2(|v|, w) ∈ [0, π] (...,)
    [rad] of the same q_e = [w; v] (one quaternion product for both)."""
    _check_form(form, "orientation_error")
    if np.ndim(quat_desired) == np.ndim(quat_current) == 2 and len(quat_desired) == 1:
        # A stack of one: its row as one quaternion pair (the same bits, with float products).
        e, theta = orientation_terms(quat_desired[0], quat_current[0], form)
        return e[None], theta[None]
    qe = quat_multiply(quat_desired, quat_conjugate(quat_current))
    norm = np.sqrt(row_dot(qe, qe))
    qe /= np.where(qe[..., 0] < 0.0, -norm, norm)[..., None]
    w = qe[..., 0]
    v = qe[..., 1:]
    s = np.sqrt(row_dot(v, v))
    # math.atan2 per row: the scalar library function, the same bits for one row or many.
    angle = np.array([math.atan2(y, x) for y, x in zip(np.ravel(s).tolist(), np.ravel(w).tolist())]
                     ).reshape(np.shape(s))
    if form == "sin_half":
        return v, 2.0 * angle
    if form == "sin":
        return (2.0 * w)[..., None] * v, 2.0 * angle
    if form == "tan_half":
        return v / np.maximum(w, np.finfo(float).tiny)[..., None], 2.0 * angle
    small = s < _SMALL
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(small, 2.0 / w, 2.0 * angle / s)
    return scale[..., None] * v, 2.0 * angle


def orientation_energy(theta: float, form: str = "sin_half") -> float:
    """E(θ) = ∫₀^θ f(φ) dφ of eqs. (29)–(31) for the orientation form ``form``.

    θ²/2 (``"theta"``), −2 ln cos(θ/2) (``"tan_half"``), 1 − cos θ (``"sin"``),
    2(1 − cos(θ/2)) (``"sin_half"``). These are MATH.md's eq. (31) and agree with the integral
    (checked numerically in the tests). θ [rad], θ ∈ [0, π] (``"tan_half"``: θ < π).
    """
    _check_form(form, "orientation_energy")
    if form == "theta":
        return 0.5 * theta * theta
    if form == "tan_half":
        return -2.0 * math.log(math.cos(0.5 * theta))
    if form == "sin":
        return 1.0 - math.cos(theta)
    return 2.0 * (1.0 - math.cos(0.5 * theta))


def lyapunov_function(
    e_r: np.ndarray,
    theta: float,
    qd: np.ndarray,
    J: np.ndarray,
    rho: float,
    kp_r: float | np.ndarray,
    kp_o: float = 0.0,
    form: str = "sin_half",
) -> float:
    """Lyapunov function of eq. (29): L = ½ e_rᵀ K_Pr e_r + k_po E(θ) + ½ q̇ᵀ(JᵀJ + ρ² I) q̇.

    For DRRAC with constant ρ = ρ_r and a constant target, dL/dt = −q̇ᵀJᵀK_D J q̇ − (ρ_r²/Δt)‖q̇‖²
    (eq. 35); for DARAC only the first term (eq. 36).

    Args:
        e_r: (p,) position error r_d − r [m].
        theta: orientation error angle θ [rad] (ignored when ``kp_o`` is 0).
        qd: (n,) joint velocity q̇ [rad/s].
        J: (m, n) task Jacobian.
        rho: damping ρ (units of J).
        kp_r: position gain k_pr [1/s²], scalar or (p,).
        kp_o: orientation gain k_po [1/s²].
        form: orientation form whose energy E(θ) is used.

    Returns:
        L (units of task speed², e.g. m²/s²).
    """
    jqd = J @ qd
    value = 0.5 * float(e_r @ (kp_r * e_r)) + 0.5 * float(jqd @ jqd + rho * rho * (qd @ qd))
    if kp_o:
        value += kp_o * orientation_energy(theta, form)
    return value
