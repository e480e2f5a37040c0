"""Unit quaternions ``[w, x, y, z]`` (MuJoCo's order) and rotations: the one module for them.

Matrix conversions use MuJoCo's own helpers (``mju_quat2Mat``, ``mju_mat2Quat``); the products are
written out on Python floats (the same IEEE operations as NumPy's, without its per-call cost on
4-element arrays), since the pose task calls them every control tick.
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = [
    "mat_to_quat",
    "quat_conjugate",
    "quat_multiply",
    "quat_to_mat",
    "quat_to_rotvec",
    "quaternion_angle",
    "rotvec_to_quat",
]


def _hamilton(pw, px, py, pz, qw, qx, qy, qz) -> tuple:
    """The Hamilton product's four components, for floats or arrays alike (the same operations
    in the same order, so the same bits either way)."""
    return (
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    )


def quat_multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product p ⊗ q of quaternions ``[w, x, y, z]``, shape (4,) or stacks (..., 4)."""
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    if p.ndim == q.ndim == 1:  # one product: Python floats cost a fifth of NumPy's calls
        return np.array(_hamilton(*p.tolist(), *q.tolist()))
    p, q = np.broadcast_arrays(p, q)
    out = np.empty(p.shape)
    flat = out.reshape(-1, 4)
    flat[:, 0], flat[:, 1], flat[:, 2], flat[:, 3] = _hamilton(*p.reshape(-1, 4).T,
                                                               *q.reshape(-1, 4).T)
    return out


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    """Conjugate (inverse, for a unit quaternion) of ``[w, x, y, z]``: ``[w, −x, −y, −z]``;
    (4,) or (..., 4)."""
    conj = np.array(q, dtype=float)
    np.negative(conj[..., 1:], out=conj[..., 1:])
    return conj


def quat_to_mat(quat: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of a unit quaternion (4,)."""
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


def mat_to_quat(mat: np.ndarray) -> np.ndarray:
    """Unit quaternion [w, x, y, z] of a rotation matrix (3, 3) or (9,), sign chosen so w >= 0."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(mat, dtype=float).ravel())
    return -quat if quat[0] < 0.0 else quat


def quat_to_rotvec(quat: np.ndarray) -> np.ndarray:
    """Rotation vector θu (rad, |θ| ≤ π), shape (3,), of a unit quaternion."""
    q = quat if quat[0] >= 0.0 else -quat
    s = float(np.linalg.norm(q[1:]))
    if s < 1e-15:
        return 2.0 * q[1:]
    return (2.0 * np.arctan2(s, q[0]) / s) * q[1:]


def rotvec_to_quat(rotvec: np.ndarray) -> np.ndarray:
    """Unit quaternion of a rotation vector θu (rad): (3,) → (4,), or a stack (N, 3) → (N, 4),
    each row by the same operations whatever N is."""
    r = np.asarray(rotvec, dtype=float)
    rows = r.reshape(-1, 3)
    theta = np.sqrt(np.matmul(rows[:, None, :], rows[:, :, None])[:, 0, 0])
    out = np.empty((rows.shape[0], 4))
    small = theta < 1e-15
    if small.any():
        big = ~small
        half = 0.5 * theta[big]
        out[big, 0] = np.cos(half)
        out[big, 1:] = np.sin(half)[:, None] * rows[big] / theta[big, None]
        out[small, 0] = 1.0
        out[small, 1:] = 0.5 * rows[small]
        out[small] /= np.sqrt(1.0 + 0.25 * theta[small] * theta[small])[:, None]
    else:
        half = 0.5 * theta
        out[:, 0] = np.cos(half)
        out[:, 1:] = np.sin(half)[:, None] * rows / theta[:, None]
    return out[0] if r.ndim == 1 else out


def quaternion_angle(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Rotation angle (rad, in [0, π]) between unit quaternions, row-wise; sign-invariant.

    Uses 4·atan2(‖q1 − s q2‖, ‖q1 + s q2‖) with s = sign(q1·q2), accurate at small angles.
    Inputs are normalised; shapes (..., 4).
    """
    a = np.asarray(q1, dtype=float)
    b = np.asarray(q2, dtype=float)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    s = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0.0, -1.0, 1.0)
    return 4.0 * np.arctan2(np.linalg.norm(a - s * b, axis=-1), np.linalg.norm(a + s * b, axis=-1))
