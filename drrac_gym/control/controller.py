"""A resolved-acceleration controller object: one law, its damping, Δt and C, bound once."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from drrac_gym import validation as check
from drrac_gym.errors import ArgumentTypeError, InvalidArgumentError

from .damping import DampingSchedule, LinWuDamping, as_damping
from .laws import LAW_NAMES, LawResult, _solve, combine, rac_acceleration

__all__ = ["BatchLawResult", "ResolvedAccelerationController"]


_DEFAULT_DAMPING = LinWuDamping()


class BatchLawResult(NamedTuple):
    """A law's output for N arms (:meth:`ResolvedAccelerationController.solve_batch`).

    Attributes:
        qdd: (N, n) q̈* [rad/s²]. sigma: (N, m) singular values, descending. Vt: (N, n, n).
        rho: (N,) damping ρ per arm. failed: (N,) bool, the arms whose J was not finite or whose
        SVD did not converge (their other rows are meaningless).
    """

    qdd: np.ndarray
    sigma: np.ndarray
    Vt: np.ndarray
    rho: np.ndarray
    failed: np.ndarray


try:  # NumPy's own gufunc behind np.linalg.svd (full matrices), without its per-call wrapper
    from numpy.linalg._umath_linalg import svd_f as _svd_gufunc
except ImportError:  # pragma: no cover (a NumPy without it: the public function, same bits)
    _svd_gufunc = None


def _batch_svd(J: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``np.linalg.svd`` of a stack (N, m, n) (one LAPACK ``gesdd`` per arm, the bits of
    :func:`~drrac_gym.control.laws.svd` for each), with the arms that fail marked instead of
    failing the stack: returns U, σ, Vᵀ and the failure mask (N,).

    NumPy's gufunc is called directly (it is what ``np.linalg.svd`` calls: the same bits, a
    third of the call's cost for one arm); an arm whose J is not finite or whose ``gesdd`` does
    not converge gets NaN there (NumPy's convention), which marks it failed."""
    if _svd_gufunc is not None:
        with np.errstate(invalid="ignore"):
            U, sigma, Vt = _svd_gufunc(J, signature="d->ddd")
    else:
        try:
            U, sigma, Vt = np.linalg.svd(J)
        except np.linalg.LinAlgError:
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


def _check_C(C: object) -> float | np.ndarray:
    msg = "C must be a finite scalar or a finite square (n, n) array [1/s] for 'wampler_leifer'"
    if C is None:
        raise InvalidArgumentError(f"{msg}; it has no default (e.g. C = K_D or 1/dt), got None")
    if isinstance(C, bool):
        raise ArgumentTypeError(f"{msg}, got {C!r}")
    try:
        arr = np.array(C, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgumentError(f"{msg}, got {C!r}") from None
    if (
        not np.all(np.isfinite(arr))
        or arr.ndim not in (0, 2)
        or (arr.ndim == 2 and arr.shape[0] != arr.shape[1])
    ):
        raise InvalidArgumentError(f"{msg}, got {C!r}")
    if arr.ndim == 0:
        return float(arr)
    arr.flags.writeable = False
    return arr


class ResolvedAccelerationController:
    """Resolved-acceleration controller: ``controller(J, a, qd) -> LawResult``.

    Args:
        law: one of ``LAW_NAMES``: ``"rac"`` (undamped), ``"darac"`` (eq. 12), ``"drrac"``
            (eqs. 24–26), ``"wampler_leifer"`` (eq. 14).
        damping: ρ (float >= 0) or a schedule ``sigma_min -> rho``; default Lin–Wu, eq. (28).
            For DRRAC it gives ρ_r. Ignored by ``"rac"``.
        dt: control period Δt [s], finite > 0 (DRRAC's backward difference, eq. 21).
        C: Wampler–Leifer's C (= K_D I + B) [1/s], scalar or (n, n); required for that law only.

    Calling it with J (m, n), a* (m,) and q̇ (n,) [rad/s] returns the law's ``LawResult``.
    """

    __slots__ = ("_C", "_damping", "_dt", "_fn", "_law")

    def __init__(
        self,
        law: str,
        damping: float | DampingSchedule = _DEFAULT_DAMPING,
        dt: float = 0.005,
        C: float | np.ndarray | None = None,
    ) -> None:
        if law not in LAW_NAMES:
            raise InvalidArgumentError(f"controller must be one of {LAW_NAMES}, got {law!r}")
        self._law = law
        self._damping = as_damping(damping)
        try:
            self._dt = check.positive("control_period (dt) [s]", dt)
        except ArgumentTypeError as err:  # the law's contract: any bad dt is a ValueError
            raise InvalidArgumentError(str(err)) from None
        self._C = _check_C(C) if law == "wampler_leifer" else C
        self._fn = self._bind()

    def _bind(self) -> Callable[[np.ndarray, np.ndarray, np.ndarray], LawResult]:
        damping = self._damping
        if self._law == "rac":
            return lambda J, a, qd: rac_acceleration(J, a)
        if self._law == "darac":
            return lambda J, a, qd: _solve(J, a, damping, None)
        if self._law == "drrac":
            inv_dt = 1.0 / self._dt
            return lambda J, a, qd: _solve(J, a, damping, qd * inv_dt)
        C = self._C
        if isinstance(C, np.ndarray):
            return lambda J, a, qd: _solve(J, a, damping, C @ qd)
        return lambda J, a, qd: _solve(J, a, damping, qd * C)

    @property
    def law(self) -> str:
        """The law's name, one of ``LAW_NAMES``."""
        return self._law

    @property
    def damping(self) -> DampingSchedule:
        """The damping schedule (a float argument becomes ``ConstantDamping``)."""
        return self._damping

    @property
    def dt(self) -> float:
        """Control period Δt [s]."""
        return self._dt

    @property
    def C(self) -> float | np.ndarray | None:
        """Wampler–Leifer's C [1/s] (None for the other laws unless given)."""
        return self._C

    def __call__(self, J: np.ndarray, a: np.ndarray, qd: np.ndarray) -> LawResult:
        return self._fn(J, a, qd)

    def solve_batch(self, J: np.ndarray, a: np.ndarray, qd: np.ndarray) -> BatchLawResult:
        """The law for N arms at once: J (N, m, n), a* (N, m), q̇ (N, n) [rad/s]. One batched
        SVD; ρ from each arm's σ_min through the schedule; each arm's row has the bits that
        ``self(J[i], a[i], qd[i])`` gives."""
        U, sigma, Vt, failed = _batch_svd(J)
        if self._law == "rac":
            rho = np.zeros(J.shape[0])
        else:
            damping = self._damping
            rho = np.array([float(damping(s)) for s in sigma[:, -1].tolist()])
        if self._law in ("rac", "darac"):
            w = None
        elif self._law == "drrac":
            w = qd * (1.0 / self._dt)
        elif isinstance(self._C, np.ndarray):
            w = np.matmul(self._C, qd[:, :, None])[:, :, 0]
        else:
            w = qd * self._C
        return BatchLawResult(combine(U, sigma, Vt, a, rho, w), sigma, Vt, rho, failed)

    def __repr__(self) -> str:
        return (
            f"ResolvedAccelerationController(law={self._law!r}, damping={self._damping!r}, "
            f"dt={self._dt!r}, C={self._C!r})"
        )
