"""The pose task: end-effector position (3) and orientation (a unit quaternion)."""

from __future__ import annotations

from typing import Any

import numpy as np

from drrac_gym import validation as check
from drrac_gym.control import PoseSpace
from drrac_gym.control.command import orientation_terms, row_dot
from drrac_gym.control.rotations import (
    quat_conjugate,
    quat_multiply,
    quat_to_rotvec,
    rotvec_to_quat,
)
from drrac_gym.errors import InvalidArgumentError
from drrac_gym.robots.base import Robot
from drrac_gym.tasks.position import REFERENCE_MODES, PositionTask

__all__ = ["PoseTask"]

#: Orientation draws per goal position; after that many refusals a new position is drawn ...
ORIENTATION_TRIES = 20
#: ... and after this many positions the last draw is taken as it is (a start, given by the
#: user, from which the robot accepts no goal).
POSITION_TRIES = 100
#: Default rad per unit orientation action ("absolute" always maps onto |θ| ≤ π).
DEFAULT_ROTATION_SCALE = {"absolute": np.pi, "goal_offset": np.pi / 4, "projected_offset": 0.1,
                          "delta": 0.1}


class PoseTask(PositionTask):
    """Command a target pose: the action is (6,): position entries as :class:`PositionTask`,
    then a rotation vector. ``"absolute"``: θu = π · a / max(1, ‖a‖); ``"goal_offset"`` and
    ``"projected_offset"`` / ``"delta"``: exp(``rotation_scale`` · a) ⊗ the goal's / previous
    target's orientation (rotation vectors in the base frame). Goals and targets are 7 numbers
    [x, y, z, qw, qx, qy, qz] (the quaternion normalised, w >= 0).
    """

    extra_obs_dim = 11

    def __init__(self, space: PoseSpace, box: tuple[np.ndarray, np.ndarray],
                 action_mode: str = "absolute", action_scale: float | None = None,
                 rotation_scale: float | None = None) -> None:
        super().__init__(space, box, action_mode, action_scale)
        self.rotation_scale = (
            DEFAULT_ROTATION_SCALE[self.action_mode] if rotation_scale is None
            else check.positive("rotation_scale", rotation_scale)
        )

    @property
    def action_dim(self) -> int:
        return 6

    def check_target(self, name: str, value: Any) -> np.ndarray:
        x = check.finite_vector(name, value, 7)
        norm = float(np.linalg.norm(x[3:]))
        if norm < 1e-9:
            raise InvalidArgumentError(f"{name}: the quaternion part (entries 3–6) must be non-zero")
        x[3:] /= norm if x[3] >= 0.0 else -norm
        return x

    def targets_from_actions(self, actions: np.ndarray, references: np.ndarray,
                             targets: np.ndarray) -> np.ndarray:
        position = super().targets_from_actions(actions, references, targets)
        a = actions[:, 3:]
        if self.action_mode == "absolute":
            norm = np.sqrt(row_dot(a, a))
            quat = rotvec_to_quat(np.pi * a / np.maximum(1.0, norm)[:, None])
        else:
            ref = references[:, 3:] if self.action_mode in REFERENCE_MODES else targets[:, 3:]
            quat = quat_multiply(rotvec_to_quat(self.rotation_scale * a), ref)
        quat /= np.sqrt(row_dot(quat, quat))[:, None]
        np.negative(quat, out=quat, where=quat[:, :1] < 0.0)
        return np.concatenate([position, quat], axis=1)

    def action_from_target(self, target: np.ndarray, reference: np.ndarray,
                           previous: np.ndarray) -> np.ndarray:
        position = super().action_from_target(target, reference, previous)
        if self.action_mode == "absolute":
            return np.r_[position, quat_to_rotvec(target[3:]) / np.pi]
        ref = reference[3:] if self.action_mode in REFERENCE_MODES else previous[3:]
        rot = quat_to_rotvec(quat_multiply(target[3:], quat_conjugate(ref)))
        return np.r_[position, rot / self.rotation_scale]

    def sample_goal(self, rng: np.random.Generator, robot: Robot, unreachable_fraction: float,
                    q0: np.ndarray) -> np.ndarray:
        """Position as :class:`PositionTask`, orientation uniform on SO(3): a pose the robot accepts
        for an episode from q0 (:meth:`Robot.accepts_orientation`). A position for which
        :data:`ORIENTATION_TRIES` orientations are refused is drawn again (from some positions
        almost no orientation keeps the wrist inside its limits)."""
        for _ in range(POSITION_TRIES):
            position = super().sample_goal(rng, robot, unreachable_fraction, q0)
            for _ in range(ORIENTATION_TRIES):
                quat = rng.normal(size=4)
                quat /= np.linalg.norm(quat)
                if robot.accepts_orientation(q0, position, quat):
                    return np.r_[position, -quat if quat[0] < 0.0 else quat]
        return np.r_[position, -quat if quat[0] < 0.0 else quat]

    def observe_extra(self, x: np.ndarray, goals: np.ndarray
                      ) -> tuple[list[np.ndarray], dict[str, np.ndarray]]:
        """Flange and goal quaternions and e_o (observation columns); ``ee_quat`` (N, 4) and the
        angle θ (N,) to the goal orientation (rad) for the infos. ``x``, ``goals``: (N, 7)."""
        goal_quat, quat = goals[:, 3:], x[:, 3:]
        e_o, angle = orientation_terms(goal_quat, quat, self.space.form)
        return [quat, goal_quat, e_o], {"ee_quat": quat.copy(), "orientation_error": angle}
