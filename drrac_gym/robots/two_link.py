"""Analytic kinematics of the planar two-link arm of the paper (section 3.3).

Joint angles ``q = (q1, q2)`` in rad, ``q1`` from the base x-axis, ``q2`` relative to link 1;
tip position ``x = (x, y)`` in m, in the base frame at joint 1. Link lengths 0.55 m and 0.45 m.
The Jacobian is singular when ``sin q2 = 0``: stretched (tip on the circle r = 1.0 m) or folded
(r = 0.1 m).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drrac_gym.robots.workspace import Annulus


@dataclass(frozen=True)
class TwoLinkKinematics:
    """Forward/inverse kinematics, Jacobian and workspace of a planar 2R arm.

    Parameters
    ----------
    l1, l2 : link lengths (m), ``l1 > l2 > 0``.
    """

    l1: float = 0.55
    l2: float = 0.45
    workspace: Annulus = field(init=False)

    def __post_init__(self) -> None:
        if not (self.l1 > self.l2 > 0.0):
            raise ValueError(f"TwoLinkKinematics needs l1 > l2 > 0, got {self.l1}, {self.l2}")
        object.__setattr__(self, "workspace", Annulus(self.l1 - self.l2, self.l1 + self.l2))

    def forward(self, q: np.ndarray) -> np.ndarray:
        """Tip position (2,) in m for joint angles ``q`` (2,) in rad."""
        q12 = q[0] + q[1]
        return np.array(
            [self.l1 * np.cos(q[0]) + self.l2 * np.cos(q12),
             self.l1 * np.sin(q[0]) + self.l2 * np.sin(q12)]
        )

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Tip Jacobian ``∂x/∂q`` (2, 2)."""
        q12 = q[0] + q[1]
        s1, c1, s12, c12 = np.sin(q[0]), np.cos(q[0]), np.sin(q12), np.cos(q12)
        return np.array(
            [[-self.l1 * s1 - self.l2 * s12, -self.l2 * s12],
             [self.l1 * c1 + self.l2 * c12, self.l2 * c12]]
        )

    def jacobian_dot_qdot(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Drift term ``J̇(q, q̇) q̇`` (2,) in m/s² (the centripetal tip acceleration)."""
        q12 = q[0] + q[1]
        w1, w12 = qd[0], qd[0] + qd[1]
        return -np.array(
            [self.l1 * np.cos(q[0]) * w1**2 + self.l2 * np.cos(q12) * w12**2,
             self.l1 * np.sin(q[0]) * w1**2 + self.l2 * np.sin(q12) * w12**2]
        )

    def inverse(self, x: np.ndarray, elbow: int = 1) -> np.ndarray:
        """Joint angles (2,) that put the tip at ``x``; ``elbow`` = +1 or -1 is the sign of
        ``sin q2`` (the two branches). Raises ``ValueError`` if ``x`` is out of reach."""
        if elbow not in (1, -1):
            raise ValueError(f"elbow must be +1 or -1, got {elbow!r}")
        x = np.asarray(x, dtype=float)
        if not self.workspace.contains(x):
            raise ValueError(
                f"point {x.tolist()} is out of reach: the two-link workspace is the annulus "
                f"{self.workspace.r_inner:g} m <= r <= {self.workspace.r_outer:g} m"
            )
        c2 = (x @ x - self.l1**2 - self.l2**2) / (2.0 * self.l1 * self.l2)
        q2 = elbow * np.arccos(np.clip(c2, -1.0, 1.0))
        q1 = np.arctan2(x[1], x[0]) - np.arctan2(self.l2 * np.sin(q2), self.l1 + self.l2 * np.cos(q2))
        return np.array([np.arctan2(np.sin(q1), np.cos(q1)), q2])
