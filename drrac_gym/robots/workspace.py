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

    # Used by the scripted baselines (drrac_gym.baselines):
    def project_inside(self, x: np.ndarray, margin: float = 0.0) -> np.ndarray: ...

    def detour_waypoint(
        self, start: np.ndarray, goal: np.ndarray, margin: float = 0.0
    ) -> np.ndarray | None: ...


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

    def project_inside(self, x: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Nearest point of the annulus shrunk by ``margin`` (m): the radius clipped into
        [r_inner + margin, r_outer − margin]; the origin maps to ``(r_inner + margin, 0)``."""
        x = np.asarray(x, dtype=float)
        lo, hi = self.r_inner + margin, self.r_outer - margin
        if not (margin >= 0.0 and lo <= hi):
            raise ValueError(
                f"margin must be in [0, {(self.r_outer - self.r_inner) / 2}] m, got {margin!r}"
            )
        r = float(np.hypot(x[0], x[1]))
        if r == 0.0:
            return np.array([lo, 0.0])
        return x * (min(max(r, lo), hi) / r)

    def detour_waypoint(
        self, start: np.ndarray, goal: np.ndarray, margin: float = 0.0
    ) -> np.ndarray | None:
        """Waypoint around the hole ``r < r_inner`` when the straight segment ``start → goal``
        comes closer than ``r_inner + margin / 2`` to the origin, else None: on the tangents to the
        circle of radius ``r_inner + margin``, shorter side (:func:`circle_detour`), clipped into
        the annulus shrunk by ``margin``."""
        if self.r_inner + margin <= 0.0:
            return None
        w = circle_detour(start, goal, self.r_inner + margin, self.r_inner + 0.5 * margin)
        return None if w is None else self.project_inside(w, margin)


def circle_detour(
    start: np.ndarray, goal: np.ndarray, radius: float, clearance: float | None = None
) -> np.ndarray | None:
    """Planar waypoint that routes the straight path ``start → goal`` around the circle of
    ``radius`` about the origin, or None if the segment keeps at least ``clearance`` (default
    ``radius``; use a smaller one for hysteresis) from the origin.

    The waypoint lies on the tangent line from ``start`` to the circle, on the side with the
    shorter arc between the two tangent points (ties: counter-clockwise): at the intersection with
    the tangent line from ``goal`` when the arc is at most 120°, otherwise 60° of arc past the
    tangent point (radius ``2 radius``). Re-planning from any point of the segment
    ``start → waypoint`` gives the same waypoint, and from the waypoint the path to the goal (or to
    the next waypoint) is tangent to the circle, so a stateless policy that re-plans every step
    goes round without entering the disc. With ``clearance < radius``, the path from a waypoint
    (tangent to the circle) counts as clear, so the goal is commanded as soon as the end-effector
    nears the last waypoint instead of creeping along the circle. A ``start`` or ``goal`` inside
    the circle counts as its own tangent point. Points are (2,) arrays (m).
    """
    s = np.asarray(start, dtype=float)[:2]
    g = np.asarray(goal, dtype=float)[:2]
    R = float(radius)
    clear = R if clearance is None else float(clearance)
    d = g - s
    dd = float(d @ d)
    t = 0.0 if dd == 0.0 else min(max(-float(s @ d) / dd, 0.0), 1.0)
    closest = s + t * d
    if dd == 0.0 or float(np.hypot(*closest)) >= clear * (1.0 - 1e-9):
        return None
    rs, rg = float(np.hypot(*s)), float(np.hypot(*g))
    a_s, a_g = float(np.arctan2(s[1], s[0])), float(np.arctan2(g[1], g[0]))
    off_s = float(np.arccos(min(R / rs, 1.0))) if rs > 0.0 else 0.0
    off_g = float(np.arccos(min(R / rg, 1.0))) if rg > 0.0 else 0.0
    best = None
    for side in (1.0, -1.0):
        ts = a_s + side * off_s
        tg = a_g - side * off_g
        arc = (side * (tg - ts)) % (2.0 * np.pi)
        if best is None or arc < best[0] - 1e-12:
            best = (arc, side, ts)
    arc, side, ts = best
    half = min(0.5 * arc, np.pi / 3.0)
    angle = ts + side * half
    return (R / np.cos(half)) * np.array([np.cos(angle), np.sin(angle)])

