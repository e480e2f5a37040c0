"""Torque handling under motor limits: the computed torque τ = M q̈* + h (eqs. 3–5) made to fit the
box |τ_i| <= L_i (``docs/actuator-limits.md``). NumPy reference of ``_law.h``'s ``torque_*``.

- ``"clip"``: each joint clipped on its own (what MuJoCo's ``ctrlrange`` does). Inside the
  singular band this reverses the component of q̈ along v_min that DRRAC's damping relies on.
- ``"scale"``: τ = h + s·M q̈* with the largest s in [0, 1] that keeps every |τ_i| <= L_i: the
  acceleration keeps its direction and only its size changes.
- ``"qp"``: the law's own least-squares cost in torque space, q̈ = M⁻¹(τ − h),
  ‖J q̈_d − a*‖² + ρ²‖q̈_d + w‖² + ‖q̈_h − q̈_h*‖² (eq. 13 for DARAC, w = 0; eq. 20 for DRRAC,
  w = q̇/Δt; eq. 14 for Wampler–Leifer, w = C q̇; the held joints h at their PD), minimised over
  the torque box exactly (:func:`box_qp`, an active-set method warm-started from the previous
  tick's active set). Undamped RAC has no unique minimiser there: it is scaled.

Where the bias h alone exceeds a limit, no s >= 0 fits: the torque is clipped and the tick says so
(``fallback``). A qp that reaches its iteration bound falls back to ``"scale"`` and says so too.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["TORQUE_MODES", "BoxQP", "box_qp", "qp_problem", "scale_factor"]

#: The ``torque_mode`` values, in the kernel's enum order.
TORQUE_MODES: tuple[str, ...] = ("clip", "scale", "qp")
#: ρ used by the qp where the schedule gives less (units of J): keeps its Hessian definite for a
#: redundant arm far from singularities, where the law itself is the ρ → 0⁺ limit.
QP_MIN_RHO = 1e-8


def scale_factor(a: np.ndarray, h: np.ndarray, limit: np.ndarray) -> tuple[float, bool]:
    """The largest s in [0, 1] with |h + s·a| <= limit (all (n,), N m), and whether h alone
    exceeds a limit (then no s >= 0 fits and the caller clips)."""
    if np.any(np.abs(h) > limit):
        return 0.0, True
    s = 1.0
    for ai, hi, li in zip(a.tolist(), h.tolist(), limit.tolist()):
        if ai > 0.0:
            bound = (li - hi) / ai
        elif ai < 0.0:
            bound = (-li - hi) / ai
        else:
            continue
        s = min(s, bound)
    return max(s, 0.0), False


class BoxQP(NamedTuple):
    """A box-constrained QP's solution: x (n,), the active set (n,) int8 (−1 at the lower bound,
    +1 at the upper, 0 free), the iterations taken, and whether it met the KKT conditions
    within the bound."""

    x: np.ndarray
    active: np.ndarray
    iterations: int
    converged: bool


def box_qp(H: np.ndarray, g: np.ndarray, lower: np.ndarray, upper: np.ndarray,
           active: np.ndarray, max_iter: int) -> BoxQP:
    """min ½ xᵀHx − gᵀx subject to lower <= x <= upper, H (n, n) positive definite: a primal
    active-set method from the warm start ``active`` (its free entries start at the box's
    projection of the unconstrained optimum). Finite: each iteration fixes a blocking bound or
    frees the bound of the most negative multiplier."""
    W = np.asarray(active, dtype=np.int8).copy()
    x = np.clip(np.linalg.solve(H, g), lower, upper)
    x[W < 0], x[W > 0] = lower[W < 0], upper[W > 0]
    for it in range(1, max_iter + 1):
        free = W == 0
        target = x.copy()
        if free.any():
            rhs = g[free] - H[np.ix_(free, ~free)] @ x[~free]
            target[free] = np.linalg.solve(H[np.ix_(free, free)], rhs)
        step = target - x
        alpha, block = 1.0, -1
        for i in np.flatnonzero(free & (step != 0.0)).tolist():
            bound = upper[i] if step[i] > 0.0 else lower[i]
            reach = (bound - x[i]) / step[i]
            if reach < alpha:
                alpha, block = reach, i
        x = np.clip(x + alpha * step if block >= 0 else target, lower, upper)  # ulps of the step
        if block >= 0:
            x[block] = upper[block] if step[block] > 0.0 else lower[block]
            W[block] = 1 if step[block] > 0.0 else -1
            continue
        grad = H @ x - g
        multiplier = np.where(W < 0, grad, np.where(W > 0, -grad, 0.0))
        worst = int(np.argmin(multiplier))
        if multiplier[worst] >= -1e-12 * (1.0 + np.abs(g).max()):
            return BoxQP(x, W, it, True)
        W[worst] = 0
    return BoxQP(x, W, max_iter, False)


def qp_problem(Minv: np.ndarray, h: np.ndarray, A: np.ndarray, b: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """H, g of the torque-space cost ‖A q̈ − b‖², q̈ = M⁻¹(τ − h): with G = A M⁻¹,
    ‖G τ − (b + G h)‖², so H = GᵀG and g = Gᵀ(b + G h). ``Minv`` (n, n), ``h`` (n,),
    ``A`` (rows, n), ``b`` (rows,)."""
    G = A @ Minv
    c = b + G @ h
    return G.T @ G, G.T @ c
