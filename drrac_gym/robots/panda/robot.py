"""The Franka Emika Panda as a :class:`~drrac_gym.robots.base.Robot`: model, sampling and IK.

Positions are in Franka's frame 0 (the base; MuJoCo's world frame here), the end-effector is the
flange moved ``ee_offset`` (m) along its z axis. The model is ``envs/assets/panda.xml``
(:mod:`drrac_gym.robots.panda.params`), the kinematics :mod:`~drrac_gym.robots.panda.kinematics`,
the reachable set and the branch test :mod:`~drrac_gym.robots.panda.reach`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, ClassVar

import mujoco
import numpy as np

from drrac_gym import validation as check
from drrac_gym.control.rotations import quat_to_mat
from drrac_gym.errors import InvalidArgumentError
from drrac_gym.robots.base import V1_TORQUE_MODE, ControlDefaults, Robot, sample_start_within
from drrac_gym.robots.panda.kinematics import ee_pose
from drrac_gym.robots.panda.model import load_panda_model
from drrac_gym.robots.panda.params import QLIM, QREADY
from drrac_gym.robots.panda.reach import PATH_MIN_SIGMA, PandaWorkspace, follow, solve_ik

__all__ = ["DEFAULTS", "MAX_EE_OFFSET", "PandaRobot"]

#: The PUMA's gains and timing, and v1's speed limit (well below Franka's 1.7 m/s).
DEFAULTS = ControlDefaults(kp=64.0, kd=16.0, control_period=0.003, physics_timestep=0.001,
                           ticks_per_step=15, max_speed=0.5, torque_mode=V1_TORQUE_MODE)
#: Largest ``ee_offset`` [m] (a tool up to half a metre long).
MAX_EE_OFFSET = 0.5
#: Sampled starts keep every joint this far (rad, 10°) inside its range, with σ_min of the task
#: Jacobian at least this.
START_LIMIT_MARGIN = np.deg2rad(10.0)
START_MIN_SIGMA = 0.05
#: The way to a goal stays this far (rad, 5°) inside the ranges; an unreachable goal's way ends
#: at its nearest point kept this far (m) inside the set (the scripted baselines' margin). A
#: start with no branch (outside the ranges so shrunk, or within PATH_MIN_SIGMA of a singularity:
#: a ``q0`` of the user's) takes the first candidate as it is, and so does a start after this
#: many refused goals.
GOAL_LIMIT_MARGIN = np.deg2rad(5.0)
GOAL_MARGIN = 0.02
GOAL_TRIES = 100
#: Half-size [m] of the ``"absolute"`` box beyond the reach (0.855 m from the shoulder).
BOX_MARGIN = 0.25
SHOULDER = np.array([0.0, 0.0, 0.333])
_IK_ITERATIONS = 200


@dataclass(frozen=True)
class PandaRobot(Robot):
    """Franka Emika Panda (Franka's modified DH, joint and torque limits; Gaz et al. 2019
    identified inertias), all seven joints driven, motor torque limits applied (v1).

    Starts: q uniform within the ranges shrunk by 10°, σ_min of the task Jacobian (3 × 7
    position, 6 × 7 pose) ≥ 0.05. Reachable goals: FK of q uniform within the ranges shrunk by 5°;
    unreachable goals: uniform in the target box outside the reachable set. Every goal is on the
    start's branch (:func:`~drrac_gym.robots.panda.reach.follow`: the way from the start to the
    goal, or for an unreachable goal to its nearest point 2 cm inside, tracked by pseudo-inverse
    IK 5° inside the ranges, off singularities). IK (``ee0``): Newton with the pseudo-inverse
    from ``branch`` (7 joint angles; default Franka's ready pose ``QREADY``), within the ranges.
    """

    name: str = "panda"
    defaults: ControlDefaults = DEFAULTS
    camera: str | None = "three_quarter"
    marker_size: float = 0.03
    actuator_limits: bool = True
    #: End-effector distance past the flange along its z axis [m].
    ee_offset: float = 0.0
    #: Joint ranges (7, 2) [rad] (also the MJCF's).
    qlim: ClassVar[np.ndarray] = QLIM

    def __post_init__(self) -> None:
        offset = check.positive("ee_offset", self.ee_offset, allow_zero=True)
        if offset > MAX_EE_OFFSET:
            raise InvalidArgumentError(f"ee_offset must be in [0, {MAX_EE_OFFSET:g}] m, got {offset!r}")
        object.__setattr__(self, "ee_offset", offset)

    def load_model(self) -> mujoco.MjModel:
        """The compiled ``panda.xml`` with site ``ee`` moved to ``ee_offset`` past the flange."""
        return load_panda_model(self.ee_offset)

    @property
    def workspace(self) -> PandaWorkspace:
        return _workspace(self.ee_offset)

    def target_box(self, position_dim: int) -> tuple[np.ndarray, np.ndarray]:
        """The cube about the shoulder (0, 0, 0.333) m reaching :data:`BOX_MARGIN` past the
        sampled reach."""
        reach = float(np.max(np.linalg.norm(self.workspace.points - SHOULDER, axis=1)))
        half = reach + BOX_MARGIN
        return SHOULDER - half, SHOULDER + half

    def _sigma(self, q: np.ndarray, pose: bool) -> float:
        jac = self.workspace.kinematics.jacobian(q)[: 6 if pose else 3]
        return float(np.linalg.svd(jac, compute_uv=False)[-1])

    def sample_start(self, rng: np.random.Generator, pose: bool) -> np.ndarray:
        return sample_start_within(rng, QLIM, START_LIMIT_MARGIN,
                                   lambda q: self._sigma(q, pose), START_MIN_SIGMA)

    def sample_goal_position(
        self, rng: np.random.Generator, unreachable_fraction: float, box: tuple[np.ndarray, np.ndarray],
        q0: np.ndarray,
    ) -> np.ndarray:
        for _ in range(GOAL_TRIES):
            goal = self._goal_candidate(rng, unreachable_fraction, box)
            if not self._has_branch(q0, pose=False) or follow(
                    q0, [self._way_end(goal)], None, self.workspace.kinematics, _shrunk()) is not None:
                return goal
        return goal

    def _has_branch(self, q0: np.ndarray, pose: bool) -> bool:
        """Whether a way can start at q0: inside the shrunk ranges, off singularities."""
        limits = _shrunk()
        inside = bool(np.all((q0 >= limits[:, 0]) & (q0 <= limits[:, 1])))
        return inside and self._sigma(q0, pose) >= PATH_MIN_SIGMA

    def _goal_candidate(self, rng: np.random.Generator, unreachable_fraction: float,
                        box: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        if rng.random() >= unreachable_fraction:
            limits = _shrunk()
            return ee_pose(rng.uniform(limits[:, 0], limits[:, 1]), self.ee_offset)[0]
        while True:
            goal = rng.uniform(*box)
            if self.workspace.distance(goal) > 0.0:
                return goal

    def _way_end(self, goal: np.ndarray) -> np.ndarray:
        """Where the way to ``goal`` ends: the goal if reachable, else its nearest point
        :data:`GOAL_MARGIN` inside the set."""
        ws = self.workspace
        return goal if ws.contains(goal) else ws.project_inside(goal, GOAL_MARGIN)

    def accepts_orientation(self, q0: np.ndarray, position: np.ndarray, quat: np.ndarray) -> bool:
        """The pose path from q0 to the position goal's way end with orientation ``quat`` (the
        geodesic) stays on q0's branch, 5° inside the ranges, off singularities of the 6 × 7
        Jacobian (every orientation, from a start with no branch)."""
        if not self._has_branch(q0, pose=True):
            return True
        rotation = quat_to_mat(quat)
        return follow(q0, [self._way_end(position)], rotation, self.workspace.kinematics,
                      _shrunk()) is not None

    def inverse_kinematics(
        self, position: np.ndarray, rotation: np.ndarray | None, branch: Any
    ) -> np.ndarray:
        """Newton IK from ``branch`` (7 joint angles, default ``QREADY``); position only without
        ``rotation``."""
        start = QREADY if branch is None else branch
        if not (isinstance(start, (list, tuple, np.ndarray)) and np.shape(start) == (7,)
                and np.all(np.isfinite(np.asarray(start, dtype=float)))):
            raise InvalidArgumentError(
                f"branch must be 7 finite joint angles (rad) to start the Panda's IK from, got {branch!r}"
            )
        q = solve_ik(np.asarray(start, dtype=float), np.asarray(position, dtype=float), rotation,
                     self.workspace.kinematics, QLIM, _IK_ITERATIONS)
        if q is None:
            raise InvalidArgumentError(
                f"no configuration within the joint limits reached from {np.round(start, 4).tolist()} "
                f"puts the end-effector at {np.asarray(position).tolist()}"
            )
        return q


@functools.cache
def _shrunk() -> np.ndarray:
    """The ranges shrunk by :data:`GOAL_LIMIT_MARGIN` (7, 2)."""
    return QLIM + np.array([GOAL_LIMIT_MARGIN, -GOAL_LIMIT_MARGIN])


@functools.cache
def _workspace(ee_offset: float) -> PandaWorkspace:
    return PandaWorkspace(ee_offset)
