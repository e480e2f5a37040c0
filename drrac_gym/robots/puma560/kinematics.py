"""PUMA 560 kinematics in pure NumPy: frames, forward kinematics, Jacobians.

Frames and conventions
----------------------
Standard DH as in Corke's Robotics Toolbox (``Puma560``), with the parameters of
:mod:`drrac_gym.robots.puma560.params`. Frame {0} is at the shoulder (intersection of joint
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
"""

from __future__ import annotations

import numpy as np

from drrac_gym.robots.puma560.params import (
    A2,
    A3,
    D3,
    D4,
    DH_A,
    DH_ALPHA,
    DH_D,
)

#: Forearm length from the elbow axis to the wrist centre, and its angle φ from x3 direction.
L2 = A2
L3 = float(np.hypot(A3, D4))
PHI3 = float(np.arctan2(D4, A3))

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


__all__ = [
    "L2",
    "L3",
    "PHI3",
    "base_to_paper",
    "dh_transform",
    "fk",
    "flange_jacobian",
    "link_transforms",
    "paper_to_base",
    "wrist_centre",
    "wrist_centre_jacobian",
]
