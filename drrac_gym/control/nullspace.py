"""The null-space posture task of a redundant arm: a joint-space PD that the task never sees.

With the task Jacobian J (m × n, m < n) and its SVD J = U Σ Vᵀ, the rows m..n−1 of Vᵀ span the
null space of J; N = V_N V_Nᵀ is the orthogonal projector onto it (N = I − J⁺J wherever J has
full row rank). The posture task adds

    q̈*  ←  q̈*_law + N (K_n (q_rest − q) − D_n q̇)                                     (P)

to the law's joint acceleration (DARAC eq. 12, DRRAC eq. 24, ...), K_n = ``kp`` [1/s²],
D_n = ``kd`` [1/s]. Since J N = 0 it leaves the commanded task acceleration J q̈* unchanged
(the task rows are exact; at a singular configuration the projector stays on V_N, so the posture
never acts along a singular direction of the range). In the null space itself the laws differ:

- DARAC (and RAC) put no acceleration there, so with (P) the null-space joint motion obeys the
  PD, ``N q̈ = N (K_n (q_rest − q) − D_n q̇)``; without it a null-space velocity never decays.
- DRRAC's rate term (eq. 26, σ_i = 0 on null-space rows) commands ``−N q̇ / Δt``: it removes the
  null-space velocity in one control period. With (P) the null-space rate after a period is
  ``Δt N (K_n (q_rest − q) − D_n q̇)``, a first-order approach to ``q_rest`` at about
  ``K_n Δt`` per second (K_n = 300 1/s² at Δt = 3 ms: about 0.9 /s).

``kp = kd = 0`` (the default) is the paper's law.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from drrac_gym import validation as check

__all__ = ["NullspacePosture", "nullspace_acceleration", "posture"]


def nullspace_acceleration(Vt: np.ndarray, rank: int, q: np.ndarray, qd: np.ndarray,
                           q_rest: np.ndarray, kp: float, kd: float) -> np.ndarray:
    """The posture term of eq. (P) for N arms: V_N V_Nᵀ (kp (q_rest − q) − kd q̇) (N, n)
    [rad/s²], with V_N the rows ``rank``.. of each arm's Vᵀ (N, n, n); q, q̇ (N, n) [rad, rad/s],
    q_rest (n,) [rad]."""
    null = Vt[:, rank:, :]
    pd = kp * (q_rest - q) - kd * qd
    along = np.matmul(null, pd[:, :, None])
    return np.matmul(null.transpose(0, 2, 1), along)[:, :, 0]


@dataclass(frozen=True, eq=False)
class NullspacePosture:
    """Eq. (P)'s gains ``kp`` [1/s²], ``kd`` [1/s] and rest posture ``q_rest`` (nv,) [rad] (the
    driven joints' entries are used)."""

    kp: float
    kd: float
    q_rest: np.ndarray


def posture(kp: Any, kd: Any, q_rest: Any, n: int) -> NullspacePosture | None:
    """The checked posture task (``nullspace_kp``, ``nullspace_kd`` >= 0; ``q_rest`` n joint
    angles [rad], or None for zeros), or None when both gains are 0 (the paper's law)."""
    kp = check.positive("nullspace_kp", kp, allow_zero=True)
    kd = check.positive("nullspace_kd", kd, allow_zero=True)
    rest = np.zeros(n) if q_rest is None else check.finite_vector("q_rest", q_rest, n)
    if kp == 0.0 and kd == 0.0:
        return None
    rest.flags.writeable = False
    return NullspacePosture(kp, kd, rest)
