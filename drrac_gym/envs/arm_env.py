"""The base environment: a MuJoCo arm under a resolved-acceleration controller.

One env step runs ``ticks_per_step`` control ticks. At each tick the controller measures the
state, forms the Cartesian command a* (eq. 6, or eqs. 37–38 with a speed limit) towards the
commanded target, and its law (RAC, DARAC eq. 12, DRRAC eq. 24, Wampler–Leifer eq. 14) turns it
into a joint acceleration q̈*. Inside the tick, the computed torque τ = M(q) q̈* + f(q, q̇)
(eqs. 3–5) is recomputed from the current state at every physics step (``torque_hold="physics"``,
the paper's ideal inner loop) or held for the whole tick (``torque_hold="control"``).

The loop keeps one invariant: whenever control code runs, ``mj_step1`` (positions, velocities,
mass matrix, bias forces) is up to date for the current state, and ``mj_step2`` integrates.
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Sequence
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from drrac_gym.control import (
    LAW_NAMES,
    LinWuDamping,
    ResolvedAccelerationController,
    as_damping,
    task_acceleration,
)
from drrac_gym.envs import validation as check
from drrac_gym.robots.workspace import Workspace

ASSETS = os.path.join(os.path.dirname(__file__), "assets")

CONTROLLERS = LAW_NAMES
TORQUE_HOLDS = ("physics", "control")
ACTION_MODES = ("absolute", "goal_offset", "delta")
RENDER_MODES = ("human", "rgb_array")
RESET_OPTIONS = ("q0", "qd0", "ee0", "branch", "goal")
OBS_MODES = ("flat", "dict")
#: The reward terms of ``info`` that do not depend on the goal (:meth:`compute_reward` reads them).
GOAL_FREE_REWARD_TERMS = ("reward_degenerate_speed", "reward_target_jump")

#: Env steps of end-effector trail drawn when rendering.
TRAIL_LENGTH = 40
#: Joint speed (rad/s) beyond which the simulation counts as numerically failed.
FAILURE_JOINT_SPEED = 1.0e3
#: Largest goal coordinate (m) a reset option may give: far beyond every arm here, and small
#: enough for exact float32 observations to a micrometre.
GOAL_LIMIT = 100.0
#: MuJoCo's warnings (``mjtWarning``, lower case without the prefix), as ``info["mujoco_warnings"]``
#: reports them.
MUJOCO_WARNINGS = tuple(
    name.removeprefix("mjWARN_").lower()
    for name in mujoco.mjtWarning.__members__ if name != "mjNWARNING"
)
#: The warnings by which MuJoCo reports an unstable simulation (non-finite or huge qpos, qvel,
#: qacc, ctrl); any of them in a step is a numerical failure.
INSTABILITY_WARNINGS = np.array([int(w) for w in (
    mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADCTRL,
)])


class ResolvedAccelerationArmEnv(gym.Env, EzPickle):
    """Base class of the drrac_gym envs; subclasses set the class attributes below and may override
    the ``_task_*`` hooks (position task by default). See :class:`TwoLinkEnv` for the tables."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": list(RENDER_MODES), "render_fps": 20}

    xml_file: ClassVar[str]
    ee_site: ClassVar[str] = "ee"
    #: Task-space dimension m (rows of the task Jacobian).
    task_dim: ClassVar[int]
    #: Size of a goal / target / ``ee0`` (default: the action size, ``target_low.size``; the pose
    #: env's 7 = position + quaternion).
    target_dim: ClassVar[int | None] = None
    #: Size of the action (default ``target_low.size``; the pose env's 6 = position + rotation).
    action_dim: ClassVar[int | None] = None
    #: Report ``info["joint_limit_contacts"]`` (arms with joint limits in the model).
    report_joint_limits: ClassVar[bool] = False
    #: Extra observation entries of :meth:`_observe_extra` (inserted before σ_min).
    extra_obs_dim: ClassVar[int] = 0
    #: Components of the end-effector position reported as ``ee`` (2 planar, 3 spatial).
    position_dim: ClassVar[int]
    #: Indices of the joints driven by the resolved-acceleration law; the others are held by a
    #: joint-space computed-torque PD at their reset angle.
    driven_joints: ClassVar[tuple[int, ...]]
    #: World position (m) of the base frame's origin; its axes are the world's.
    base_position: ClassVar[tuple[float, float, float]] = (0.0, 0.0, 0.0)
    #: Target box of the ``"absolute"`` action mode, base frame (m).
    target_low: ClassVar[np.ndarray]
    target_high: ClassVar[np.ndarray]
    default_kp: ClassVar[float]
    default_kd: ClassVar[float]
    default_control_period: ClassVar[float]
    default_physics_timestep: ClassVar[float] = 0.001
    default_ticks_per_step: ClassVar[int]
    default_camera: ClassVar[str | None] = None
    #: Radius of the goal marker (m); the target's is 3/4 of it, the trail's width 1/5.
    marker_size: ClassVar[float] = 0.035
    #: Default step of the ``"goal_offset"`` and ``"delta"`` modes (m per unit action).
    goal_offset_scale: ClassVar[float] = 0.3
    delta_scale: ClassVar[float] = 0.05
    #: Held joints' PD gains (1/s², 1/s).
    hold_kp: ClassVar[float] = 64.0
    hold_kd: ClassVar[float] = 16.0
    #: σ_min below which the arm is in the singular band (where Lin–Wu damping is at its maximum).
    singular_band: ClassVar[float] = 0.02

    workspace: Workspace

    def __init__(
        self,
        *,
        controller: str = "drrac",
        damping: float | Callable[[float], float] | None = None,
        kp: float | np.ndarray | None = None,
        kd: float | np.ndarray | None = None,
        max_speed: float | None = None,
        control_period: float | None = None,
        physics_timestep: float | None = None,
        ticks_per_step: int | None = None,
        torque_hold: str = "physics",
        action_mode: str = "absolute",
        action_scale: float | None = None,
        unreachable_fraction: float = 0.5,
        degenerate_speed_penalty: float = 0.01,
        target_jump_penalty: float = 0.05,
        obs_mode: str = "flat",
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        camera: str | int | None = None,
        **unknown: Any,
    ) -> None:
        check.no_unknown_kwargs(type(self), unknown)
        EzPickle.__init__(
            self, controller=controller, damping=damping, kp=kp, kd=kd, max_speed=max_speed,
            control_period=control_period, physics_timestep=physics_timestep,
            ticks_per_step=ticks_per_step, torque_hold=torque_hold, action_mode=action_mode,
            action_scale=action_scale, unreachable_fraction=unreachable_fraction,
            degenerate_speed_penalty=degenerate_speed_penalty,
            target_jump_penalty=target_jump_penalty, obs_mode=obs_mode, render_mode=render_mode,
            width=width,
            height=height, camera=camera,
        )
        self.controller_name = check.choice("controller", controller, CONTROLLERS)
        self.damping = LinWuDamping() if damping is None else as_damping(damping)
        self.kp = check.gains("kp", self.default_kp if kp is None else kp, self.task_dim)
        self.kd = check.gains("kd", self.default_kd if kd is None else kd, self.task_dim)
        self.max_speed = None if max_speed is None else check.positive("max_speed", max_speed)
        self.control_period = check.positive(
            "control_period", self.default_control_period if control_period is None else control_period
        )
        self.physics_timestep = check.positive(
            "physics_timestep",
            self.default_physics_timestep if physics_timestep is None else physics_timestep,
        )
        self.substeps = check.sampling_ratio(
            "control_period", self.control_period, "physics_timestep", self.physics_timestep
        )
        self.ticks_per_step = check.positive_int(
            "ticks_per_step", self.default_ticks_per_step if ticks_per_step is None else ticks_per_step
        )
        self.torque_hold = check.choice("torque_hold", torque_hold, TORQUE_HOLDS)
        self.action_mode = check.choice("action_mode", action_mode, ACTION_MODES)
        default_scale = {"absolute": 1.0, "goal_offset": self.goal_offset_scale, "delta": self.delta_scale}
        self.action_scale = (
            default_scale[action_mode] if action_scale is None
            else check.positive("action_scale", action_scale)
        )
        self.unreachable_fraction = check.fraction("unreachable_fraction", unreachable_fraction)
        self.degenerate_speed_penalty = check.positive(
            "degenerate_speed_penalty", degenerate_speed_penalty, allow_zero=True
        )
        self.target_jump_penalty = check.positive(
            "target_jump_penalty", target_jump_penalty, allow_zero=True
        )
        self.obs_mode = check.choice("obs_mode", obs_mode, OBS_MODES)
        if self.obs_mode == "dict":
            self.compute_reward = self.goal_reward
        if render_mode is not None:
            check.choice("render_mode", render_mode, RENDER_MODES)
        self.render_mode = render_mode
        self.width = check.positive_int("width", width)
        self.height = check.positive_int("height", height)

        self.model = self._load_model()
        camera = self.default_camera if camera is None else camera
        cameras = [self.model.camera(i).name for i in range(self.model.ncam)]
        self.camera = -1 if camera is None else check.camera(camera, cameras)
        self.model.opt.timestep = self.physics_timestep
        # On an unstable state MuJoCo would reset the data to the model's qpos0 and go on; the env
        # detects the warning and restores the step's start instead.
        self.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        self._state_spec = int(mujoco.mjtState.mjSTATE_INTEGRATION)
        self._saved_state = np.empty(mujoco.mj_stateSize(self.model, self._state_spec))
        self.data = mujoco.MjData(self.model)
        self._reset_data()
        self.dt = self.control_period * self.ticks_per_step
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}
        self.law = ResolvedAccelerationController(
            self.controller_name, self.damping, self.control_period,
            C=float(np.mean(self.kd)) if self.controller_name == "wampler_leifer" else None,
        )

        n = self.model.nv
        self.n_joints = n
        self._driven = np.asarray(self.driven_joints, dtype=np.intp)
        self._held = np.setdiff1d(np.arange(n), self._driven)
        self._all_driven = self._held.size == 0
        self._site = self.model.site(self.ee_site).id
        self._site_body = int(self.model.site_bodyid[self._site])
        self._base = np.asarray(self.base_position, dtype=float)
        self._jacp = np.zeros((3, n))
        self._jacr = np.zeros((3, n))
        self._jdotp = np.zeros((3, n))
        self._qdd = np.zeros(n)
        self._tau = np.zeros(n)
        self._p_box = self.target_low.size
        self._target_size = self.target_dim or self._p_box
        self._has_quat = self._target_size > self.position_dim
        self._limit_type = int(mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT)
        self._box_center = 0.5 * (self.target_high + self.target_low)
        self._box_half = 0.5 * (self.target_high - self.target_low)

        self.action_space = spaces.Box(
            -1.0, 1.0, shape=(self.action_dim or self._p_box,), dtype=np.float32
        )
        obs_size = 3 * n + 3 * self.position_dim + self.extra_obs_dim + 1
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(obs_size,), dtype=np.float32)
        if self.obs_mode == "dict":
            goal_box = spaces.Box(-np.inf, np.inf, shape=(self._target_size,), dtype=np.float64)
            self.observation_space = spaces.Dict({
                "observation": spaces.Box(-np.inf, np.inf, shape=(3 * n + 1,), dtype=np.float32),
                "achieved_goal": goal_box,
                "desired_goal": goal_box,
            })

        self.goal = np.zeros(self._target_size)
        self.target = np.zeros(self._target_size)
        self.optimal_distance = 0.0
        self._q_hold = np.zeros(n)
        self._renderer = None
        self._trail: deque[np.ndarray] = deque(maxlen=TRAIL_LENGTH)

    # ------------------------------------------------------------------ task hooks
    @classmethod
    def _load_model(cls) -> mujoco.MjModel:
        """The compiled MuJoCo model (override to post-process it, e.g. exact inertias)."""
        return mujoco.MjModel.from_xml_path(os.path.join(ASSETS, cls.xml_file))

    def _task_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """End-effector task state x (target_dim,: the position, plus the orientation quaternion
        for a pose task), task Jacobian over the driven joints (m, n_driven), task velocity ẋ (m,)
        and drift J̇q̇ (m,), all in the base frame, from the up-to-date data."""
        m, d, p = self.model, self.data, self.position_dim
        mujoco.mj_jacSite(m, d, self._jacp, None, self._site)
        mujoco.mj_jacDot(m, d, self._jdotp, None, d.site_xpos[self._site], self._site_body)
        jac = self._jacp[:p]
        ee = d.site_xpos[self._site, :p] - self._base[:p]
        return ee, jac[:, self._driven], jac @ d.qvel, self._jdotp[:p] @ d.qvel

    def _task_error(self, ee: np.ndarray, target: np.ndarray) -> np.ndarray:
        return target - ee

    def _check_target(self, name: str, value: Any) -> np.ndarray:
        """A goal / target / ``ee0`` given by the user, checked (``ValueError`` naming ``name``)."""
        return check.finite_vector(name, value, self._target_size)

    def _observe_extra(self, x: np.ndarray) -> tuple[list[np.ndarray], dict[str, Any]]:
        """Extra observation parts (``extra_obs_dim`` entries) and info entries; none here."""
        return [], {}

    def _action_from_valid_target(self, target: np.ndarray) -> np.ndarray:
        """The unclipped action for a checked target (position box part; see action_from_target)."""
        p = self._p_box
        if self.action_mode == "absolute":
            return (target[:p] - self._box_center) / self._box_half
        if self.action_mode == "goal_offset":
            return (target[:p] - self.goal[:p]) / self.action_scale
        return (target[:p] - self.target[:p]) / self.action_scale

    def _sample_start(self) -> np.ndarray:
        raise NotImplementedError

    def _sample_goal(self) -> np.ndarray:
        raise NotImplementedError

    def _inverse_kinematics(self, ee0: np.ndarray, branch: Any) -> np.ndarray:
        raise NotImplementedError

    # ------------------------------------------------------------------ Gymnasium API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray | dict[str, np.ndarray], dict[str, Any]]:
        q0, qd0, goal = self._parse_reset_options(options)
        super().reset(seed=seed)
        if q0 is None:
            q0 = self._sample_start()
        if goal is None:
            goal = self._sample_goal()
        self._reset_data()
        self.data.qpos[:] = q0
        self.data.qvel[:] = qd0
        self._q_hold[:] = q0
        mujoco.mj_forward(self.model, self.data)
        self.goal = goal
        self.optimal_distance = self.workspace.distance(goal[: self.position_dim])
        x = self._task_state()[0]
        self.target = self._initial_target(x)
        obs, info = self._observe(numerical_failure=False)
        info["action_clipped"] = False
        if self.report_joint_limits:
            info["joint_limit_contacts"] = 0
        self._trail.clear()
        return obs, info

    def step(
        self, action: Any
    ) -> tuple[np.ndarray | dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        action, clipped = self._parse_action(action)
        previous_target = self.target
        self.target = self._target_from_action(action)
        ticks, failed = self._run_ticks(self.target)
        obs, info = self._observe(numerical_failure=failed)
        in_band = ticks["sigma_min"] < self.singular_band
        degenerate = (
            float(np.mean(ticks["degenerate_speed"] * in_band)) if in_band.size else 0.0
        )
        jump = float(np.linalg.norm(self.target[: self.position_dim] - previous_target[: self.position_dim]))
        terms = {
            "reward_distance": -(info["distance"] - self.optimal_distance),
            "reward_degenerate_speed": -self.degenerate_speed_penalty * degenerate,
            "reward_target_jump": -self.target_jump_penalty * jump,
        }
        reward = float(sum(terms.values()))
        info.update(terms)
        info["action_clipped"] = clipped
        if self.report_joint_limits:
            info["joint_limit_contacts"] = int(np.count_nonzero(ticks["joint_limit"].any(axis=1)))
        info["ticks"] = ticks
        if self.render_mode is not None:
            self._trail.append(self._to_world(info["ee"]))
            if self.render_mode == "human":
                self.render()
        return obs, reward, False, failed, info

    def goal_reward(
        self, achieved_goal: Any, desired_goal: Any, info: dict[str, Any] | Sequence[dict[str, Any]]
    ) -> float | np.ndarray:
        """The step reward had the goal been ``desired_goal``; with ``obs_mode="dict"`` it is also
        the env's ``compute_reward`` (the goal-env interface of HER relabelling; flat envs have no
        ``compute_reward``, so that checkers do not take them for goal envs).

        ``achieved_goal`` and ``desired_goal`` are (target_dim,) or (batch, target_dim), as in the
        ``"dict"`` observation; ``info`` is that step's info, or a sequence of ``batch`` infos. Only
        ``reward_distance`` depends on the goal: −(‖achieved − desired‖ − distance of desired to
        the reachable set), positions only; the other terms (:data:`GOAL_FREE_REWARD_TERMS`) are
        read from ``info``. Returns a float for one goal, else an array (batch,), equal to the
        env's reward bit for bit for the goal the step ran with.
        """
        size, p = self._target_size, self.position_dim
        achieved = np.asarray(achieved_goal, dtype=float)
        desired = np.asarray(desired_goal, dtype=float)
        single = achieved.ndim == 1
        achieved, desired = achieved.reshape(-1, size), desired.reshape(-1, size)
        infos = [info] if isinstance(info, dict) else list(info)
        if not (len(achieved) == len(desired) == len(infos)):
            raise ValueError(
                f"compute_reward needs one info per goal: got {len(achieved)} achieved, "
                f"{len(desired)} desired goals and {len(infos)} infos"
            )
        rewards = np.empty(len(achieved))
        for k, (a, g, step_info) in enumerate(zip(achieved, desired, infos)):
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
            from drrac_gym.envs.rendering import ArmRenderer

            self._renderer = ArmRenderer(
                self.model, self.data, self.render_mode, self.width, self.height, self.camera
            )
        return self._renderer.render(self._scene_markers())

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def _to_world(self, x: np.ndarray) -> np.ndarray:
        """A base-frame position (p,) as a world point (3,)."""
        world = self._base.copy()
        world[: self.position_dim] += x[: self.position_dim]
        return world

    def _scene_markers(self) -> list:
        """Goal (green), commanded target (yellow) and the end-effector trail; subclasses add
        their workspace boundary."""
        from drrac_gym.envs import rendering as r

        size = self.marker_size
        markers = [r.sphere(self._to_world(self.goal), size, r.GOAL_RGBA),
                   r.sphere(self._to_world(self.target), 0.75 * size, r.TARGET_RGBA)]
        if len(self._trail) > 1:
            markers += r.polyline(np.array(self._trail), 0.2 * size, r.TRAIL_RGBA)
        return markers

    def action_from_target(self, target: Any) -> np.ndarray:
        """The action (float32) that commands the physical ``target`` (base frame, m) in the env's
        action mode. Raises ``ValueError`` if the target cannot be commanded (outside the box)."""
        target = self._check_target("target", target)
        action = self._action_from_valid_target(target)
        if np.any(np.abs(action) > 1.0 + 1e-9):
            raise ValueError(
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
            raise ValueError(f"options must be a dict, got {type(options).__name__}")  # noqa: TRY004 (reset options raise ValueError)
        unknown = sorted(repr(key) for key in options if key not in RESET_OPTIONS)
        if unknown:
            raise ValueError(
                f"unknown reset option(s) {unknown}; allowed: {', '.join(RESET_OPTIONS)}"
            )
        n = self.n_joints
        if "q0" in options and "ee0" in options:
            raise ValueError("reset options q0 and ee0 are exclusive: give one of them")
        q0 = None
        if "q0" in options:
            q0 = check.finite_vector("q0", options["q0"], n)
            limited = self.model.jnt_limited[:n].astype(bool)
            low, high = self.model.jnt_range[:n].T
            outside = limited & ((q0 < low) | (q0 > high))
            if outside.any():
                raise ValueError(
                    f"q0 {q0.tolist()} is outside the joint limits {self.model.jnt_range[:n].tolist()}"
                    f" rad at joint(s) {(np.flatnonzero(outside) + 1).tolist()}"
                )
        elif "ee0" in options:
            ee0 = self._check_target("ee0", options["ee0"])
            try:
                q0 = self._inverse_kinematics(ee0, options.get("branch"))
            except ValueError as err:
                raise ValueError(f"reset option ee0: {err}") from None
        elif "branch" in options:
            raise ValueError("reset option branch only applies together with ee0")
        qd0 = check.finite_vector("qd0", options.get("qd0", np.zeros(n)), n)
        if not qd0 @ qd0 < FAILURE_JOINT_SPEED**2:
            raise ValueError(
                f"qd0 must have a norm below the failure speed {FAILURE_JOINT_SPEED:g} rad/s, got "
                f"{qd0.tolist()}"
            )
        goal = None
        if "goal" in options:
            goal = self._check_target("goal", options["goal"])
            if np.any(np.abs(goal[: self.position_dim]) > GOAL_LIMIT):
                raise ValueError(
                    f"goal position must be within ±{GOAL_LIMIT:g} m per axis, got {goal.tolist()}"
                )
        return q0, qd0, goal

    def _parse_action(self, action: Any) -> tuple[np.ndarray, bool]:
        a = check.finite_vector("action", action, self.action_space.shape[0])
        clipped = bool(np.any(np.abs(a) > 1.0))
        return (np.clip(a, -1.0, 1.0) if clipped else a), clipped

    def _initial_target(self, ee: np.ndarray) -> np.ndarray:
        return ee.copy()

    def _target_from_action(self, action: np.ndarray) -> np.ndarray:
        """The commanded target of a (clipped) action: the position box part."""
        p = self._p_box
        if self.action_mode == "absolute":
            target = self._box_center + self._box_half * action[:p]
        elif self.action_mode == "goal_offset":
            target = self.goal[:p] + self.action_scale * action[:p]
        else:
            target = self.target[:p] + self.action_scale * action[:p]
        return np.clip(target, self.target_low, self.target_high)

    def _command(self, target: np.ndarray) -> tuple[np.ndarray, Any]:
        """One control tick's law output: x (target_dim,) and the LawResult, from the current
        state."""
        d = self.data
        x, jac, xdot, jdq = self._task_state()
        a = task_acceleration(
            self._task_error(x, target), xdot, jdq, self.kp, self.kd, max_speed=self.max_speed,
            speed_rows=slice(0, self.position_dim),
        )
        result = self.law(jac, a, d.qvel[self._driven] if not self._all_driven else d.qvel)
        return x, result

    def _run_ticks(self, target: np.ndarray) -> tuple[dict[str, np.ndarray], bool]:
        m, d, n, T = self.model, self.data, self.n_joints, self.ticks_per_step
        mdim = self.task_dim
        ticks = {
            "time": np.empty(T), "ee": np.empty((T, self.position_dim)), "qpos": np.empty((T, n)),
            "qvel": np.empty((T, n)), "sigma": np.empty((T, mdim)), "sigma_min": np.empty(T),
            "singular_speed": np.empty((T, mdim)), "degenerate_speed": np.empty(T),
            "v_min": np.empty((T, len(self._driven))), "qacc": np.empty((T, n)),
            "rho": np.empty(T), "torque": np.empty((T, n)),
            "joint_limit": np.zeros((T, n), dtype=bool),
        }
        if self._has_quat:
            ticks["ee_quat"] = np.empty((T, 4))
        p = self.position_dim
        limit_type, limit_flags, jnt_dof = self._limit_type, ticks["joint_limit"], m.jnt_dofadr
        mujoco.mj_getState(m, d, self._saved_state, self._state_spec)
        bad0 = d.warning.number[INSTABILITY_WARNINGS].sum()
        qdd, tau = self._qdd, self._tau
        physics = self.torque_hold == "physics"
        failed = False
        k = 0
        for k in range(T):
            try:
                x, result = self._command(target)
            except np.linalg.LinAlgError:
                failed = True
                break
            if self._all_driven:
                qdd[:] = result.qdd
            else:
                qdd[self._driven] = result.qdd
                qdd[self._held] = (
                    self.hold_kp * (self._q_hold[self._held] - d.qpos[self._held])
                    - self.hold_kd * d.qvel[self._held]
                )
            # A tick that would end above the failure speed (exactly so under the ideal computed
            # torque) fails before MuJoCo integrates it and warns about a huge qacc or ctrl.
            qd_end = d.qvel + self.control_period * qdd
            if not qd_end @ qd_end < FAILURE_JOINT_SPEED**2:
                failed = True
                break
            qd_driven = d.qvel if self._all_driven else d.qvel[self._driven]
            speeds = np.abs(result.Vt[:mdim] @ qd_driven)
            ticks["time"][k] = d.time
            ticks["ee"][k] = x[:p]
            if self._has_quat:
                ticks["ee_quat"][k] = x[p:]
            if d.nefc:
                rows = d.efc_type[: d.nefc] == limit_type
                if rows.any():
                    limit_flags[k, jnt_dof[d.efc_id[: d.nefc][rows]]] = True
            ticks["qpos"][k] = d.qpos
            ticks["qvel"][k] = d.qvel
            ticks["sigma"][k] = result.sigma
            ticks["sigma_min"][k] = result.sigma[-1]
            ticks["singular_speed"][k] = speeds
            ticks["degenerate_speed"][k] = speeds[-1]
            ticks["v_min"][k] = result.Vt[mdim - 1]
            ticks["qacc"][k] = qdd
            ticks["rho"][k] = result.rho
            for s in range(self.substeps):
                if physics or s == 0:
                    mujoco.mj_mulM(m, d, tau, qdd)
                    tau += d.qfrc_bias
                    d.ctrl[:] = tau
                    if s == 0:
                        ticks["torque"][k] = tau
                mujoco.mj_step2(m, d)
                mujoco.mj_step1(m, d)
            qv = d.qvel @ d.qvel
            warned = d.warning.number[INSTABILITY_WARNINGS].sum() != bad0
            if not qv < FAILURE_JOINT_SPEED**2 or warned:
                failed = True
                break
        if failed:
            mujoco.mj_setState(m, d, self._saved_state, self._state_spec)
            d.ctrl[:] = 0.0
            mujoco.mj_forward(m, d)
            ticks = {key: value[:k] for key, value in ticks.items()}
        return ticks, failed

    def _observe(
        self, numerical_failure: bool
    ) -> tuple[np.ndarray | dict[str, np.ndarray], dict[str, Any]]:
        d = self.data
        x, jac, _, _ = self._task_state()
        sigma = np.linalg.svd(jac, compute_uv=False)
        p = self.position_dim
        ee = x[:p]
        goal_pos = self.goal[:p]
        extra_obs, extra_info = self._observe_extra(x)
        obs: np.ndarray | dict[str, np.ndarray]
        if self.obs_mode == "flat":
            obs = np.concatenate(
                [np.cos(d.qpos), np.sin(d.qpos), d.qvel, ee, goal_pos, goal_pos - ee, *extra_obs,
                 sigma[-1:]]
            ).astype(np.float32)
        else:
            obs = {
                "observation": np.concatenate(
                    [np.cos(d.qpos), np.sin(d.qpos), d.qvel, sigma[-1:]]
                ).astype(np.float32),
                "achieved_goal": x[: self._target_size].copy(),
                "desired_goal": self.goal.copy(),
            }
        info = {
            "ee": ee.copy(),
            "goal": self.goal.copy(),
            "target": self.target.copy(),
            "sigma": sigma,
            "rho": float(self.damping(float(sigma[-1]))) if self.controller_name != "rac" else 0.0,
            "distance": float(np.linalg.norm(ee - goal_pos)),
            "optimal_distance": float(self.optimal_distance),
            "numerical_failure": bool(numerical_failure),
            "mujoco_warnings": dict(zip(MUJOCO_WARNINGS, (d.warning.number - 1).tolist())),
            **extra_info,
        }
        return obs, info
