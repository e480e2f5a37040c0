"""Forward kinematics and the geometric Jacobian of the Panda (modified DH, :mod:`.params`).

Frames: ``T_{i-1,i} = Rx(α_{i-1}) Tx(a_{i-1}) Rz(q_i) Tz(d_i)``; the end-effector frame is the
flange ``Tz(0.107)`` past frame 7, moved a further ``ee_offset`` (m) along its z axis. All
functions take a stack of configurations q (..., 7) [rad] and return base-frame (frame 0)
quantities; they are the analytic counterpart of the MuJoCo model (the tests check one against
the other).
"""

from __future__ import annotations

import numpy as np

from drrac_gym.robots.panda.params import DH, FLANGE_D

__all__ = ["ee_pose", "frames", "jacobian"]


def _link(a: float, d: float, alpha: float, q: np.ndarray) -> np.ndarray:
    """T_{i-1,i} (..., 4, 4) for the joint angles q (...)."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    c, s = np.cos(q), np.sin(q)
    T = np.zeros((*q.shape, 4, 4))
    T[..., 0, 0], T[..., 0, 1], T[..., 0, 3] = c, -s, a
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2], T[..., 1, 3] = s * ca, c * ca, -sa, -sa * d
    T[..., 2, 0], T[..., 2, 1], T[..., 2, 2], T[..., 2, 3] = s * sa, c * sa, ca, ca * d
    T[..., 3, 3] = 1.0
    return T


def frames(q: np.ndarray, ee_offset: float = 0.0) -> np.ndarray:
    """Poses (..., 8, 4, 4) of frames 1–7 and of the end-effector in frame 0."""
    q = np.asarray(q, dtype=float)
    out = np.empty((*q.shape[:-1], 8, 4, 4))
    T = np.broadcast_to(np.eye(4), (*q.shape[:-1], 4, 4))
    for i, (a, d, alpha) in enumerate(DH):
        T = T @ _link(a, d, alpha, q[..., i])
        out[..., i, :, :] = T
    ee = np.eye(4)
    ee[2, 3] = FLANGE_D + ee_offset
    out[..., 7, :, :] = T @ ee
    return out


def ee_pose(q: np.ndarray, ee_offset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """End-effector position (..., 3) [m] and rotation matrix (..., 3, 3) in frame 0."""
    T = frames(q, ee_offset)[..., 7, :, :]
    return T[..., :3, 3], T[..., :3, :3]


def jacobian(q: np.ndarray, ee_offset: float = 0.0) -> np.ndarray:
    """Geometric Jacobian (..., 6, 7) of the end-effector, [J_v (m/rad); J_ω (1)], frame 0:
    column i is [z_i × (p_ee − p_i); z_i] with z_i, p_i the axis and origin of frame i."""
    F = frames(q, ee_offset)
    z, p = F[..., :7, :3, 2], F[..., :7, :3, 3]
    lever = F[..., 7:8, :3, 3] - p
    return np.concatenate([np.cross(z, lever), z], axis=-1).swapaxes(-1, -2)
