"""Closed-form inverse kinematics of the PUMA 560 on a named branch, and joint-limit wrapping.

IK branch labels follow the toolbox: "right" arm is r > 0 (q1 = atan2(y, x) + asin(d3/R), the
side of ``QR``), "left" is r < 0; "up" puts the elbow above the shoulder–wrist line in the arm
plane (for the right arm sin(q3 + φ) < 0 with φ = atan2(d4, a3); ``QR``'s side);
wrist "noflip" has q5 ≤ 0 and "flip" q5 ≥ 0 (the toolbox's ``eul()`` / ``eul(flip=True)``:
since R36 = Rz(q4) Ry(−q5) Rz(q6), the ZYZ middle angle is −q5).
The elbow labels are geometric and put ``QR`` on the "right, up" side, as the toolbox's
documentation does; note that a literal reading of the toolbox's ``Puma560.ikine_a`` helper
(``n2 = -1`` for "r" + "u", q2 = atan2(z, r) − ψ) selects the other elbow. With these labels the
paper's start (−0.1, 0.2, 0.8), tool z up, "right", "up", "flip" is
q ≈ (−21.29°, 97.30°, −125.31°, 0°, 28.01°, 21.29°).
"""

from __future__ import annotations

import numpy as np

from drrac_gym.robots.puma560.kinematics import (
    L2,
    L3,
    PHI3,
    fk,
    flange_jacobian,
    link_transforms,
    wrist_centre,
    wrist_centre_jacobian,
)
from drrac_gym.robots.puma560.params import D3, QLIM, QN, QR, QS, QZ

__all__ = [
    "Puma560Kinematics",
    "ik_pose",
    "ik_wrist_centre",
    "within_limits",
    "wrap_to_limits",
]

_ARMS = ("right", "left")
_ELBOWS = ("up", "down")
_WRISTS = ("noflip", "flip")


def _check_choice(value: str, allowed: tuple[str, ...], what: str) -> None:
    if value not in allowed:
        raise ValueError(f"{what} must be one of {allowed}, got {value!r}")


def wrap_to_limits(q, qlim=QLIM) -> np.ndarray:
    """Wrap angles to (−π, π], then shift by ±2π where that brings a joint inside ``qlim``."""
    q = np.asarray(q, dtype=float)
    qlim = np.asarray(qlim, dtype=float)[: q.shape[0]]
    q = np.mod(q + np.pi, 2 * np.pi) - np.pi
    q = np.where(q == -np.pi, np.pi, q)
    for k in (2 * np.pi, -2 * np.pi, 4 * np.pi, -4 * np.pi):
        outside = (q < qlim[:, 0]) | (q > qlim[:, 1])
        cand = q + k
        ok = (cand >= qlim[:, 0]) & (cand <= qlim[:, 1])
        q = np.where(outside & ok, cand, q)
    return q


def within_limits(q, qlim=QLIM, tol: float = 0.0) -> bool:
    """True if every joint of ``q`` lies inside ``qlim`` (± ``tol``)."""
    q = np.asarray(q, dtype=float)
    qlim = np.asarray(qlim, dtype=float)[: q.shape[0]]
    return bool(np.all(q >= qlim[:, 0] - tol) and np.all(q <= qlim[:, 1] + tol))


def ik_wrist_centre(p, arm: str = "right", elbow: str = "up") -> np.ndarray:
    """Closed-form q1..q3 (3,) placing the wrist centre at ``p`` (frame {0}).

    Angles are wrapped by :func:`wrap_to_limits` (FK is 2π-periodic; the result is not checked
    against the joint limits). Raises ``ValueError`` if ``p`` is outside the reachable shell
    (closer than d3 to the joint-1 axis, or arm-plane distance outside [|L2 − L3|, L2 + L3]).
    Points on the joint-1 axis are excluded with the cylinder; on the boundary the two branches
    coincide.
    """
    _check_choice(arm, _ARMS, "arm")
    _check_choice(elbow, _ELBOWS, "elbow")
    p = np.asarray(p, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"expected a finite 3-vector, got {p!r}")
    x, y, z = p
    R2 = x * x + y * y
    tol = 1e-12
    if R2 < D3 * D3 - tol:
        raise ValueError(
            f"unreachable: wrist centre {p} is {np.sqrt(R2):.6g} m from the joint-1 axis "
            f"(< d3 = {D3})"
        )
    rho = np.sqrt(max(R2 - D3 * D3, 0.0))
    r = rho if arm == "right" else -rho
    q1 = np.arctan2(y, x) + np.arctan2(D3, r)
    s2 = r * r + z * z
    c = (s2 - L2 * L2 - L3 * L3) / (2 * L2 * L3)
    if c > 1 + 1e-12 or c < -1 - 1e-12:
        raise ValueError(
            f"unreachable: wrist centre {p} is {np.sqrt(s2):.6g} m from the shoulder in the arm "
            f"plane (outside [{abs(L2 - L3):.6g}, {L2 + L3:.6g}])"
        )
    beta = np.arccos(np.clip(c, -1.0, 1.0))  # |q3 + φ|
    # Right arm, elbow up: the forearm turns clockwise from the upper arm (q3 + φ < 0).
    sign = -1.0 if (arm == "right") == (elbow == "up") else 1.0
    b = sign * beta
    q2 = np.arctan2(z, r) - np.arctan2(L3 * np.sin(b), L2 + L3 * np.cos(b))
    q3 = b - PHI3
    return wrap_to_limits(np.array([q1, q2, q3]))


def ik_pose(p_wc, R, arm: str = "right", elbow: str = "up", wrist: str = "noflip") -> np.ndarray:
    """Closed-form q (6,) with the wrist centre at ``p_wc`` and flange orientation ``R`` (3x3).

    ``wrist="noflip"`` gives q5 ≤ 0, ``"flip"`` q5 ≥ 0 (the toolbox's labels). At the wrist
    singularity (q5 = 0) q4 is set to 0 and q6 takes the whole rotation. Raises ``ValueError``
    for an unreachable wrist centre or an invalid rotation matrix.
    """
    _check_choice(wrist, _WRISTS, "wrist")
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise ValueError("R must be a finite 3x3 rotation matrix")
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise ValueError("R must be a rotation matrix (orthonormal, det +1)")
    q123 = ik_wrist_centre(p_wc, arm, elbow)
    T3 = link_transforms(np.r_[q123, 0.0, 0.0, 0.0])[2]
    M = T3[:3, :3].T @ R  # = Rz(q4) Ry(-q5) Rz(q6)
    st = np.hypot(M[0, 2], M[1, 2])
    if st < 1e-12:  # wrist singular: only q4 + q6 (q5 = 0) or q6 - q4 (q5 = ±π) is defined
        q4 = 0.0
        if M[2, 2] > 0:
            q5, q6 = 0.0, np.arctan2(M[1, 0], M[0, 0])
        else:  # M = Ry(π) Rz(q6)
            q5 = np.pi if wrist == "flip" else -np.pi
            q6 = np.arctan2(M[1, 0], -M[0, 0])
    elif wrist == "noflip":  # ZYZ middle angle theta = -q5 in [0, π]
        q4 = np.arctan2(M[1, 2], M[0, 2])
        q5 = -np.arctan2(st, M[2, 2])
        q6 = np.arctan2(M[2, 1], -M[2, 0])
    else:
        q4 = np.arctan2(-M[1, 2], -M[0, 2])
        q5 = np.arctan2(st, M[2, 2])
        q6 = np.arctan2(-M[2, 1], M[2, 0])
    return np.r_[q123, wrap_to_limits(np.array([q4, q5, q6]), QLIM[3:])]


class Puma560Kinematics:
    """Object interface to the kinematics (:mod:`~drrac_gym.robots.puma560.kinematics`) and
    this module's IK (for code that wants a robot object)."""

    qlim = QLIM
    qz, qr, qs, qn = QZ, QR, QS, QN

    fk = staticmethod(fk)
    link_transforms = staticmethod(link_transforms)
    wrist_centre = staticmethod(wrist_centre)
    wrist_centre_jacobian = staticmethod(wrist_centre_jacobian)
    flange_jacobian = staticmethod(flange_jacobian)
    ik_wrist_centre = staticmethod(ik_wrist_centre)
    ik_pose = staticmethod(ik_pose)
    within_limits = staticmethod(within_limits)
