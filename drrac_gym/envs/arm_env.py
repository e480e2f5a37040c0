"""The arm env: a robot + a task + a controller over one tick loop, behind Gymnasium's API.

:class:`ArmEnv` is thin: the :class:`~drrac_gym.robots.base.Robot` knows the arm (model, base
frame, reachable set, start and goal sampling, IK), the task (:mod:`drrac_gym.tasks`) the action ↔
target mapping and observation extras, the :class:`~drrac_gym.control.ArmController` the whole
control side (a*, law, damping, held joints, computed torque), and the
:class:`~drrac_gym.control.TickLoop` an env step's control ticks and numerical failures.
What is left here is the observation, the reward, ``info``, reset options and rendering. The
registered envs (``two_link.py``, ``puma560.py``, ``mjcf_arm.py``) pick a robot and a task and
carry the docstring tables.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Sequence
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from drrac_gym import validation as check
from drrac_gym.control import (
    FAILURE_JOINT_SPEED,
    LAW_NAMES,
    SINGULAR_BAND,
    TORQUE_HOLDS,
    ArmController,
    TickLoop,
    TickRecords,
    kernel,
)
from drrac_gym.control.nullspace import NullspacePosture
from drrac_gym.control.rotations import quat_to_mat
from drrac_gym.envs import rendering as r
from drrac_gym.envs.batch_step import MUJOCO_WARNINGS, command, observe, outcome
from drrac_gym.errors import InvalidArgumentError
from drrac_gym.gl import require_display
from drrac_gym.metrics import SETTLE_TOLERANCE as SUCCESS_TOLERANCE
from drrac_gym.robots.base import ASSETS, Robot
from drrac_gym.tasks import PositionTask
from drrac_gym.tasks.success import (
    REWARD_TYPES,
    SETTLE_DEFAULTS,
    SettledSuccess,
    optimal_points,
)

__all__ = [
    "ASSETS", "CONTROLLERS", "GOAL_FREE_REWARD_TERMS", "MUJOCO_WARNINGS", "RESET_OPTIONS",
    "TORQUE_HOLDS", "ArmEnv", "SettledPoseV1", "SettledSuccessV1",
]

#: The controller kwarg's values: the laws of :mod:`drrac_gym.control`.
CONTROLLERS = LAW_NAMES

RENDER_MODES = ("human", "rgb_array")
RESET_OPTIONS = ("q0", "qd0", "ee0", "branch", "goal")

OBS_MODES = ("flat", "dict")
#: The reward terms of ``info`` that do not depend on the goal (:meth:`goal_reward` reads them).
GOAL_FREE_REWARD_TERMS = ("reward_degenerate_speed", "reward_target_jump", "reward_failure")
#: Env steps of end-effector trail drawn when rendering.
TRAIL_LENGTH = 40
#: Largest goal coordinate (m) a reset option may give: far beyond every arm here, and small
#: enough for exact float32 observations to a micrometre.
GOAL_LIMIT = 100.0


class ArmEnv(gym.Env):
    """Base of the arm envs (not registered itself): ``ArmEnv(robot, task, site, driven_joints,
    nullspace=None, **kwargs)`` (``nullspace``: a redundant arm's posture task,
    :mod:`drrac_gym.control.nullspace`). See the registered envs' docstrings for the tables."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": list(RENDER_MODES), "render_fps": 20}
    #: σ_min below which the arm is in the singular band (where Lin–Wu damping is at its maximum).
    singular_band: ClassVar[float] = SINGULAR_BAND
    #: ``info["is_success"]`` (v0): ``distance − optimal_distance`` below this (m), no numerical
    #: failure. A v1 env's instance has its settled-success ``success_tolerance`` instead.
    success_tolerance: ClassVar[float] = SUCCESS_TOLERANCE
    #: The env's version: 0 the paper's setting; 1 (:class:`SettledSuccessV1`) settled success,
    #: ``reward_type``, ``info["cost"]``.
    version: ClassVar[int] = 0

    def __init__(
        self,
        robot: Robot,
        task: PositionTask,
        site: str,
        driven_joints: Sequence[int] | None,
        nullspace: NullspacePosture | None = None,
        /,
        *,
        controller: str = "drrac",
        damping: float | Callable[[float], float] | None = None,
        kp: float | np.ndarray | None = None,
        kd: float | np.ndarray | None = None,
        max_speed: float | None | str = "default",
        control_period: float | None = None,
        physics_timestep: float | None = None,
        ticks_per_step: int | None = None,
        torque_hold: str = "physics",
        torque_mode: str = "default",
        unreachable_fraction: float = 0.5,
        degenerate_speed_penalty: float = 0.01,
        target_jump_penalty: float = 0.05,
        failure_penalty: float = 10.0,
        terminate_on_failure: bool = True,
        obs_mode: str = "flat",
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        camera: str | int | None = None,
        **unknown: Any,
    ) -> None:
        check.no_unknown_kwargs(type(self), unknown)
        defaults = robot.defaults
        self.robot, self.task = robot, task
        physics_timestep = check.positive(
            "physics_timestep", defaults.physics_timestep if physics_timestep is None else physics_timestep
        )
        self.ticks_per_step = check.positive_int(
            "ticks_per_step", defaults.ticks_per_step if ticks_per_step is None else ticks_per_step
        )
        self.unreachable_fraction = check.fraction("unreachable_fraction", unreachable_fraction)
        self.degenerate_speed_penalty = check.positive(
            "degenerate_speed_penalty", degenerate_speed_penalty, allow_zero=True
        )
        self.target_jump_penalty = check.positive(
            "target_jump_penalty", target_jump_penalty, allow_zero=True
        )
        self.failure_penalty = check.positive("failure_penalty", failure_penalty, allow_zero=True)
        self.terminate_on_failure = check.flag("terminate_on_failure", terminate_on_failure)
        self.obs_mode = check.choice("obs_mode", obs_mode, OBS_MODES)
        if render_mode is not None:
            check.choice("render_mode", render_mode, RENDER_MODES)
        if render_mode == "human":  # MuJoCo's viewer ends the process when it finds no display
            require_display()
        self.render_mode = render_mode
        self.width = check.positive_int("width", width)
        self.height = check.positive_int("height", height)

        self.model = robot.build_model()
        camera = robot.camera if camera is None else camera
        cameras = [self.model.camera(i).name for i in range(self.model.ncam)]
        self.camera = -1 if camera is None else check.camera(camera, cameras)
        self.model.opt.timestep = physics_timestep
        self.data = mujoco.MjData(self.model)
        self._reset_data()
        self.controller = ArmController(
            self.model, self.data, site, task_space=task.space, law=controller, damping=damping,
            kp=defaults.kp if kp is None else kp, kd=defaults.kd if kd is None else kd,
            max_speed=defaults.max_speed if isinstance(max_speed, str) and max_speed == "default"
            else max_speed,
            control_period=defaults.control_period if control_period is None else control_period,
            driven_joints=driven_joints, base_position=robot.base_position,
            torque_hold=torque_hold,
            torque_mode=defaults.torque_mode if torque_mode == "default" else torque_mode,
            nullspace=nullspace,
        )
        self.tick_loop = TickLoop(self.controller, self.ticks_per_step)
        kernel.warn_if_missing()
        self._settle_kwargs(**getattr(self, "_v1_kwargs", {}))
        self._row = slice(0, 1)
        self.control_period = self.controller.control_period
        self.substeps = self.controller.substeps
        self.dt = self.control_period * self.ticks_per_step
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}

        n, p = self.model.nv, task.position_dim
        self.n_joints, self.position_dim = n, p
        self.workspace = robot.workspace
        self.report_joint_limits = bool(self.model.jnt_limited.any())
        self.action_space = spaces.Box(-1.0, 1.0, shape=(task.action_dim,), dtype=np.float32)
        obs_size = 3 * n + 3 * p + task.extra_obs_dim + 1
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(obs_size,), dtype=np.float32)
        if self.obs_mode == "dict":
            goal_box = spaces.Box(-np.inf, np.inf, shape=(task.target_size,), dtype=np.float64)
            self.observation_space = spaces.Dict({
                "observation": spaces.Box(-np.inf, np.inf, shape=(3 * n + 1,), dtype=np.float32),
                "achieved_goal": goal_box,
                "desired_goal": goal_box,
            })
        self.goal = np.zeros(task.target_size)
        #: The episode's action reference: the goal, or the projected goal
        #: (``action_mode="projected_offset"``; :meth:`PositionTask.reference`).
        self.action_reference = self.goal
        self.target = np.zeros(task.target_size)
        self.optimal_distance = 0.0
        self.optimal_point = np.zeros(p)
        self.settle_window = (None if self.success is None
                              else self.success.new_window(p, task.target_size > p))
        self._renderer = None
        self._trail: deque[np.ndarray] = deque(maxlen=TRAIL_LENGTH)

    def _settle_kwargs(self, reward_type: str = "dense", success_tolerance: float | None = None,
                       settle_speed: float | None = None, settle_time: float | None = None,
                       orientation_tolerance: float | None = None) -> None:
        """``reward_type`` and :attr:`success` (a :class:`SettledSuccess`, None in v0) from the
        v1 kwargs (:class:`SettledSuccessV1`)."""
        self.reward_type = check.choice("reward_type", reward_type, REWARD_TYPES)
        self.success = None if self.version == 0 else SettledSuccess.of(
            self.controller.control_period, success_tolerance, settle_speed, settle_time,
            orientation_tolerance)
        if self.success is not None:
            self.success_tolerance = self.success.tolerance
            self.settle_speed, self.settle_time = self.success.speed, self.success.time
            if self.task.target_size > self.task.position_dim:
                self.orientation_tolerance = self.success.orientation_tolerance

    # ------------------------------------------------------------------ the task's terms
    @property
    def action_mode(self) -> str:
        return self.task.action_mode

    @property
    def action_scale(self) -> float:
        return self.task.action_scale

    @property
    def target_low(self) -> np.ndarray:
        """Low corner of the ``"absolute"`` action's target box (m, base frame)."""
        return self.task.box_low

    @property
    def target_high(self) -> np.ndarray:
        return self.task.box_high

    @property
    def compute_reward(self) -> Callable[..., float | np.ndarray]:
        """:meth:`goal_reward`, with ``obs_mode="dict"`` only: a flat env has no
        ``compute_reward`` (``hasattr`` is False), so that checkers do not take it for a goal env."""
        if self.obs_mode != "dict":
            raise AttributeError("compute_reward exists with obs_mode='dict' only")
        return self.goal_reward

    # ------------------------------------------------------------------ Gymnasium API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray | dict[str, np.ndarray], dict[str, Any]]:
        seed = check.seed(seed)
        q0, qd0, goal = self._parse_reset_options(options)
        super().reset(seed=seed)
        pose = self.task.target_size > self.position_dim
        if q0 is None:
            q0 = self.robot.sample_start(self.np_random, pose)
        if goal is None:
            goal = self.task.sample_goal(self.np_random, self.robot, self.unreachable_fraction, q0)
        self._reset_data()
        self.data.qpos[:] = q0
        self.data.qvel[:] = qd0
        self.controller.hold(q0)
        mujoco.mj_forward(self.model, self.data)
        self.goal = goal
        self.action_reference = self.task.reference(goal, self.workspace)
        self.optimal_distance = self.workspace.distance(goal[: self.position_dim])
        if self.settle_window is not None:
            self.optimal_point = np.asarray(self.workspace.project(goal[: self.position_dim]),
                                            dtype=float)
            self.settle_window.clear()
        self.controller.gather()
        self.target = self.controller.measure(gather=False)[0].copy()
        obs, info = self._observe(numerical_failure=False)
        info["action_clipped"] = False
        if self.report_joint_limits:
            info["joint_limit_contacts"] = 0
        self._trail.clear()
        return obs, info

    def step(
        self, action: Any
    ) -> tuple[np.ndarray | dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        a = check.finite_vector("action", action, self.action_space.shape[0])
        clipped, previous_target = command([self], a[None])
        records, failed = self.tick_loop.run(self.target[None])
        return self._outcome(records, failed, clipped, previous_target)

    def _outcome(
        self, records: TickRecords, failed: np.ndarray, clipped: np.ndarray,
        previous_target: np.ndarray
    ) -> tuple[np.ndarray | dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """The second half of :meth:`step`, once the ticks have run (the batch-of-one arrays of
        :func:`~drrac_gym.envs.batch_step.outcome`): observation, reward, flags and info."""
        obs, rewards, terminated, truncated, infos = outcome(
            [self], self.controller, self._row, records, failed, clipped, previous_target)
        info = infos[0]
        if self.render_mode is not None:
            self._trail.append(self._to_world(info["ee"]))
            if self.render_mode == "human":
                self.render()
        return obs[0], float(rewards[0]), bool(terminated[0]), bool(truncated[0]), info

    def goal_reward(
        self, achieved_goal: Any, desired_goal: Any, info: dict[str, Any] | Sequence[dict[str, Any]]
    ) -> float | np.ndarray:
        """The step reward had the goal been ``desired_goal``; with ``obs_mode="dict"`` it is also
        the env's ``compute_reward`` (the goal-env interface of HER relabelling).

        ``achieved_goal`` and ``desired_goal`` are (target_size,) or (batch, target_size), as in
        the ``"dict"`` observation; ``info`` is that step's info, or a sequence (or array) of
        ``batch`` infos. ``reward_type="dense"``: only ``reward_distance`` depends on the goal:
        −(‖achieved − desired‖ − distance of desired to the reachable set), positions only; the
        other terms (:data:`GOAL_FREE_REWARD_TERMS`) are read from ``info``. ``"sparse"``: 0 if
        the info's settle window (:mod:`drrac_gym.tasks.success`) is settled at the nearest
        reachable point to ``desired`` (and its orientation), else −1. Either way SB3's
        ``HerReplayBuffer`` needs ``copy_info_dict=True``. Returns a float for one goal, else an
        array (batch,), equal to the env's reward bit for bit for the goal the step ran with.
        """
        size, p = self.task.target_size, self.position_dim
        achieved, single = check.finite_rows("achieved_goal", achieved_goal, size)
        desired = check.finite_rows("desired_goal", desired_goal, size)[0]
        infos = [info] if isinstance(info, dict) else list(info)
        if not (len(achieved) == len(desired) == len(infos)):
            raise InvalidArgumentError(
                f"compute_reward needs one info per goal: got {len(achieved)} achieved, "
                f"{len(desired)} desired goals and {len(infos)} infos"
            )
        if self.reward_type == "sparse":
            rewards = self.success.rewards(desired, optimal_points(self.workspace, desired[:, :p]),
                                           infos)
            return float(rewards[0]) if single else rewards
        rewards = np.empty(len(achieved))
        for k, (a, g, step_info) in enumerate(zip(achieved, desired, infos)):
            missing = [term for term in GOAL_FREE_REWARD_TERMS if term not in step_info]
            if missing:
                raise InvalidArgumentError(
                    f"compute_reward needs the step's info with {', '.join(missing)}; SB3's "
                    "HerReplayBuffer passes it only with replay_buffer_kwargs copy_info_dict=True"
                )
            distance = float(np.linalg.norm(a[:p] - g[:p]))
            rewards[k] = -(distance - self.workspace.distance(g[:p]))
            for term in GOAL_FREE_REWARD_TERMS:
                rewards[k] += step_info[term]
        return float(rewards[0]) if single else rewards

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode= to make()")
            return None
        if self._renderer is None:
            self._renderer = r.ArmRenderer(
                self.model, self.data, self.render_mode, self.width, self.height, self.camera
            )
        return self._renderer.render(self._scene_markers())

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def action_from_target(self, target: Any) -> np.ndarray:
        """The action (float32) that commands the physical ``target`` (base frame, m) in the env's
        action mode. Raises ``ValueError`` if the target cannot be commanded (outside the box)."""
        target = self.task.check_target("target", target)
        action = self.task.action_from_target(target, self.action_reference, self.target)
        if np.any(np.abs(action) > 1.0 + 1e-9):
            raise InvalidArgumentError(
                f"target {target.tolist()} cannot be commanded in action_mode={self.action_mode!r}: "
                f"it needs action {action.tolist()}, outside [-1, 1]"
            )
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    # ------------------------------------------------------------------ internals
    def _reset_data(self) -> None:
        """``mj_resetData``, then MuJoCo's warning counters at 1: MuJoCo prints (and appends to
        MUJOCO_LOG.TXT) a warning only while its counter is 0, so the env stays silent, and
        ``info["mujoco_warnings"]`` reports counter − 1."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.warning.number[:] = 1

    def _parse_reset_options(self, options: dict[str, Any] | None):
        options = {} if options is None else options
        if not isinstance(options, dict):
            raise InvalidArgumentError(f"options must be a dict, got {type(options).__name__}")
        unknown = [key for key in options if key not in RESET_OPTIONS]
        if unknown:
            raise InvalidArgumentError(
                f"unknown reset option(s) {check.unknown_names(unknown, RESET_OPTIONS)}; "
                f"allowed: {', '.join(RESET_OPTIONS)}"
            )
        n, p = self.n_joints, self.position_dim
        if "q0" in options and "ee0" in options:
            raise InvalidArgumentError("reset options q0 and ee0 are exclusive: give one of them")
        q0 = None
        if "q0" in options:
            q0 = check.finite_vector("q0", options["q0"], n)
            limited = self.model.jnt_limited[:n].astype(bool)
            low, high = self.model.jnt_range[:n].T
            outside = limited & ((q0 < low) | (q0 > high))
            if outside.any():
                raise InvalidArgumentError(
                    f"q0 {q0.tolist()} is outside the joint limits {self.model.jnt_range[:n].tolist()}"
                    f" rad at joint(s) {(np.flatnonzero(outside) + 1).tolist()}"
                )
        elif "ee0" in options:
            ee0 = self.task.check_target("ee0", options["ee0"])
            rotation = quat_to_mat(ee0[p:]) if ee0.size > p else None
            try:
                q0 = self.robot.inverse_kinematics(ee0[:p], rotation, options.get("branch"))
            except ValueError as err:
                raise InvalidArgumentError(f"reset option ee0: {err}") from None
        elif "branch" in options:
            raise InvalidArgumentError("reset option branch only applies together with ee0")
        qd0 = check.finite_vector("qd0", options.get("qd0", np.zeros(n)), n)
        if not math.hypot(*qd0) < FAILURE_JOINT_SPEED:
            raise InvalidArgumentError(
                f"qd0 must have a norm below the failure speed {FAILURE_JOINT_SPEED:g} rad/s, got "
                f"{qd0.tolist()}"
            )
        goal = None
        if "goal" in options:
            goal = self.task.check_target("goal", options["goal"])
            if np.any(np.abs(goal[:p]) > GOAL_LIMIT):
                raise InvalidArgumentError(
                    f"goal position must be within ±{GOAL_LIMIT:g} m per axis, got {goal.tolist()}"
                )
        return q0, qd0, goal

    def _observe(
        self, numerical_failure: bool
    ) -> tuple[np.ndarray | dict[str, np.ndarray], dict[str, Any]]:
        obs, infos = observe([self], self.controller, self._row, np.array([numerical_failure]))
        return obs[0], infos[0]

    def _to_world(self, x: np.ndarray) -> np.ndarray:
        """A base-frame position (p,) as a world point (3,)."""
        world = np.array(self.robot.base_position, dtype=float)
        world[: self.position_dim] += x[: self.position_dim]
        return world

    def _scene_markers(self) -> list:
        """Goal (green), commanded target (yellow), the end-effector trail and the robot's
        workspace outline."""
        size, base = self.robot.marker_size, np.asarray(self.robot.base_position, dtype=float)
        markers = [r.sphere(self._to_world(self.goal), size, r.GOAL_RGBA),
                   r.sphere(self._to_world(self.target), 0.75 * size, r.TARGET_RGBA)]
        if len(self._trail) > 1:
            markers += r.polyline(np.array(self._trail), r.LINE_WIDTH, r.TRAIL_RGBA)
        outline = self.robot.outline
        for radius in outline.circles:
            markers += r.circle(base, radius, r.LINE_WIDTH, r.BOUNDARY_RGBA)
        if outline.cylinder is not None:
            markers.append(r.Marker(mujoco.mjtGeom.mjGEOM_CYLINDER, (*outline.cylinder, 0.0),
                                    base, r.CYLINDER_RGBA))
        return markers


class SettledSuccessV1:
    """Mixin of the v1 envs (before the env class in the bases): the kwargs of settled success
    and the reward type, which :class:`ArmEnv` reads (:mod:`drrac_gym.tasks.success`) and
    ``EzPickle`` records. v0 envs do not take them (the paper's reward and success)."""

    version: ClassVar[int] = 1

    def __init__(self, *args: Any, reward_type: str = "dense",
                 success_tolerance: float = SETTLE_DEFAULTS["success_tolerance"],
                 settle_speed: float = SETTLE_DEFAULTS["settle_speed"],
                 settle_time: float = SETTLE_DEFAULTS["settle_time"], **kwargs: Any) -> None:
        self._v1_kwargs = {"reward_type": reward_type, "success_tolerance": success_tolerance,
                           "settle_speed": settle_speed, "settle_time": settle_time,
                           **self._pose_kwargs(kwargs)}
        super().__init__(*args, **kwargs)
        if hasattr(self, "_ezpickle_kwargs"):  # the v1 kwargs of the constructor call too
            self._ezpickle_kwargs = {**self._ezpickle_kwargs, **self._v1_kwargs}

    def _pose_kwargs(self, kwargs: dict[str, Any]) -> dict[str, Any]:
        return {}


class SettledPoseV1(SettledSuccessV1):
    """:class:`SettledSuccessV1` of a pose env: also ``orientation_tolerance`` (rad)."""

    def __init__(self, *args: Any,
                 orientation_tolerance: float = SETTLE_DEFAULTS["orientation_tolerance"],
                 **kwargs: Any) -> None:
        self._orientation_tolerance = orientation_tolerance
        super().__init__(*args, **kwargs)

    def _pose_kwargs(self, kwargs: dict[str, Any]) -> dict[str, Any]:
        return {"orientation_tolerance": self._orientation_tolerance}
