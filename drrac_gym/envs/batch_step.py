"""An env step's Python for N sub-envs at once: the actions' targets before the ticks
(:func:`command`), the observation, reward and info after them (:func:`outcome`).

The single env is a batch of one: :class:`~drrac_gym.envs.arm_env.ArmEnv` and the batched vector
env (:mod:`drrac_gym.vector.batched`) both call these functions, so a sub-env
gets the bits it would get alone. Every quantity is computed row by row with operations whose
result for a row does not depend on the other rows (element-wise ufuncs, a BLAS dot product per
row, reductions along a row); what has no batched form (σ of each final Jacobian through LAPACK,
the info dicts) runs per sub-env.

``envs`` are sub-envs of one kind (same class and settings); ``rows`` (a slice where they are
contiguous, else indices) are their rows in the batch controller ``ctl``'s measurement buffer,
which is current (measured after the step's last tick, or after a reset).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import mujoco
import numpy as np

from drrac_gym.control import BatchArmController, TickRecords
from drrac_gym.control.command import row_dot

#: A sub-env: an :class:`~drrac_gym.envs.arm_env.ArmEnv` (which calls these functions; typed
#: loosely here so that this module does not import it back).
ArmEnv = Any

__all__ = ["MUJOCO_WARNINGS", "command", "observe", "outcome"]

#: MuJoCo's warnings (``mjtWarning``, lower case without the prefix), as ``info["mujoco_warnings"]``
#: reports them.
MUJOCO_WARNINGS = tuple(
    name.removeprefix("mjWARN_").lower()
    for name in mujoco.mjtWarning.__members__ if name != "mjNWARNING"
)


def _stack(arrays: list[np.ndarray]) -> np.ndarray:
    """``np.stack(arrays)``; for one array, a view of it with a leading axis of one (the same
    values, without ``np.stack``'s cost for the single env)."""
    return arrays[0][None] if len(arrays) == 1 else np.stack(arrays)


def command(envs: Sequence[ArmEnv], actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The first half of a step: the actions (N, action_dim), finite (the caller checks them),
    set the sub-envs' targets, each clipped to [−1, 1]. Returns which actions were clipped (N,)
    and the targets before (N, target_size)."""
    a = np.asarray(actions, dtype=float)
    clipped = np.any(np.abs(a) > 1.0, axis=1)
    if clipped.any():
        a = np.minimum(np.maximum(a, -1.0), 1.0)
    previous = _stack([env.target for env in envs]).copy()
    references = _stack([env.action_reference for env in envs])
    for env, target in zip(envs, envs[0].task.targets_from_actions(a, references, previous)):
        env.target = target
    return clipped, previous


def observe(envs: Sequence[ArmEnv], ctl: BatchArmController, rows: slice | np.ndarray,
            failed: np.ndarray) -> tuple[list[Any], list[dict[str, Any]]]:
    """The observations and the state part of the infos of ``envs`` (``failed`` (N,) bool: the
    step failed numerically)."""
    first = envs[0]
    task, p = first.task, first.position_dim
    x = ctl.task_space.state(ctl.xpos[rows], ctl.xquat[rows], ctl.base)
    sigma = ctl.sigma[rows].copy()  # of the state the step ended in (measured with it)
    sigma_min = sigma[:, -1]
    qpos, qvel = ctl.qpos[rows], ctl.qvel[rows]
    goals = _stack([env.goal for env in envs]).copy()
    ee, goal_pos = x[:, :p], goals[:, :p]
    extra_obs, extra_info = task.observe_extra(x, goals)
    cos, sin = np.cos(qpos), np.sin(qpos)
    if first.obs_mode == "flat":
        flat = np.concatenate([cos, sin, qvel, ee, goal_pos, goal_pos - ee, *extra_obs,
                               sigma_min[:, None]], axis=1).astype(np.float32)
        observations: list[Any] = list(flat)
    else:
        inner = np.concatenate([cos, sin, qvel, sigma_min[:, None]], axis=1).astype(np.float32)
        observations = [{"observation": inner[i], "achieved_goal": x[i], "desired_goal": goals[i]}
                        for i in range(len(envs))]
    distance = np.sqrt(row_dot(ee - goal_pos, ee - goal_pos))
    optimal = np.array([env.optimal_distance for env in envs], dtype=float)
    if first.success is None:
        success = ~failed & (distance - optimal < first.success_tolerance)
    else:
        success = ~failed & _settled(envs, goals)
    targets = _stack([env.target for env in envs]).copy()
    warnings = (_stack([env.data.warning.number for env in envs]) - 1).tolist()
    distances, optimals = distance.tolist(), optimal.tolist()
    successes, failures = success.tolist(), failed.tolist()
    infos = []
    for i, env in enumerate(envs):
        info = {
            "ee": ee[i],
            "goal": goals[i],
            "target": targets[i],
            "sigma": sigma[i],
            "rho": ctl.rho(sigma_min[i]),
            "distance": distances[i],
            "optimal_distance": optimals[i],
            "is_success": successes[i],
            "numerical_failure": failures[i],
            "mujoco_warnings": dict(zip(MUJOCO_WARNINGS, warnings[i])),
        }
        for key, value in extra_info.items():
            info[key] = float(value[i]) if value.ndim == 1 else value[i]
        if env.settle_window is not None:
            info.update(env.settle_window.info())
        infos.append(info)
    return observations, infos


def _settled(envs: Sequence[ArmEnv], goals: np.ndarray) -> np.ndarray:
    """Whether each v1 sub-env's settle window is settled at its optimal point (N,) bool
    (:meth:`~drrac_gym.tasks.success.SettledSuccess.settled`)."""
    windows = [env.settle_window for env in envs]
    pose = windows[0].quat is not None
    p = envs[0].position_dim
    return envs[0].success.settled(
        np.stack([w.ee for w in windows]), np.stack([w.speed for w in windows]),
        np.array([w.count for w in windows]), np.stack([env.optimal_point for env in envs]),
        np.stack([w.quat for w in windows]) if pose else None, goals[:, p:] if pose else None)


def _push_ticks(envs: Sequence[ArmEnv], records: TickRecords) -> None:
    """Each v1 sub-env's valid ticks of the step into its settle window."""
    for i, env in enumerate(envs):
        valid = records.valid[i]
        quat = None if records.ee_quat is None else records.ee_quat[i][valid]
        env.settle_window.push(records.ee[i][valid], records.qvel[i][valid], quat)


def _step_cost(records: TickRecords, band: float, dt: float) -> np.ndarray:
    """``info["cost"]`` (N,), rad: the step's degenerate joint travel, Σ over its valid ticks of
    Σ_{i: σ_i < band} |v_iᵀ q̇| Δt (the ``degenerate_joint_travel`` metric's sum, per step)."""
    singular = (records.sigma < band) & records.valid[..., None]
    return np.sum(np.where(singular, np.abs(records.singular_speed), 0.0), axis=(1, 2)) * dt


def outcome(envs: Sequence[ArmEnv], ctl: BatchArmController, rows: slice | np.ndarray,
            records: TickRecords, failed: np.ndarray, clipped: np.ndarray, previous: np.ndarray,
            ticks: bool = True
            ) -> tuple[list[Any], np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
    """Observations, rewards (N,), terminated (N,), truncated (N,) and infos of ``envs`` after a
    step whose tick ``records`` have one row per sub-env, given which steps failed, which actions
    were clipped and the targets before the step (N, target_size); ``info["ticks"]`` unless
    ``ticks`` is False."""
    first = envs[0]
    if first.success is not None:
        _push_ticks(envs, records)
    observations, infos = observe(envs, ctl, rows, failed)
    valid = records.valid
    n_valid = valid.sum(axis=1)
    in_band = (records.sigma[..., -1] < first.singular_band) & valid
    speed = np.sum(records.singular_speed[..., -1] * in_band, axis=1)
    degenerate = np.divide(speed, n_valid, out=np.zeros_like(speed), where=n_valid > 0)
    p = first.position_dim
    targets = _stack([env.target for env in envs])
    jump = targets[:, :p] - previous[:, :p]
    jump = np.sqrt(row_dot(jump, jump))
    distance = np.array([info["distance"] for info in infos])
    optimal = np.array([info["optimal_distance"] for info in infos])
    terms = {
        "reward_distance": -(distance - optimal),
        "reward_degenerate_speed": -first.degenerate_speed_penalty * degenerate,
        "reward_target_jump": -first.target_jump_penalty * jump,
        "reward_failure": np.where(failed, -first.failure_penalty, 0.0),
    }
    rewards = np.zeros(len(envs))
    if first.reward_type == "sparse":
        rewards = np.where([info["is_success"] for info in infos], 0.0, -1.0)
        terms = {}
    for term in terms.values():
        rewards += term
    contacts = records.joint_limit.any(axis=2).sum(axis=1)
    cost = None if first.success is None else _step_cost(
        records, first.singular_band, first.control_period).tolist()
    for i, info in enumerate(infos):
        if cost is not None:
            info["cost"] = cost[i]
        for key, term in terms.items():
            info[key] = float(term[i])
        info["action_clipped"] = bool(clipped[i])
        if first.report_joint_limits:
            info["joint_limit_contacts"] = int(contacts[i])
        if ticks:
            info["ticks"] = records.arm(i).as_info()
    zeros = np.zeros(len(envs), dtype=bool)
    if first.terminate_on_failure:
        return observations, rewards, failed.copy(), zeros, infos
    return observations, rewards, zeros, failed.copy(), infos

