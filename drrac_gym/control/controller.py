"""A resolved-acceleration controller object: one law, its damping, Δt and C, bound once."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from drrac_gym import validation as check
from drrac_gym.errors import ArgumentTypeError, InvalidArgumentError

from .damping import DampingSchedule, LinWuDamping, as_damping
from .laws import LAW_NAMES, LAWS, LawResult, batch_svd, combine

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

    __slots__ = ("_C", "_damping", "_dt", "_law", "_row")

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
        self._row = LAWS[law]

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
        out = self.solve_batch(np.asarray(J, dtype=float)[None], np.asarray(a, dtype=float)[None],
                               np.asarray(qd, dtype=float)[None])
        if out.failed[0]:
            raise np.linalg.LinAlgError("SVD did not converge")
        return LawResult(out.qdd[0], out.sigma[0], out.Vt[0], float(out.rho[0]))

    def solve_batch(self, J: np.ndarray, a: np.ndarray, qd: np.ndarray) -> BatchLawResult:
        """The law for N arms at once: J (N, m, n), a* (N, m), q̇ (N, n) [rad/s]. One batched
        SVD; ρ from each arm's σ_min through the schedule; each arm's row has the bits that
        ``self(J[i], a[i], qd[i])`` gives."""
        U, sigma, Vt, failed = batch_svd(J)
        if self._row.damped:
            damping = self._damping
            rho = np.array([float(damping(s)) for s in sigma[:, -1].tolist()])
        else:
            rho = np.zeros(J.shape[0])
        w = self._row.rate(qd, self._dt, self._C)
        return BatchLawResult(combine(U, sigma, Vt, a, rho, w), sigma, Vt, rho, failed)

    def __repr__(self) -> str:
        return (
            f"ResolvedAccelerationController(law={self._law!r}, damping={self._damping!r}, "
            f"dt={self._dt!r}, C={self._C!r})"
        )
