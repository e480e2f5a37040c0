"""The PUMA 560 as a :class:`~drrac_gym.robots.base.Robot`: model, frames, sampling and IK.

Positions are in the standard-DH frame {0} at the shoulder (z up along joint 1), not MuJoCo's
world frame, where the arm stands on its 0.672 m pedestal. The model is
:func:`~drrac_gym.robots.puma560.model.load_puma560_model` (exact consensus inertias); the
kinematics, IK and reachable sets are those of the sibling modules. :data:`PUMA560` and
:data:`PUMA560_V1` are the arms of the v0 and v1 envs.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass, replace
from typing import Any, ClassVar

import mujoco
import numpy as np

from drrac_gym.control.rotations import quat_to_mat
from drrac_gym.errors import InvalidArgumentError
from drrac_gym.robots.base import (
    V1_TORQUE_MODE,
    ControlDefaults,
    Outline,
    Robot,
    sample_start_within,
)
from drrac_gym.robots.puma560.ik import ik_pose, ik_wrist_centre, within_limits
from drrac_gym.robots.puma560.kinematics import flange_jacobian, wrist_centre, wrist_centre_jacobian
from drrac_gym.robots.puma560.limits import (
    Puma560LimitedWorkspace,
    branch_of,
    nearest_turn,
    on_branch_path,
    on_branch_pose_path,
)
from drrac_gym.robots.puma560.model import load_puma560_model
from drrac_gym.robots.puma560.params import BASE_HEIGHT, D3, QLIM
from drrac_gym.robots.puma560.workspace import Puma560WristWorkspace

__all__ = ["DEFAULT_BRANCH", "PUMA560", "PUMA560_V1", "Puma560Robot", "parse_branch"]

#: Default IK branch of ``ee0``: the paper's start (right arm, elbow up, wrist flipped).
DEFAULT_BRANCH = ("right", "up", "flip")
#: Sampled starts keep every joint this far (rad, 10°) inside its limits ...
START_LIMIT_MARGIN = np.deg2rad(10.0)
#: ... and σ_min of the task Jacobian at least this (away from all singularities).
START_MIN_SIGMA = 0.05
#: Share of the unreachable goals inside the d3 cylinder (the rest lie beyond the outer shell).
CYLINDER_SHARE = 0.3
#: How far (rad, 5°) inside the limits of joints 1–3 the way to a v1 goal stays ...
GOAL_LIMIT_MARGIN = np.deg2rad(5.0)
#: ... to the goal's nearest point kept this far (m) inside the kinematic set (the scripted
#: baselines' default margin). After this many rejected goals (a start at a joint limit, given
#: by the user, from which no way stays inside) the next candidate is taken as it is.
GOAL_MARGIN = 0.02
GOAL_TRIES = 1000
#: The way also goes on to the goal's nearest point this far (m) inside the kinematic set, where
#: the ``goal`` policy's arm ends (on the boundary itself the IK is singular).
GOAL_BOUNDARY = 1e-3
#: Half-size (m) of the ``"absolute"`` position box, a cube centred at the shoulder.
BOX_HALF = 1.1


def parse_branch(branch: Any) -> tuple[str, str, str]:
    """IK branch labels from None (:data:`DEFAULT_BRANCH`), a tuple/list of up to three labels
    (arm "right"/"left", elbow "up"/"down", wrist "flip"/"noflip", in that order; missing ones
    take the default) or a string of them separated by ``,``, ``-``, ``/`` or spaces."""
    if branch is None:
        return DEFAULT_BRANCH
    if isinstance(branch, str):
        parts = branch.replace(",", " ").replace("-", " ").replace("/", " ").split()
    elif isinstance(branch, (tuple, list)) and all(isinstance(b, str) for b in branch):
        parts = list(branch)
    else:
        raise InvalidArgumentError(
            f"branch must be labels (arm, elbow, wrist) such as ('right', 'up', 'flip'); got {branch!r}"
        )
    allowed = (("right", "left"), ("up", "down"), ("flip", "noflip"))
    if len(parts) > 3:
        raise InvalidArgumentError(f"branch takes at most 3 labels (arm, elbow, wrist), got {branch!r}")
    out = list(DEFAULT_BRANCH)
    for i, label in enumerate(parts):
        if label not in allowed[i]:
            raise InvalidArgumentError(
                f"branch label {i + 1} (arm, elbow, wrist) must be one of {allowed[i]}, got {label!r}"
            )
        out[i] = label
    return out[0], out[1], out[2]


DEFAULTS = ControlDefaults(
    kp=64.0, kd=16.0, control_period=0.003, physics_timestep=0.001, ticks_per_step=15
)
#: The unreachable cylinder of radius d3 about joint 1, drawn translucent.
OUTLINE = Outline(cylinder=(D3, 0.9))


@dataclass(frozen=True)
class Puma560Robot(Robot):
    """PUMA 560 (standard DH, Corke & Armstrong-Hélouvry consensus parameters, joint limits).

    Starts: q uniform within the joint limits shrunk by 10°, with σ_min of the task Jacobian
    (the wrist centre's over joints 1–3, or the 6 × 6 flange Jacobian for a pose) ≥ 0.05
    (rejection sampling). Unreachable goals: inside the d3 cylinder with probability 0.3 (z
    uniform over the box), else uniform in the box beyond the outer shell; reachable goals:
    uniform by volume. IK: closed form on a branch (arm, elbow, wrist), within the joint limits.
    """

    name: str = "puma560"
    defaults: ControlDefaults = DEFAULTS
    base_position: tuple[float, float, float] = (0.0, 0.0, BASE_HEIGHT)
    camera: str | None = "three_quarter"
    marker_size: float = 0.045
    outline: Outline = OUTLINE
    #: Joint limits (6, 2), rad (the toolbox's ``qlim``, also the MJCF joint ranges).
    qlim: ClassVar[np.ndarray] = QLIM
    #: v1: the reachable set accounts for the joint limits (:mod:`~drrac_gym.robots.puma560.limits`)
    #: and every goal's nearest point is reached from the start on its IK branch, straight or
    #: round the cylinder, within the limits (:meth:`_within_limits_on_the_way`); v0: the
    #: kinematic set, goals drawn without regard to the limits.
    joint_limit_aware: bool = False

    def load_model(self) -> mujoco.MjModel:
        return load_puma560_model()

    @property
    def workspace(self) -> Puma560WristWorkspace | Puma560LimitedWorkspace:
        return _limited_workspace() if self.joint_limit_aware else _WORKSPACE

    def target_box(self, position_dim: int) -> tuple[np.ndarray, np.ndarray]:
        """The cube [−1.1, 1.1]³ m about the shoulder: 0.22 m past the outer shell (0.877 m), and
        the whole d3 cylinder."""
        return np.full(3, -BOX_HALF), np.full(3, BOX_HALF)

    def start_sigma(self, q: np.ndarray, pose: bool) -> float:
        """σ_min of the analytic task Jacobian at q."""
        jac = flange_jacobian(q) if pose else wrist_centre_jacobian(q)[:, :3]
        return float(np.linalg.svd(jac, compute_uv=False)[-1])

    def sample_start(self, rng: np.random.Generator, pose: bool) -> np.ndarray:
        return sample_start_within(rng, self.qlim, START_LIMIT_MARGIN,
                                   lambda q: self.start_sigma(q, pose), START_MIN_SIGMA)

    def sample_goal_position(
        self, rng: np.random.Generator, unreachable_fraction: float, box: tuple[np.ndarray, np.ndarray],
        q0: np.ndarray,
    ) -> np.ndarray:
        lo, hi = box
        for _ in range(GOAL_TRIES):
            g = self._goal_candidate(rng, unreachable_fraction, lo, hi)
            if not self.joint_limit_aware or self._within_limits_on_the_way(q0, g):
                return g
        return g  # a start (given by the user) from which no way stays inside the limits

    def _goal_candidate(self, rng: np.random.Generator, unreachable_fraction: float,
                        lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        ws = _WORKSPACE
        if rng.random() >= unreachable_fraction:
            while True:  # uniform by volume in the shell minus the cylinder
                g = rng.uniform(-ws.R_out, ws.R_out, 3)
                if ws.contains(g):
                    return g
        if rng.random() < CYLINDER_SHARE:
            while True:  # uniform in the cylinder's cross-section, z over the box
                xy = rng.uniform(-ws.d3, ws.d3, 2)
                if xy @ xy < ws.d3**2:
                    return np.r_[xy, rng.uniform(lo[2], hi[2])]
        while True:
            g = rng.uniform(lo, hi)
            if np.linalg.norm(g) > ws.R_out:
                return g

    def accepts_orientation(self, q0: np.ndarray, position: np.ndarray, quat: np.ndarray) -> bool:
        """v1: the pose path from q0 to the position goal's nearest point (kept
        :data:`GOAL_MARGIN` inside) with orientation ``quat`` stays on q0's IK branch, wrist
        included, :data:`GOAL_LIMIT_MARGIN` inside all six joint limits
        (:func:`~drrac_gym.robots.puma560.limits.on_branch_pose_path`)."""
        if not self.joint_limit_aware:
            return True
        qlim = QLIM + np.array([GOAL_LIMIT_MARGIN, -GOAL_LIMIT_MARGIN])
        return on_branch_pose_path(q0, _way(q0, position)[1:], quat_to_mat(quat), qlim)

    @staticmethod
    def _within_limits_on_the_way(q0: np.ndarray, goal: np.ndarray) -> bool:
        """Whether the way from q0 to the goal's nearest point kept :data:`GOAL_MARGIN` inside
        the kinematic set — straight, or round the d3 cylinder through the detour waypoint —
        stays on q0's IK branch and :data:`GOAL_LIMIT_MARGIN` inside the limits of joints 1–3."""
        legs = _way(q0, goal)
        branch, qlim = branch_of(q0), QLIM[:3] + np.array([GOAL_LIMIT_MARGIN, -GOAL_LIMIT_MARGIN])
        q = q0[:3]
        for a, b in itertools.pairwise(legs):
            if not on_branch_path(a, b, branch, qlim, q_start=q):
                return False
            q = nearest_turn(ik_wrist_centre(b, *branch), q)
        return True

    def inverse_kinematics(
        self, position: np.ndarray, rotation: np.ndarray | None, branch: Any
    ) -> np.ndarray:
        """Closed-form IK; without ``rotation`` the flange z-axis points up and x along x0."""
        arm, elbow, wrist = parse_branch(branch)
        q = ik_pose(position, np.eye(3) if rotation is None else rotation, arm, elbow, wrist)
        if not within_limits(q, self.qlim):
            raise InvalidArgumentError(
                f"the IK solution on branch {(arm, elbow, wrist)} "
                f"(q = {np.round(np.rad2deg(q), 2).tolist()} deg) is outside the joint limits"
            )
        return q


_WORKSPACE = Puma560WristWorkspace()


def _way(q0: np.ndarray, goal: np.ndarray) -> list[np.ndarray]:
    """The wrist-centre corners of the way from q0 to the goal's nearest point kept
    :data:`GOAL_MARGIN` inside the kinematic set (where the scripted baselines end), and on to the
    nearest point :data:`GOAL_BOUNDARY` inside (where ``goal`` ends): start, [detour waypoint
    round the cylinder,] target[, boundary point]."""
    start = wrist_centre(q0[:3])
    target = _WORKSPACE.project_inside(goal, GOAL_MARGIN)
    waypoint = _WORKSPACE.detour_waypoint(start, target, GOAL_MARGIN)
    boundary = _WORKSPACE.project_inside(goal, GOAL_BOUNDARY)
    way = [start, target] if waypoint is None else [start, waypoint, target]
    return way if np.array_equal(boundary, target) else [*way, boundary]


@functools.cache
def _limited_workspace() -> Puma560LimitedWorkspace:
    return Puma560LimitedWorkspace(QLIM[:3])


#: The arm of the v0 envs: the paper's ideal computed torque, the kinematic reachable set.
PUMA560 = Puma560Robot()
#: The arm of the v1 envs: the motors' peak torques (Armstrong, Khatib & Burdick 1986), a default
#: speed limit V_max = 0.5 m/s, the reachable set and goals within the joint limits.
PUMA560_V1 = replace(PUMA560, actuator_limits=True, joint_limit_aware=True,
                     defaults=PUMA560.defaults._replace(max_speed=0.5,
                                                        torque_mode=V1_TORQUE_MODE))
