"""PUMA 560 kinematics in pure NumPy: FK, Jacobians, closed-form IK, wrist-centre workspace.

Frames and conventions
----------------------
Standard DH as in Corke's Robotics Toolbox (``Puma560``), with the parameters of
:mod:`drrac_gym.robots.puma560_params`. Frame {0} is at the shoulder (intersection of joint
axes 1 and 2), z up along joint 1; in the MuJoCo model it sits at world (0, 0, 0.672) with
axes parallel to the world's. ``QZ`` = 0 is the L shape, ``QR`` = (0, π/2, −π/2, 0, 0, 0) is
straight up with the wrist centre at (a3, −d3, a2 + d4) = (0.0203, −0.15005, 0.8636).
The flange (DH frame {6}) has d6 = 0, so its origin *is* the wrist centre (origin of frames
{4} and {5}, where the three wrist axes meet).

The paper's frame (Craig's)
---------------------------
The paper (Lin & Wu's DRRAC, 1997) uses Craig's PUMA frames, whose base frame is this one
rotated by π about z: a paper point (x, y, z) is (−x, −y, z) here (:func:`paper_to_base`,
:func:`base_to_paper`; the map is its own inverse). Its experiment-3 target
(−0.0203, 0.1501, 0.8649) was computed with an older d4 = 0.43307 m; with the consensus
d4 = 0.4318 that exact point lies about 1 mm out of reach, so the reproduction uses the wrist
centre of ``QR`` instead, which is what the paper meant (arm straight up, q5 = 0).

Wrist-centre position in frame {0} (derived from the DH chain)::

    r = a2 c2 + a3 c23 − d4 s23        h = a2 s2 + a3 s23 + d4 c23
    p = (c1 r + s1 d3,  s1 r − c1 d3,  h)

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

from drrac_gym.robots.puma560_params import (
    A2,
    A3,
    D3,
    D4,
    DH_A,
    DH_ALPHA,
    DH_D,
    QLIM,
    QN,
    QR,
    QS,
    QZ,
)

#: Forearm length from the elbow axis to the wrist centre, and its angle φ from x3 direction.
L2 = A2
L3 = float(np.hypot(A3, D4))
PHI3 = float(np.arctan2(D4, A3))

_ARMS = ("right", "left")
_ELBOWS = ("up", "down")
_WRISTS = ("noflip", "flip")


def paper_to_base(x) -> np.ndarray:
    """Map a point from the paper's (Craig's) PUMA base frame to DH frame {0}: (x, y, z) → (−x, −y, z).

    Craig's base frame is frame {0} rotated by π about z (both at the shoulder, z up). Also works
    on arrays of shape (..., 3). Note the paper's experiment-3 target uses an older d4 (0.43307 m)
    and is about 1 mm out of reach with the consensus d4; use the wrist centre of ``QR``.
    """
    x = np.asarray(x, dtype=float)
    if x.shape[-1] != 3:
        raise ValueError(f"expected a point with 3 coordinates, got shape {x.shape}")
    return x * np.array([-1.0, -1.0, 1.0])


def base_to_paper(x) -> np.ndarray:
    """Inverse of :func:`paper_to_base` (the same map: a rotation by π about z)."""
    return paper_to_base(x)


def _as_q(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape != (6,):
        raise ValueError(f"expected 6 joint angles, got shape {q.shape}")
    return q


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH link transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def link_transforms(q) -> np.ndarray:
    """Poses of DH frames {1}..{6} in frame {0}: array (6, 4, 4)."""
    q = _as_q(q)
    out = np.empty((6, 4, 4))
    T = np.eye(4)
    for i in range(6):
        T = T @ dh_transform(q[i], DH_D[i], DH_A[i], DH_ALPHA[i])
        out[i] = T
    return out


def fk(q) -> np.ndarray:
    """Flange pose (DH frame {6}) in frame {0}, 4x4. Its origin is the wrist centre (d6 = 0)."""
    return link_transforms(q)[5]


def _arm_plane(q1: float, q2: float, q3: float) -> tuple[float, float]:
    r = A2 * np.cos(q2) + A3 * np.cos(q2 + q3) - D4 * np.sin(q2 + q3)
    h = A2 * np.sin(q2) + A3 * np.sin(q2 + q3) + D4 * np.cos(q2 + q3)
    return r, h


def wrist_centre(q) -> np.ndarray:
    """Wrist-centre position (3,) in frame {0}; depends on q1..q3 only (accepts 3 or 6 angles)."""
    q = np.asarray(q, dtype=float)
    if q.shape not in ((3,), (6,)):
        raise ValueError(f"expected 3 or 6 joint angles, got shape {q.shape}")
    r, h = _arm_plane(q[0], q[1], q[2])
    c1, s1 = np.cos(q[0]), np.sin(q[0])
    return np.array([c1 * r + s1 * D3, s1 * r - c1 * D3, h])


def wrist_centre_jacobian(q) -> np.ndarray:
    """Jacobian (3, 6) of the wrist-centre position in frame {0} (columns 4–6 are zero)."""
    q = _as_q(q) if np.ndim(q) and np.shape(q)[0] == 6 else np.r_[np.asarray(q, float), 0, 0, 0]
    q1, q2, q3 = q[:3]
    c1, s1 = np.cos(q1), np.sin(q1)
    s23, c23 = np.sin(q2 + q3), np.cos(q2 + q3)
    r, h = _arm_plane(q1, q2, q3)
    p = wrist_centre(q)
    r3 = -A3 * s23 - D4 * c23
    h3 = A3 * c23 - D4 * s23
    J = np.zeros((3, 6))
    J[:, 0] = [-p[1], p[0], 0.0]
    J[:, 1] = [-c1 * h, -s1 * h, r]
    J[:, 2] = [c1 * r3, s1 * r3, h3]
    return J


def flange_jacobian(q) -> np.ndarray:
    """Geometric Jacobian (6, 6) in frame {0}: rows [wrist-centre linear velocity; angular velocity].

    The wrist axes pass through the wrist centre, so the linear rows of columns 4–6 are zero;
    angular column i is the joint axis z_{i-1}.
    """
    q = _as_q(q)
    Ts = link_transforms(q)
    J = np.zeros((6, 6))
    J[:3] = wrist_centre_jacobian(q)
    J[3:, 0] = [0.0, 0.0, 1.0]
    for i in range(1, 6):
        J[3:, i] = Ts[i - 1][:3, 2]
    return J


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
    """Object interface to this module's functions (for code that wants a robot object)."""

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


class Puma560WristWorkspace:
    """Reachable set of the PUMA 560 wrist centre (joint limits ignored), in frame {0}.

    The wrist centre is ``(c1 r + s1 d3, s1 r − c1 d3, h)`` with ``(r, h)`` reachable by a
    planar 2-link arm of lengths L2 = a2 and L3 = sqrt(a3² + d4²): the annulus
    r_min = |L2 − L3| ≤ ‖(r, h)‖ ≤ r_max = L2 + L3. So a point is reachable iff its horizontal
    distance from the joint-1 axis is at least d3 and, with ρ = sqrt(x² + y² − d3²),
    r_min ≤ ‖(ρ, z)‖ ≤ r_max. Equivalently: the spherical shell
    sqrt(r_min² + d3²) ≤ ‖x‖ ≤ sqrt(r_max² + d3²) minus the open cylinder of radius d3 about z.
    The cylinder's surface is the "singular circle" of the paper (q1..q3 Jacobian singular: the
    arm plane's normal offset); the outer sphere is the stretched-arm singularity. (r_min is
    only 0.48 mm here, so the inner sphere barely pokes out of the cylinder at z ≈ 0.)

    Joint limits (Wang & Chen, in :data:`QLIM`) shrink it. Most of all q3 ∈ [−225°, 45°]:
    q3 + φ ∈ [−137.7°, 132.3°], so the elbow cannot fold far and points with
    ‖(ρ, z)‖ < 0.312 m (a ball-like core around the shoulder; 0.349 m on the branches with
    q3 + φ > 0: right-down, left-up) are unreachable instead of r_min = 0.5 mm; q2 ∈ [−45°, 225°] removes
    some low points; q1 ∈ ±160° leaves each arm branch a 40° wedge of azimuths it cannot face
    (the other branch covers it). By sampling, about 7 % of the shell within 0.9 m is lost. This
    class ignores the limits (the paper's workspace boundary is the kinematic one, and its
    experiments lie where the limits do not bind); check a configuration with
    :func:`within_limits`.
    """

    def __init__(self) -> None:
        self.d3 = D3
        self.r_min = abs(L2 - L3)
        self.r_max = L2 + L3
        self.R_in = float(np.hypot(self.r_min, D3))
        self.R_out = float(np.hypot(self.r_max, D3))

    def contains(self, x, tol: float = 1e-12) -> bool | np.ndarray:
        """True for reachable points; accepts (3,) or (..., 3) (then an array of bools)."""
        x = np.asarray(x, dtype=float)
        R2 = x[..., 0] ** 2 + x[..., 1] ** 2
        n = np.sqrt(R2 + x[..., 2] ** 2)
        ok = (np.sqrt(R2) >= self.d3 - tol) & (n >= self.R_in - tol) & (n <= self.R_out + tol)
        return bool(ok) if ok.ndim == 0 else ok

    def project(self, x) -> np.ndarray:
        """Nearest reachable point (Euclidean) to ``x`` (3,); ``x`` itself if reachable.

        Candidates: the same-azimuth point on the cylinder, the radial projections onto the two
        spheres, and the same-azimuth points on the four edge circles; the nearest valid one
        wins. On the joint-1 axis every azimuth is equally near; the −y side (that of ``QR``)
        is chosen.
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (3,) or not np.all(np.isfinite(x)):
            raise ValueError(f"expected a finite 3-vector, got {x!r}")
        if self.contains(x, tol=0.0):
            return x.copy()
        R = np.hypot(x[0], x[1])
        u = x[:2] / R if R > 1e-15 else np.array([0.0, -1.0])
        zi, zo = self.r_min, self.r_max
        cands = [np.r_[self.d3 * u, x[2]]]
        cands += [np.r_[self.d3 * u, s * z] for z in (zi, zo) for s in (1.0, -1.0)]
        n = np.linalg.norm(x)
        if n > 1e-15:
            cands += [x * (self.R_out / n), x * (self.R_in / n)]
        best, best_d = None, np.inf
        for c in cands:
            if self.contains(c, tol=1e-12):
                d = np.linalg.norm(c - x)
                if d < best_d:
                    best, best_d = c, d
        assert best is not None  # the edge circles are always valid
        return best

    def distance(self, x) -> float:
        """Euclidean distance from ``x`` to the reachable set (0 inside)."""
        x = np.asarray(x, dtype=float)
        return float(np.linalg.norm(self.project(x) - x))

    def project_inside(self, x, margin: float = 0.0) -> np.ndarray:
        """Nearest point of the reachable set shrunk by ``margin`` (m), as the two-link
        ``Annulus.project_inside``: horizontal distance from the joint-1 axis at least
        d3 + margin and arm-plane distance ‖(ρ, z)‖ at most r_max − margin (the 0.5 mm inner
        sphere is ignored). In the (R, z) half-plane that set is a disc cut by R ≥ d3 + margin
        (convex), so the nearest point keeps the azimuth; a point on the axis goes to the −y side.
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (3,) or not np.all(np.isfinite(x)):
            raise ValueError(f"expected a finite 3-vector, got {x!r}")
        a = self.d3 + margin
        S2 = (self.r_max - margin) ** 2 + self.d3**2
        if not (margin >= 0.0 and margin < self.r_max and a * a <= S2):
            raise ValueError(f"margin must be in [0, ~{self.r_max / 2:.3f}] m, got {margin!r}")
        R = float(np.hypot(x[0], x[1]))
        u = x[:2] / R if R > 1e-15 else np.array([0.0, -1.0])
        r, z = R, float(x[2])
        r = max(r, a)
        n2 = r * r + z * z
        if n2 > S2:
            scale = np.sqrt(S2 / n2)
            r, z = r * scale, z * scale
            if r < a:
                r, z = a, float(np.copysign(np.sqrt(max(S2 - a * a, 0.0)), x[2]))
        return np.r_[r * u, z]

    def detour_waypoint(self, start, goal, margin: float = 0.0) -> np.ndarray | None:
        """Waypoint around the unreachable cylinder when the horizontal projection of the
        segment ``start → goal`` comes closer than d3 + margin/2 to the joint-1 axis, else None:
        the planar :func:`~drrac_gym.robots.workspace.circle_detour` on the circle of radius
        d3 + margin, its height interpolated between start and goal by horizontal path length,
        then :meth:`project_inside` with ``margin``."""
        from drrac_gym.robots.workspace import circle_detour

        s, g = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        w = circle_detour(s[:2], g[:2], self.d3 + margin, self.d3 + 0.5 * margin)
        if w is None:
            return None
        a, b = float(np.linalg.norm(w - s[:2])), float(np.linalg.norm(g[:2] - w))
        z = s[2] + (g[2] - s[2]) * (a / (a + b) if a + b > 0.0 else 0.0)
        return self.project_inside(np.r_[w, z], margin)


__all__ = [
    "A2",
    "A3",
    "D3",
    "D4",
    "L2",
    "L3",
    "PHI3",
    "QLIM",
    "QN",
    "QR",
    "QS",
    "QZ",
    "Puma560Kinematics",
    "Puma560WristWorkspace",
    "base_to_paper",
    "dh_transform",
    "fk",
    "flange_jacobian",
    "ik_pose",
    "ik_wrist_centre",
    "link_transforms",
    "paper_to_base",
    "within_limits",
    "wrap_to_limits",
    "wrist_centre",
    "wrist_centre_jacobian",
]
