"""Reachable sets of the end-effector, and what a goal outside them costs.

Every workspace answers three questions about a task-space point ``x`` (metres, robot base frame):
``contains(x)`` (is it reachable), ``project(x)`` (the nearest reachable point) and
``distance(x)`` (its distance to the reachable set, 0 inside). ``distance`` is the
``optimal_distance`` of an episode: the best any controller can do for that goal.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


class Workspace(Protocol):
    """Reachable set of an end-effector position, in the robot base frame (m)."""

    def contains(self, x: np.ndarray) -> bool: ...

    def project(self, x: np.ndarray) -> np.ndarray: ...

    def distance(self, x: np.ndarray) -> float: ...


@dataclass(frozen=True)
class Annulus:
    """Planar annulus ``r_inner <= ‖x‖ <= r_outer`` about the origin (the two-link workspace).

    For a two-link arm with link lengths ``l1 >= l2`` and unlimited joints, ``r_inner = l1 - l2``
    (elbow folded, ``q2 = π``) and ``r_outer = l1 + l2`` (stretched, ``q2 = 0``): both circles are
    singular, and both the hole and the outside are unreachable.
    """

    r_inner: float
    r_outer: float

    def __post_init__(self) -> None:
        if not (0.0 <= self.r_inner < self.r_outer and np.isfinite(self.r_outer)):
            raise ValueError(
                f"Annulus needs 0 <= r_inner < r_outer < inf, got {self.r_inner}, {self.r_outer}"
            )

    def contains(self, x: np.ndarray) -> bool:
        r = float(np.hypot(x[0], x[1]))
        return self.r_inner <= r <= self.r_outer

    def project(self, x: np.ndarray) -> np.ndarray:
        """Nearest point of the annulus; the origin (all of the inner circle is nearest) maps to
        ``(r_inner, 0)``."""
        x = np.asarray(x, dtype=float)
        r = float(np.hypot(x[0], x[1]))
        if r == 0.0:
            return np.array([self.r_inner, 0.0])
        return x * (min(max(r, self.r_inner), self.r_outer) / r)

    def distance(self, x: np.ndarray) -> float:
        r = float(np.hypot(x[0], x[1]))
        return max(self.r_inner - r, r - self.r_outer, 0.0)
