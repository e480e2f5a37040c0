"""The PUMA 560 wrist centre's kinematic reachable set (joint limits ignored), in frame {0}."""

from __future__ import annotations

import numpy as np

from drrac_gym.robots.puma560.kinematics import L2, L3
from drrac_gym.robots.puma560.params import D3
from drrac_gym.robots.workspace import circle_detour

__all__ = ["Puma560WristWorkspace"]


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

    Joint limits (Wang & Chen, :data:`~drrac_gym.robots.puma560.params.QLIM`) shrink it. Most of all q3 ∈ [−225°, 45°]:
    q3 + φ ∈ [−137.7°, 132.3°], so the elbow cannot fold far and points with
    ‖(ρ, z)‖ < 0.312 m (a ball-like core around the shoulder; 0.349 m on the branches with
    q3 + φ > 0: right-down, left-up) are unreachable instead of r_min = 0.5 mm; q2 ∈ [−45°, 225°] removes
    some low points; q1 ∈ ±160° leaves each arm branch a 40° wedge of azimuths it cannot face
    (the other branch covers it). By sampling, about 7 % of the shell within 0.9 m is lost. This
    class ignores the limits (the paper's workspace boundary is the kinematic one, and its
    experiments lie where the limits do not bind); check a configuration with
    :func:`~drrac_gym.robots.puma560.ik.within_limits`, the set within them is
    :class:`~drrac_gym.robots.puma560.limits.Puma560LimitedWorkspace`.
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
        s, g = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        w = circle_detour(s[:2], g[:2], self.d3 + margin, self.d3 + 0.5 * margin)
        if w is None:
            return None
        a, b = float(np.linalg.norm(w - s[:2])), float(np.linalg.norm(g[:2] - w))
        z = s[2] + (g[2] - s[2]) * (a / (a + b) if a + b > 0.0 else 0.0)
        return self.project_inside(np.r_[w, z], margin)
