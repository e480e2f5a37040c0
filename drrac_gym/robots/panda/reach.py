"""The Panda's reachable set within its joint limits, and the paths a goal must lie on.

Reachable set (:class:`PandaWorkspace`): the end-effector positions FK(q), q in the joint box
:data:`~drrac_gym.robots.panda.params.QLIM`. It is sampled (:data:`SAMPLES` configurations,
uniform in the box, fixed seed: a :class:`~drrac_gym.robots.sampled_workspace.SampledWorkspace`
at resolution :data:`RESOLUTION`) and refined exactly: a point within the resolution of a sample
is inside; otherwise its distance is the minimum of ‖FK(q) − x‖ over the joint box, by bounded
least squares (analytic Jacobian) from the configurations of the :data:`STARTS` nearest samples,
the best local minimum kept, and it is inside when that is below :data:`INSIDE_TOLERANCE`. So
``distance`` (the envs' ``optimal_distance``) is exact up to the solver's local minima, and
``project_inside`` (the scripted baselines' target) is the sampled set's, accurate to about the
resolution.

Branch (:func:`follow`): a redundant arm has no closed-form IK branches, but a resolved-rate or
resolved-acceleration controller still cannot cross a singularity or pass a joint limit. A goal
is on the start's branch when the straight path from the start pose to it (position on a line,
orientation on the geodesic) is tracked from q0 by pseudo-inverse IK — the minimum-norm joint
motion the laws themselves produce — within the joint limits (shrunk by a margin), with σ_min
of the task Jacobian at least :data:`PATH_MIN_SIGMA` and no joint jumping more than 0.5 rad
between the path's points.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial import cKDTree

from drrac_gym.control.rotations import mat_to_quat, quat_to_mat, quat_to_rotvec, rotvec_to_quat
from drrac_gym.robots.panda.kinematics import ee_pose
from drrac_gym.robots.panda.model import SiteKinematics
from drrac_gym.robots.panda.params import QLIM
from drrac_gym.robots.sampled_workspace import SampledWorkspace

__all__ = ["PATH_MIN_SIGMA", "PandaWorkspace", "follow", "solve_ik"]

#: Configurations sampled, and the sampled set's resolution h [m] (99.9 % of the samples have a
#: neighbour nearer than 5 cm; the refinement covers the sparser places).
SAMPLES = 100_000
RESOLUTION = 0.03
#: Nearest samples whose configurations start the least-squares refinement.
STARTS = 4
#: Function evaluations per least-squares run (enough for 1e-9 m on the boundary, where the
#: Jacobian is singular and convergence is slow).
MAX_EVALUATIONS = 60
#: Nearest points remembered (a goal is asked for at its draw, its reset and by the baselines).
CACHE_SIZE = 4096
#: Distance [m] below which the refined nearest point counts as the point itself.
INSIDE_TOLERANCE = 1e-6
#: Smallest σ_min of the task Jacobian allowed on a goal's path (the singular band).
PATH_MIN_SIGMA = 0.02
#: Largest joint step [rad] between neighbouring path points (more is a jump: a branch change).
PATH_MAX_JUMP = 0.5
_IK_ITERATIONS, _IK_TOLERANCE = 50, 1e-9


def _task_error(q: np.ndarray, position: np.ndarray, rotation: np.ndarray | None,
                kin: SiteKinematics) -> np.ndarray:
    """[p_target − p(q); θu of R_target R(q)ᵀ] (position only without ``rotation``)."""
    p, r = kin.pose(q)
    e = position - p
    if rotation is None:
        return e
    return np.r_[e, quat_to_rotvec(mat_to_quat(rotation @ r.T))]


def solve_ik(q: np.ndarray, position: np.ndarray, rotation: np.ndarray | None,
             kin: SiteKinematics, qlim: np.ndarray = QLIM, iterations: int = _IK_ITERATIONS
             ) -> np.ndarray | None:
    """Newton's method with the pseudo-inverse of the task Jacobian (position rows, or all six
    with ``rotation`` (3, 3)) from q (7,), each iterate clipped into ``qlim``: the configuration
    (7,) whose end-effector is within 1e-9 (m, rad) of the target, or None."""
    rows = slice(0, 3) if rotation is None else slice(0, 6)
    q = np.array(q, dtype=float)
    for _ in range(iterations):
        e = _task_error(q, position, rotation, kin)
        if float(e @ e) < _IK_TOLERANCE**2:
            return q
        q = np.clip(q + np.linalg.pinv(kin.jacobian(q)[rows]) @ e, qlim[:, 0], qlim[:, 1])
    return None


def follow(q0: np.ndarray, points: list[np.ndarray], rotation: np.ndarray | None,
           kin: SiteKinematics, qlim: np.ndarray, steps: int = 16) -> np.ndarray | None:
    """Track the straight legs from q0's end-effector through ``points`` (positions (3,), base
    frame), and, with ``rotation`` (3, 3), the geodesic from q0's orientation to it over the
    first leg: the configuration at the end, or None if on the way the IK leaves ``qlim``,
    jumps, or comes within :data:`PATH_MIN_SIGMA` of a singularity (``steps`` + 1 points a leg)."""
    q = np.asarray(q0, dtype=float)
    p0, r0 = kin.pose(q)
    turn = None if rotation is None else quat_to_rotvec(mat_to_quat(r0.T @ rotation))
    rows = slice(0, 3) if rotation is None else slice(0, 6)
    corners = [p0, *points]
    for leg, (a, b) in enumerate(zip(corners[:-1], corners[1:])):
        for t in np.linspace(0.0, 1.0, steps + 1)[1:]:
            r = None
            if turn is not None:
                r = rotation if leg else r0 @ quat_to_mat(rotvec_to_quat(t * turn))
            nxt = solve_ik(q, a + t * (b - a), r, kin, qlim)
            if nxt is None or np.max(np.abs(nxt - q)) > PATH_MAX_JUMP:
                return None
            sigma = np.linalg.svd(kin.jacobian(nxt)[rows], compute_uv=False)[-1]
            if sigma < PATH_MIN_SIGMA:
                return None
            q = nxt
    return q


class PandaWorkspace:
    """Reachable end-effector positions (frame 0, m) with q within the joint limits, for an
    end-effector ``ee_offset`` (m) past the flange (see the module docstring)."""

    def __init__(self, ee_offset: float = 0.0, samples: int = SAMPLES) -> None:
        self.ee_offset = float(ee_offset)
        rng = np.random.default_rng(0)
        self._qs = rng.uniform(QLIM[:, 0], QLIM[:, 1], (samples, 7))
        self.sampled = SampledWorkspace(ee_pose(self._qs, self.ee_offset)[0], RESOLUTION)
        self._tree = cKDTree(self.sampled.points)
        #: MuJoCo's kinematics of this end-effector (:class:`SiteKinematics`).
        self.kinematics = SiteKinematics(self.ee_offset)
        self._cache: dict[bytes, np.ndarray] = {}

    @property
    def points(self) -> np.ndarray:
        """The sampled reachable points (N, 3) [m]."""
        return self.sampled.points

    def _nearest(self, x: np.ndarray) -> np.ndarray:
        """The nearest reachable point to x: x itself within the resolution of a sample, else the
        best bounded least-squares fit from the nearest samples' configurations."""
        key = x.tobytes()
        if key not in self._cache:
            if len(self._cache) >= CACHE_SIZE:
                self._cache.clear()
            nearest = self._fit(x)
            self._cache[key] = nearest
            self._cache[nearest.tobytes()] = nearest  # FK of a configuration in the box: inside
        return self._cache[key].copy()

    def _fit(self, x: np.ndarray) -> np.ndarray:
        d, index = self._tree.query(x, k=STARTS)
        if d[0] <= RESOLUTION:
            return x.copy()
        best, best_distance = x, np.inf
        kin = self.kinematics
        for i in index.tolist():
            fit = least_squares(lambda q: kin.pose(q)[0] - x, self._qs[i],
                                jac=lambda q: kin.jacobian(q)[:3],
                                bounds=(QLIM[:, 0], QLIM[:, 1]), xtol=1e-12, ftol=1e-12,
                                max_nfev=MAX_EVALUATIONS)
            point = kin.pose(fit.x)[0]
            distance = float(np.linalg.norm(point - x))
            if distance < best_distance:
                best, best_distance = point, distance
            if distance < INSIDE_TOLERANCE:
                return x.copy()
        return best

    def project(self, x: np.ndarray) -> np.ndarray:
        """The nearest reachable point (``x`` itself when reachable)."""
        return self._nearest(np.asarray(x, dtype=float))

    def distance(self, x: np.ndarray) -> float:
        """Distance (m) from ``x`` to the reachable set, 0 inside."""
        x = np.asarray(x, dtype=float)
        return float(np.linalg.norm(self._nearest(x) - x))

    def contains(self, x: np.ndarray) -> bool:
        return self.distance(x) == 0.0

    def project_inside(self, x: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """The sampled set's nearest point at least ``margin`` (m) inside
        (:meth:`SampledWorkspace.project_inside`)."""
        return self.sampled.project_inside(x, margin)

    def detour_waypoint(self, start: np.ndarray, goal: np.ndarray, margin: float = 0.0) -> None:
        """No detour waypoint (a sampled set gives no path round its holes): the detour baseline
        acts as the projected one."""
        return
