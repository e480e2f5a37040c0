"""The position task: the end-effector position on selected axes (``"xy"``, ``"xyz"``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from drrac_gym import validation as check
from drrac_gym.control import PositionSpace
from drrac_gym.robots.base import Robot

__all__ = ["ACTION_MODES", "PROJECTED_MARGIN", "PositionTask"]

#: ``"absolute"``: the action maps affinely onto the target box; ``"goal_offset"``: target =
#: goal + scale · action; ``"projected_offset"``: target = the projected goal + scale · action;
#: ``"delta"``: target = previous target + scale · action.
ACTION_MODES = ("absolute", "goal_offset", "projected_offset", "delta")
#: The modes whose target is an offset from the episode's reference (:meth:`PositionTask.reference`).
REFERENCE_MODES = ("goal_offset", "projected_offset")
#: Default m per unit action of the relative modes.
DEFAULT_ACTION_SCALE = {"absolute": 1.0, "goal_offset": 0.3, "projected_offset": 0.01,
                        "delta": 0.05}
#: Distance (m) the ``"projected_offset"`` reference keeps inside the reachable set's boundary:
#: the ``projected`` baseline's default margin, inside the v1 ``success_tolerance`` (5 mm).
PROJECTED_MARGIN = 0.003


class PositionTask:
    """Command a target position in a box; the action is (p,) in [−1, 1].

    Args:
        space: the controller's task space (its axes).
        box: low and high corners (p,) of the target box [m], base frame; targets are clipped
            to it.
        action_mode: one of :data:`ACTION_MODES`.
        action_scale: m per unit action of ``"goal_offset"`` (default 0.3),
            ``"projected_offset"`` (0.01) and ``"delta"`` (0.05); unused by ``"absolute"``.

    ``"projected_offset"`` is residual control on the ``projected`` baseline (Silver et al.
    2018, "Residual policy learning"): the zero action commands the goal's nearest reachable
    point kept :data:`PROJECTED_MARGIN` inside the boundary, exactly what
    :class:`~drrac_gym.baselines.ProjectedGoalPolicy` commands, and the action moves the target
    from there by at most ``action_scale`` per axis.
    """

    extra_obs_dim = 0

    def __init__(self, space: PositionSpace | Any, box: tuple[np.ndarray, np.ndarray],
                 action_mode: str = "absolute", action_scale: float | None = None) -> None:
        self.space = space
        self.box_low, self.box_high = (np.asarray(b, dtype=float) for b in box)
        self.action_mode = check.choice("action_mode", action_mode, ACTION_MODES)
        self.action_scale = (
            DEFAULT_ACTION_SCALE[action_mode] if action_scale is None
            else check.positive("action_scale", action_scale)
        )
        self._box_center = 0.5 * (self.box_high + self.box_low)
        self._box_half = 0.5 * (self.box_high - self.box_low)

    @property
    def position_dim(self) -> int:
        return self.space.position_dim

    @property
    def target_size(self) -> int:
        """Numbers in a goal / target / ``ee0``."""
        return self.space.state_dim

    @property
    def action_dim(self) -> int:
        return self.box_low.size

    def check_target(self, name: str, value: Any) -> np.ndarray:
        """A user's goal / target / ``ee0``, checked (``ValueError`` naming ``name``)."""
        return check.finite_vector(name, value, self.target_size)

    def reference(self, goal: np.ndarray, workspace: Any) -> np.ndarray:
        """The episode's action reference (target_size,): ``goal`` itself, or in
        ``"projected_offset"`` mode the goal with its position replaced by
        ``workspace.project_inside(position, PROJECTED_MARGIN)`` (m)."""
        if self.action_mode != "projected_offset":
            return goal
        p = self.position_dim
        return np.r_[workspace.project_inside(goal[:p], PROJECTED_MARGIN), goal[p:]]

    def target_from_action(self, action: np.ndarray, reference: np.ndarray, target: np.ndarray
                           ) -> np.ndarray:
        """The target commanded by a clipped ``action``, given the episode's reference and the
        previous target (:meth:`targets_from_actions` for one)."""
        return self.targets_from_actions(action[None], reference[None], target[None])[0]

    def targets_from_actions(self, actions: np.ndarray, references: np.ndarray,
                             targets: np.ndarray) -> np.ndarray:
        """The targets (N, target_size) commanded by N clipped ``actions`` (N, action_dim), given
        the episodes' references (:meth:`reference`) and previous targets (N, target_size); each
        row by the same operations, whatever N is."""
        p = self.box_low.size
        a = actions[:, :p]
        if self.action_mode == "absolute":
            new = self._box_center + self._box_half * a
        elif self.action_mode in REFERENCE_MODES:
            new = references[:, :p] + self.action_scale * a
        else:
            new = targets[:, :p] + self.action_scale * a
        return np.minimum(np.maximum(new, self.box_low), self.box_high)

    def action_from_target(self, target: np.ndarray, reference: np.ndarray,
                           previous: np.ndarray) -> np.ndarray:
        """The unclipped action that commands a checked ``target``, given the episode's
        reference (:meth:`reference`) and the previous target."""
        p = self.box_low.size
        if self.action_mode == "absolute":
            return (target[:p] - self._box_center) / self._box_half
        if self.action_mode in REFERENCE_MODES:
            return (target[:p] - reference[:p]) / self.action_scale
        return (target[:p] - previous[:p]) / self.action_scale

    def sample_goal(self, rng: np.random.Generator, robot: Robot, unreachable_fraction: float,
                    q0: np.ndarray) -> np.ndarray:
        """A goal for an episode that starts at q0 (see :meth:`Robot.sample_goal_position`)."""
        return robot.sample_goal_position(
            rng, unreachable_fraction, (self.box_low, self.box_high), q0
        )

    def observe_extra(self, x: np.ndarray, goals: np.ndarray
                      ) -> tuple[list[np.ndarray], dict[str, np.ndarray]]:
        """Observation columns (``extra_obs_dim`` in all) and info entries (one row or entry per
        sub-env) beyond the position, from N task states ``x`` (N, state_dim) and goals; none."""
        return [], {}
