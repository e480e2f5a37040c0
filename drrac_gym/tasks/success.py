"""Settled success and the sparse reward of the v1 envs.

The v1 envs' ``info["is_success"]`` is the ``success`` metric of :mod:`drrac_gym.metrics` at the
step's last control tick: the last W = ⌈``settle_time`` / Δt⌉ ticks (across steps) all at rest
near the optimal point o (:func:`~drrac_gym.metrics.rest_near`: ‖ee − o‖ < ``tolerance`` m, joint
speed ‖q̇‖ < ``speed`` rad/s, and for a pose task the orientation error < ``orientation_tolerance``
rad), where o is the goal if reachable, else its nearest reachable point. The sparse reward of a
step is 0 when it ends settled, else −1 (the Fetch convention).

Each env keeps its last W ticks in a :class:`SettleWindow`, which its infos carry
(``settle_ee``, ``settle_joint_speed``, ``settle_quat`` for a pose task, ``settle_ticks``), so
that :meth:`SettledSuccess.rewards` gives the sparse reward for any relabelled goal from the
infos alone (goal relabelling, SB3's ``HerReplayBuffer`` with ``copy_info_dict=True``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from drrac_gym import validation as check
from drrac_gym.control.rotations import quaternion_angle
from drrac_gym.errors import InvalidArgumentError
from drrac_gym.metrics import (
    ORIENTATION_TOLERANCE,
    SETTLE_SPEED,
    SETTLE_TIME,
    SUCCESS_TOLERANCE,
    joint_speed,
    rest_near,
    settle_window,
)

__all__ = ["REWARD_TYPES", "SETTLE_DEFAULTS", "SETTLE_INFO", "SettleWindow", "SettledSuccess", "optimal_points"]

#: ``reward_type``: ``"dense"`` (distance to go and the penalties) or ``"sparse"`` (−1 / 0).
REWARD_TYPES = ("dense", "sparse")
#: The defaults of the v1 envs' settled-success kwargs (m, rad/s, s, rad).
SETTLE_DEFAULTS = {"success_tolerance": SUCCESS_TOLERANCE, "settle_speed": SETTLE_SPEED,
                   "settle_time": SETTLE_TIME, "orientation_tolerance": ORIENTATION_TOLERANCE}
#: The info keys of the settle window that the sparse ``compute_reward`` reads.
SETTLE_INFO = ("settle_ee", "settle_joint_speed", "settle_ticks")


def optimal_points(workspace: Any, goals: np.ndarray) -> np.ndarray:
    """The optimal points (B, p) of goal positions (B, p): each goal's nearest reachable point
    (``workspace.project``), computed once per distinct goal (a relabelled batch repeats them)."""
    unique, inverse = np.unique(goals, axis=0, return_inverse=True)
    points = np.array([workspace.project(g) for g in unique], dtype=float).reshape(unique.shape)
    return points[inverse.reshape(-1)]


class SettleWindow:
    """One env's last ``window`` control ticks: end-effector positions (W, p), joint speeds (W,),
    orientations (W, 4) for a pose task; ``count`` ticks of them filled since the reset."""

    def __init__(self, window: int, position_dim: int, pose: bool) -> None:
        self.ee = np.zeros((window, position_dim))
        self.speed = np.zeros(window)
        self.quat = np.zeros((window, 4)) if pose else None
        self.clear()

    def clear(self) -> None:
        """Empty: zeros (identity orientations), so that a reset's infos are a fresh env's."""
        self.ee[:] = 0.0
        self.speed[:] = 0.0
        if self.quat is not None:
            self.quat[:] = [1.0, 0.0, 0.0, 0.0]
        self.count = 0

    def push(self, ee: np.ndarray, qvel: np.ndarray, quat: np.ndarray | None) -> None:
        """A step's valid ticks: ``ee`` (T, p), ``qvel`` (T, n), ``quat`` (T, 4) or None."""
        w, t = self.speed.size, ee.shape[0]
        keep = min(t, w)
        for mine, new in ((self.ee, ee), (self.speed, joint_speed(qvel)), (self.quat, quat)):
            if mine is not None:
                mine[:] = np.roll(mine, -keep, axis=0)
                mine[w - keep:] = new[t - keep:]
        self.count = min(self.count + t, w)

    def info(self) -> dict[str, Any]:
        """The window as info entries (copies)."""
        out = {"settle_ee": self.ee.copy(), "settle_joint_speed": self.speed.copy(),
               "settle_ticks": self.count}
        if self.quat is not None:
            out["settle_quat"] = self.quat.copy()
        return out


@dataclass(frozen=True)
class SettledSuccess:
    """The thresholds of settled success (m, rad/s, s, rad) and the window W (ticks) at the
    env's control period. Build with :meth:`of` (checks the values)."""

    tolerance: float
    speed: float
    time: float
    orientation_tolerance: float
    window: int

    @classmethod
    def of(cls, control_period: float, tolerance: float | None, speed: float | None,
           time: float | None, orientation_tolerance: float | None) -> SettledSuccess:
        """The kwargs' values (None: the default), each checked (``ValueError`` naming it)."""
        tolerance = check.positive("success_tolerance",
                                   SUCCESS_TOLERANCE if tolerance is None else tolerance)
        speed = check.positive("settle_speed", SETTLE_SPEED if speed is None else speed)
        time = check.positive("settle_time", SETTLE_TIME if time is None else time,
                              allow_zero=True)
        orientation = check.positive(
            "orientation_tolerance",
            ORIENTATION_TOLERANCE if orientation_tolerance is None else orientation_tolerance)
        return cls(tolerance, speed, time, orientation, settle_window(time, control_period))

    def new_window(self, position_dim: int, pose: bool) -> SettleWindow:
        return SettleWindow(self.window, position_dim, pose)

    def settled(self, ee: np.ndarray, speed: np.ndarray, count: np.ndarray, points: np.ndarray,
                quat: np.ndarray | None = None, goal_quat: np.ndarray | None = None
                ) -> np.ndarray:
        """Whether windows (B, W, p) of positions, (B, W) of joint speeds and (B, W, 4) of
        orientations, ``count`` (B,) ticks filled, are settled at the optimal points (B, p) and
        goal orientations (B, 4); (B,) bool."""
        angle = None if quat is None else quaternion_angle(quat, goal_quat[:, None, :])
        ok = rest_near(ee, speed, points, self.tolerance, self.speed, angle,
                       self.orientation_tolerance)
        return (count >= self.window) & ok.all(axis=-1)

    def rewards(self, desired: np.ndarray, points: np.ndarray,
                infos: Sequence[dict[str, Any]]) -> np.ndarray:
        """The sparse rewards (B,) of ``infos``' windows for goals ``desired`` (B, target_size)
        whose optimal positions are ``points`` (B, p): 0 settled, else −1; a step that failed
        numerically is never settled."""
        missing = [key for key in SETTLE_INFO if key not in infos[0]]
        if missing:
            raise InvalidArgumentError(
                f"compute_reward needs the step's info with {', '.join(missing)}; SB3's "
                "HerReplayBuffer passes it only with replay_buffer_kwargs copy_info_dict=True"
            )
        p = points.shape[1]
        quat = (np.stack([info["settle_quat"] for info in infos]) if desired.shape[1] > p
                else None)
        settled = self.settled(
            np.stack([info["settle_ee"] for info in infos]),
            np.stack([info["settle_joint_speed"] for info in infos]),
            np.array([info["settle_ticks"] for info in infos]), points, quat,
            None if quat is None else desired[:, p:])
        failed = np.array([bool(info.get("numerical_failure", False)) for info in infos])
        return np.where(settled & ~failed, 0.0, -1.0)
