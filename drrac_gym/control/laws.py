"""Resolved-acceleration control laws: RAC, DARAC (eq. 12), DRRAC (eqs. 24–26), Wampler–Leifer (eq. 14).

Every law maps the task Jacobian ``J`` (m × n, m <= n; square for the arms here), the commanded
task acceleration ``a`` = a* (m,) of eq. (6) and, where needed, the joint velocity ``qd`` (n,)
[rad/s] to a commanded joint acceleration q̈* (n,) [rad/s²]. Each computes exactly one SVD
``J = U diag(σ) Vᵀ`` and returns it with the result, so callers get σ_min and the singular
directions v_i for free.

All damped laws are one formula in the SVD basis (with the convention σ_i = 0 for i >= m):

    q̈* = V [ σ/(σ² + ρ²) · (Uᵀ a*) − ρ²/(σ² + ρ²) · (Vᵀ w) ]

with ``w = 0`` (DARAC), ``w = q̇/Δt`` and ρ = ρ_r (DRRAC, eq. 26) or ``w = C q̇`` (Wampler–Leifer).
A law is therefore its rate term w and whether ρ applies (RAC: ρ = 0): one row of :data:`LAWS`.
This module is the law's NumPy reference; ``_law.h`` is its C implementation, with the same rows
in the same order (checked when the kernel loads).
When ρ² is exactly 0 (for example a schedule that has decayed to zero far from singularities)
the first factor becomes the pseudo-inverse gain 1/σ_i with RAC's cutoff, and the second is 1 on
the cut-off and null-space directions and 0 elsewhere: the ρ → 0⁺ limit, which is also eq. (24)
evaluated with the Moore–Penrose pseudo-inverse.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

try:  # NumPy's own gufuncs behind np.linalg.svd, without its per-call wrapper
    from numpy.linalg._umath_linalg import svd as _sigma_gufunc
    from numpy.linalg._umath_linalg import svd_f as _svd_gufunc
except ImportError:  # pragma: no cover (another NumPy layout: the public function, same bits)
    _svd_gufunc = _sigma_gufunc = None

__all__ = [
    "LAWS",
    "LAW_NAMES",
    "Law",
    "LawResult",
    "batch_svd",
    "combine",
    "damped_pinv",
    "darac_acceleration",
    "drrac_acceleration",
    "rac_acceleration",
    "singular_values",
    "solve",
    "svd",
    "wampler_leifer_acceleration",
]

Damping = float | Callable[[float], float]
#: w(q̇, Δt, C) over N arms: q̇ (N, n) [rad/s] -> (N, n), or None for w = 0.
Rate = Callable[[np.ndarray, float, "float | np.ndarray | None"], "np.ndarray | None"]


def no_rate(qd: np.ndarray, dt: float, C: float | np.ndarray | None) -> None:
    """w = 0 (RAC, DARAC eq. 12)."""
    return


def drrac_rate(qd: np.ndarray, dt: float, C: float | np.ndarray | None) -> np.ndarray:
    """w = q̇/Δt (DRRAC, eqs. 24–26)."""
    return qd * (1.0 / dt)


def wampler_leifer_rate(qd: np.ndarray, dt: float, C: float | np.ndarray | None) -> np.ndarray:
    """w = C q̇ (Wampler–Leifer, eq. 14), C scalar or (n, n) [1/s]."""
    if isinstance(C, np.ndarray) and C.ndim == 2:
        return np.matmul(C, qd[:, :, None])[:, :, 0]
    return qd * C


class Law(NamedTuple):
    """A row of :data:`LAWS`: whether the damping ρ applies, and the rate term w."""

    damped: bool
    rate: Rate


#: The laws, in the C kernel's enum order (``_law.h``'s ``LAW_TABLE``).
LAWS: dict[str, Law] = {
    "rac": Law(False, no_rate),
    "darac": Law(True, no_rate),
    "drrac": Law(True, drrac_rate),
    "wampler_leifer": Law(True, wampler_leifer_rate),
}
LAW_NAMES: tuple[str, ...] = tuple(LAWS)

_EPS = float(np.finfo(np.float64).eps)


class LawResult(NamedTuple):
    """Output of a control law.

    Attributes:
        qdd: (n,) commanded joint acceleration q̈* [rad/s²].
        sigma: (m,) singular values of J, descending (units of J).
        Vt: (n, n) right singular vectors as rows; row i pairs with ``sigma[i]`` for i < m, rows
            m..n-1 span the null space of J.
        rho: the damping ρ used (units of J); 0.0 for RAC.
    """

    qdd: np.ndarray
    sigma: np.ndarray
    Vt: np.ndarray
    rho: float


def batch_svd(J: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``np.linalg.svd`` of a stack J (N, m, n) (LAPACK's ``gesdd``, all vectors, one per arm),
    with the arms that fail marked instead of failing the stack: returns U (N, m, m), σ (N, m)
    descending, Vᵀ (N, n, n) and the failure mask (N,) (J not finite, or no convergence: NaN
    there, NumPy's convention)."""
    with np.errstate(invalid="ignore"):
        if _svd_gufunc is not None:
            U, sigma, Vt = _svd_gufunc(J, signature="d->ddd")
        else:
            U, sigma, Vt = _svd_each(J)
    return U, sigma, Vt, ~np.isfinite(sigma[:, 0])


def _svd_each(J: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``np.linalg.svd`` arm by arm, NaN for the arms where it fails."""
    U = np.full((J.shape[0], J.shape[1], J.shape[1]), np.nan)
    sigma = np.full(J.shape[:2], np.nan)
    Vt = np.full((J.shape[0], J.shape[2], J.shape[2]), np.nan)
    for i, Ji in enumerate(J):
        try:
            U[i], sigma[i], Vt[i] = np.linalg.svd(Ji)
        except np.linalg.LinAlgError:
            pass
    return U, sigma, Vt


def svd(J: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Full SVD ``J = U diag(σ) Vᵀ``: ``(U (m, m), σ (min(m, n),) descending, Vᵀ (n, n))``, the
    bits of ``np.linalg.svd(J)``.

    Raises:
        np.linalg.LinAlgError: non-finite J, or LAPACK did not converge (as NumPy).
    """
    U, sigma, Vt, failed = batch_svd(np.asarray(J, dtype=float)[None])
    if failed[0]:
        raise np.linalg.LinAlgError("SVD did not converge")
    return U[0], sigma[0], Vt[0]


def singular_values(J: np.ndarray) -> np.ndarray:
    """Singular values of J, descending (``np.linalg.svd(J, compute_uv=False)``); J may be a
    stack (..., m, n). Raises ``np.linalg.LinAlgError`` where J is not finite."""
    J = np.asarray(J, dtype=float)
    with np.errstate(invalid="ignore"):
        sigma = (_sigma_gufunc(J, signature="d->d") if _sigma_gufunc is not None
                 else np.linalg.svd(J, compute_uv=False))
    if not np.isfinite(sigma).all():
        raise np.linalg.LinAlgError("SVD did not converge")
    return sigma


def _pinv_gains(sigma: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """Moore–Penrose gains 1/σ_i, zero for σ_i <= eps·max(m, n)·σ_1 (NumPy's ``pinv`` cutoff);
    ``sigma`` (m,) or a stack (N, m), each row with its own σ_1."""
    if sigma.shape[-1] == 0:
        return sigma.copy()
    tol = _EPS * max(shape[-2:]) * sigma[..., :1]
    return np.divide(1.0, sigma, out=np.zeros_like(sigma), where=sigma > tol)


def combine(U: np.ndarray, sigma: np.ndarray, Vt: np.ndarray, a: np.ndarray, rho: np.ndarray,
            w: np.ndarray | None) -> np.ndarray:
    """The SVD-form solve of the module docstring over a stack of N arms.

    Args:
        U (N, m, m), sigma (N, m), Vt (N, n, n): each arm's SVD of J (m <= n).
        a: (N, m) task accelerations a*. rho: (N,) damping ρ per arm (0 selects the
            pseudo-inverse limit for that arm). w: (N, n), or None (DARAC, RAC).
    Returns:
        (N, n) q̈*. Each arm's row is computed by the same operations whatever N is, so a
        batch gives every arm the bits it would get alone.
    """
    m = sigma.shape[1]
    rho2 = (rho * rho)[:, None]
    any_exact = not rho2.all()
    d = sigma * sigma
    d += rho2
    if any_exact:  # the ρ → 0⁺ limit: Moore–Penrose gains, and h = 1 where they are 0
        exact = rho2[:, 0] == 0.0
        g = np.empty_like(sigma)
        damped = ~exact
        g[damped] = sigma[damped] / d[damped]
        g[exact] = _pinv_gains(sigma[exact], (m, Vt.shape[1]))
    else:
        g = sigma / d
    c = np.matmul(a[:, None, :], U)[:, 0, :]
    c *= g
    if w is not None:
        r = np.matmul(Vt, w[:, :, None])[:, :, 0]
        if any_exact:
            h = np.empty_like(sigma)
            h[damped] = rho2[damped] / d[damped]
            h[exact] = g[exact] == 0.0
        else:
            h = np.divide(rho2, d, out=d)
        if r.shape[1] == m:
            r *= h
            c -= r
        else:
            r[:, :m] *= h
            r[:, :m] -= c
            np.negative(r, out=r)
            c = r
    if c.shape[1] != Vt.shape[1]:
        Vt = Vt[:, :m]
    return np.matmul(c[:, None, :], Vt)[:, 0, :]


def solve(law: str, J: np.ndarray, a: np.ndarray, qd: np.ndarray | None, damping: Damping,
          dt: float = 1.0, C: float | np.ndarray | None = None) -> LawResult:
    """One arm's q̈* under ``law`` (a key of :data:`LAWS`): one SVD, ρ from σ_min = σ[-1]
    (0 if the law is not damped), the rate term from q̇ (n,), then :func:`combine`."""
    row = LAWS[law]
    U, sigma, Vt = svd(J)
    rho = 0.0 if not row.damped else (
        float(damping(float(sigma[-1]))) if callable(damping) else float(damping))
    w = None if qd is None else row.rate(np.asarray(qd, dtype=float)[None], dt, C)
    qdd = combine(U[None], sigma[None], Vt[None], np.asarray(a, dtype=float)[None],
                  np.array([rho]), w)[0]
    return LawResult(qdd, sigma, Vt, rho)


def damped_pinv(J: np.ndarray, rho: float) -> np.ndarray:
    """Damped pseudo-inverse J†_ρ = (JᵀJ + ρ² I)⁻¹ Jᵀ = Σ σ_i/(σ_i² + ρ²) v_i u_iᵀ (eqs. 9, 11).

    Args:
        J: (m, n) Jacobian, m <= n.
        rho: damping ρ >= 0 (units of J); ρ = 0 gives the Moore–Penrose pseudo-inverse.

    Returns:
        (n, m) array.
    """
    U, sigma, Vt = np.linalg.svd(J, full_matrices=False)
    rho2 = float(rho) ** 2
    g = sigma / (sigma * sigma + rho2) if rho2 > 0.0 else _pinv_gains(sigma, J.shape)
    return (Vt.T * g) @ U.T


def rac_acceleration(J: np.ndarray, a: np.ndarray) -> LawResult:
    """Plain RAC, q̈* = J⁺ a* (the J⁻¹ a* of section 2 generalised to the pseudo-inverse).

    Singular values below eps·max(m, n)·σ_1 are treated as zero; just above that, the gain
    1/σ_i is finite but huge — the breakdown near a singularity that motivates the damped laws.

    Args:
        J: (m, n) Jacobian. a: (m,) task acceleration a* (task units/s²).
    """
    return solve("rac", J, a, None, 0.0)


def darac_acceleration(J: np.ndarray, a: np.ndarray, damping: Damping) -> LawResult:
    """DARAC, eq. (12): q̈* = J†_ρ a*, the minimiser of ‖J q̈* − a*‖² + ρ²‖q̈*‖² (eq. 13).

    Args:
        J: (m, n) Jacobian. a: (m,) task acceleration a*.
        damping: ρ >= 0, or a schedule ``sigma_min -> rho`` evaluated at σ_min of J (eq. 28).
    """
    return solve("darac", J, a, None, damping)


def drrac_acceleration(
    J: np.ndarray, a: np.ndarray, qd: np.ndarray, damping: Damping, dt: float
) -> LawResult:
    """DRRAC, eqs. (24)–(26): q̈* = J†_{ρr}(a* + J q̇/Δt) − q̇/Δt.

    Minimises ‖J q̈* − a*‖² + (ρ_r/Δt)²‖q̇ + Δt q̈*‖², i.e. eqs. (20)–(23) with ρ = ρ_r/Δt: the
    normal equations (JᵀJ + ρ_r² I) q̇* = Jᵀ(Δt a* + J q̇) for q̇* = q̇ + Δt q̈*, whose solution
    is eq. (24). Computed in the SVD form of eq. (26),
    V[σ/(σ²+ρ_r²)·(Uᵀa*) − (1/Δt)·ρ_r²/(σ²+ρ_r²)·(Vᵀq̇)], with σ_i = 0 on null-space rows so the
    q̇ component there is removed within one sample (eq. 27).

    Args:
        J: (m, n) Jacobian. a: (m,) task acceleration a*. qd: (n,) joint velocity q̇ [rad/s].
        damping: ρ_r >= 0, or a schedule evaluated at σ_min of J (MATH.md: ρ_r takes eq. 28's value).
        dt: control period Δt [s], > 0.
    """
    return solve("drrac", J, a, qd, damping, dt=dt)


def wampler_leifer_acceleration(
    J: np.ndarray, a: np.ndarray, qd: np.ndarray, damping: Damping, C: float | np.ndarray
) -> LawResult:
    """Wampler–Leifer, eq. (14): minimiser of ‖J q̈* − a*‖² + ρ²‖q̈* + C q̇‖².

    Closed form (JᵀJ + ρ² I) q̈* = Jᵀ a* − ρ² C q̇. With C = I/Δt this is DRRAC.

    Args:
        J: (m, n) Jacobian. a: (m,) task acceleration a*. qd: (n,) joint velocity q̇ [rad/s].
        damping: ρ >= 0, or a schedule evaluated at σ_min of J.
        C: scalar or (n, n) array [1/s]; the paper's C = K_D I + B.
    """
    return solve("wampler_leifer", J, a, qd, damping,
                 C=np.asarray(C, dtype=float) if np.ndim(C) == 2 else C)
