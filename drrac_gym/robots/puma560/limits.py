"""The PUMA 560 wrist centre's reachable set within the joint limits, and branch-aware goals.

The wrist centre depends on q1..q3 only. A point p is reachable within the limits when one of
its four closed-form solutions (arm right/left × elbow up/down, :func:`ik_wrist_centre`) lies
within ``QLIM[:3]``: :meth:`Puma560LimitedWorkspace.contains` is that exact test. Outside, the
distance to the set is the minimum of ‖wc(q) − p‖ over q in the joint box, found by bounded
least squares (analytic Jacobian) from several starts — the IK solutions of the kinematic
projection on every branch, clipped into the box, and the nearest of a fixed sample of
configurations — and the best local minimum is kept. A motion under resolved-acceleration
control cannot change IK branch without passing a singularity, so the goals of the v1 envs are
drawn on the start's branch, with the straight path to them inside the limits
(:func:`on_branch_path`).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial import cKDTree

from drrac_gym.control.rotations import mat_to_quat, quat_to_mat, quat_to_rotvec, rotvec_to_quat
from drrac_gym.robots.puma560.ik import ik_pose, ik_wrist_centre, within_limits
from drrac_gym.robots.puma560.kinematics import fk, wrist_centre, wrist_centre_jacobian
from drrac_gym.robots.puma560.params import A2, QLIM
from drrac_gym.robots.puma560.workspace import Puma560WristWorkspace

__all__ = [
    "BRANCHES", "Puma560LimitedWorkspace", "branch_of", "nearest_turn", "on_branch_path",
    "on_branch_pose_path",
]

#: The wrist centre's closed-form branches (arm, elbow).
BRANCHES = (("right", "up"), ("right", "down"), ("left", "up"), ("left", "down"))
#: Joint margin (rad) per metre of Cartesian margin of ``project_inside``: 1/a2.
_JOINT_MARGIN_PER_M = 1.0 / A2


def nearest_turn(q: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """``q`` shifted by whole turns, joint by joint, to the angles nearest ``reference``."""
    return reference + np.angle(np.exp(1j * (q - reference)))


def _solution(p: np.ndarray, arm: str, elbow: str) -> np.ndarray | None:
    try:
        return ik_wrist_centre(p, arm, elbow)
    except ValueError:
        return None


def branch_of(q: np.ndarray) -> tuple[str, str]:
    """The (arm, elbow) branch whose closed-form solution at q's wrist centre is q[:3]."""
    p = wrist_centre(q[:3])
    best, error = BRANCHES[0], np.inf
    for branch in BRANCHES:
        s = _solution(p, *branch)
        if s is not None:
            e = float(np.max(np.abs(nearest_turn(s, q[:3]) - q[:3])))
            if e < error:
                best, error = branch, e
    return best


def _follow(previous: np.ndarray, q: np.ndarray, qlim: np.ndarray) -> np.ndarray | None:
    """``q`` shifted by whole turns to the angles nearest ``previous`` (a joint moves
    continuously), or None if that leaves ``qlim`` or moves a joint by more than 0.5 rad
    (the path would jump: a singularity or a branch change)."""
    q = nearest_turn(q, previous)
    ok = within_limits(q, qlim) and np.max(np.abs(q - previous)) <= 0.5
    return q if ok else None


def on_branch_path(start: np.ndarray, goal: np.ndarray, branch: tuple[str, str],
                   qlim: np.ndarray, steps: int = 16, q_start: np.ndarray | None = None) -> bool:
    """Whether the segment start → goal (wrist-centre positions) has its ``branch`` solution,
    followed continuously from ``q_start`` (3,) (default the solution at ``start``), within
    ``qlim`` (3, 2) at ``steps`` + 1 points, with no jump of more than 0.5 rad between
    neighbours (the path stays off singularities)."""
    previous = q_start if q_start is not None else _solution(start, *branch)
    if previous is None:
        return False
    for t in np.linspace(0.0, 1.0, steps + 1):
        q = _solution(start + t * (goal - start), *branch)
        previous = None if q is None else _follow(previous, q, qlim)
        if previous is None:
            return False
    return True


def on_branch_pose_path(q0: np.ndarray, points: Sequence[np.ndarray], rotation: np.ndarray,
                        qlim: np.ndarray, steps: int = 16) -> bool:
    """Whether the pose paths from q0's flange pose through the wrist-centre ``points`` (the last
    one the goal position; a detour waypoint before it) to ``rotation`` (3, 3) stay
    on q0's branch (arm, elbow, and wrist: the sign of q5) within ``qlim`` (6, 2), followed
    continuously from q0 (whole turns of joints 4 and 6 count) without a jump of more than 0.5 rad
    between neighbours (no wrist flip), at ``steps`` + 1 points per leg. Two paths are checked,
    since the orientation rows converge faster than the speed-limited position: both at once
    (orientation along the geodesic over the first leg), and the turn first at the start
    position; the other legs with the goal orientation."""
    arm, elbow = branch_of(q0)
    wrist = "flip" if q0[4] >= 0.0 else "noflip"
    start, r0 = wrist_centre(q0[:3]), fk(q0)[:3, :3]
    turn = quat_to_rotvec(mat_to_quat(r0.T @ rotation))

    def follow(q: np.ndarray, poses) -> np.ndarray | None:
        for p, r in poses:
            try:
                solution = ik_pose(p, r, arm, elbow, wrist)
            except ValueError:
                return None
            q = _follow(q, solution, qlim)
            if q is None:
                return None
        return q

    ts = np.linspace(0.0, 1.0, steps + 1)
    rotations = [r0 @ quat_to_mat(rotvec_to_quat(t * turn)) for t in ts]
    corners = [start, *points]
    legs = [[a + t * (b - a) for t in ts] for a, b in itertools.pairwise(corners)]
    rest = [(p, rotation) for leg in legs[1:] for p in leg]
    q0 = np.asarray(q0, dtype=float)
    together = follow(q0, zip(legs[0], rotations))
    turned = follow(q0, ((start, r) for r in rotations))
    return (together is not None and follow(together, rest) is not None and turned is not None
            and follow(turned, [(p, rotation) for leg in legs for p in leg]) is not None)


class Puma560LimitedWorkspace:
    """Reachable wrist-centre positions (frame {0}, m) with q1..q3 within ``qlim`` (3, 2)."""

    def __init__(self, qlim: np.ndarray = QLIM[:3], samples: int = 20_000) -> None:
        self.qlim = np.asarray(qlim, dtype=float)
        self.kinematic = Puma560WristWorkspace()
        rng = np.random.default_rng(0)
        self._qs = rng.uniform(self.qlim[:, 0], self.qlim[:, 1], (samples, 3))
        self._tree = cKDTree(np.array([wrist_centre(q) for q in self._qs]))

    def solutions(self, p: np.ndarray, qlim: np.ndarray | None = None) -> list[np.ndarray]:
        """The closed-form q1..q3 of ``p`` within ``qlim`` (default the workspace's)."""
        qlim = self.qlim if qlim is None else qlim
        out = [_solution(np.asarray(p, dtype=float), *b) for b in BRANCHES]
        return [q for q in out if q is not None and within_limits(q, qlim)]

    def contains(self, p: np.ndarray) -> bool:
        return bool(self.kinematic.contains(p)) and bool(self.solutions(p))

    def _nearest_in(self, p: np.ndarray, qlim: np.ndarray) -> np.ndarray:
        """The nearest wrist centre to ``p`` over q in the box ``qlim`` (bounded least squares)."""
        starts = [np.clip(q, qlim[:, 0], qlim[:, 1]) for q in (
            _solution(self.kinematic.project(p), *b) for b in BRANCHES) if q is not None]
        _, index = self._tree.query(p, k=3)
        starts += [np.clip(self._qs[i], qlim[:, 0], qlim[:, 1]) for i in np.atleast_1d(index)]
        best, best_cost = None, np.inf
        for q0 in starts:
            fit = least_squares(lambda q: wrist_centre(q) - p, q0,
                                jac=lambda q: wrist_centre_jacobian(q)[:, :3],
                                bounds=(qlim[:, 0], qlim[:, 1]), xtol=1e-12, ftol=1e-12)
            if fit.cost < best_cost:
                best, best_cost = fit.x, fit.cost
        return wrist_centre(best)

    def project(self, p: np.ndarray) -> np.ndarray:
        """The nearest reachable point within the limits (``p`` itself when reachable)."""
        p = np.asarray(p, dtype=float)
        if self.contains(p):
            return p.copy()
        candidate = self.kinematic.project(p)
        if self.solutions(candidate):
            return candidate
        return self._nearest_in(p, self.qlim)

    def distance(self, p: np.ndarray) -> float:
        p = np.asarray(p, dtype=float)
        return float(np.linalg.norm(self.project(p) - p))

    def project_inside(self, p: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Nearest point kept ``margin`` (m) inside the kinematic boundary
        (:meth:`Puma560WristWorkspace.project_inside`) and ``margin``/a2 (rad) inside the joint
        limits."""
        inside = self.kinematic.project_inside(p, margin)
        shrink = margin * _JOINT_MARGIN_PER_M
        qlim = self.qlim + np.array([shrink, -shrink])
        if self.solutions(inside, qlim):
            return inside
        return self._nearest_in(np.asarray(inside, dtype=float), qlim)

    def detour_waypoint(self, start: np.ndarray, goal: np.ndarray, margin: float = 0.0
                        ) -> np.ndarray | None:
        """The kinematic detour round the d3 cylinder, kept inside the limits."""
        waypoint = self.kinematic.detour_waypoint(start, goal, margin)
        return None if waypoint is None else self.project_inside(waypoint, margin)
