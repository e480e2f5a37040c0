"""Resolved-acceleration control of N copies of a MuJoCo arm at once: one batched law per tick.

:class:`BatchArmController` holds N (model, data) pairs of the same arm and a measurement buffer
for them (site Jacobians ``[J_p; J_r; J̇_p; J̇_r]``, site position and orientation, time, q, q̇, active joint limits,
MuJoCo's instability count). Each tick it reads the buffer, forms a* (eq. 6; eqs. 37–38 with
V_max) and solves the law for all arms with one batched SVD
(:meth:`~drrac_gym.control.controller.ResolvedAccelerationController.solve_batch`); the held
joints get their joint-space PD. :meth:`physics` runs the tick's physics steps under the computed
torque τ = M(q) q̈* + f(q, q̇) (eqs. 3–5) and refills the buffer: in the compiled kernel
(:mod:`drrac_gym.control.kernel`, threaded over arms, GIL released) when it is built, else in Python
with the same MuJoCo calls in the same order. Every arm's row has the bits it would get alone:
:class:`~drrac_gym.control.ArmController` is this class with N = 1.

Precondition: each data's position and velocity stages are up to date (``mj_forward`` after
setting qpos/qvel by hand; ``mj_step1`` after ``mj_step2``), and :meth:`gather` has run since the
data last changed outside :meth:`physics`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import NamedTuple

import mujoco
import numpy as np

from drrac_gym import validation as check
from drrac_gym.errors import InvalidArgumentError

from .command import ORIENTATION_FORMS, task_acceleration
from .controller import BatchLawResult, ResolvedAccelerationController
from .damping import ConstantDamping, LinWuDamping, NakamuraDamping, as_damping
from .laws import LAW_NAMES
from .nullspace import NullspacePosture, nullspace_acceleration
from .task_space import PositionSpace, TaskSpace

__all__ = ["TORQUE_HOLDS", "BatchArmController", "BatchOutput", "check_joint_motors",
           "torque_limits"]

#: ``"physics"``: τ recomputed at every physics step (the paper's ideal inner loop);
#: ``"control"``: τ of the tick's first physics step held over Δt (zero-order hold).
TORQUE_HOLDS = ("physics", "control")
_LIMIT = int(mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT)
#: MuJoCo's warnings that report an unstable simulation (bad qpos, qvel, qacc, ctrl).
INSTABILITY_WARNINGS = slice(
    int(mujoco.mjtWarning.mjWARN_BADQPOS), int(mujoco.mjtWarning.mjWARN_BADCTRL) + 1
)


class BatchOutput(NamedTuple):
    """One control tick's command for N arms.

    Attributes:
        x: (N, state_dim) task state before the tick (m; and the quaternion for a pose).
        law: the law's result on the driven joints (:class:`BatchLawResult`, with ``failed``).
        qdd: (N, nv) q̈* over all joints [rad/s²]: the law's on the driven joints, the hold PD's
            on the others.
    """

    x: np.ndarray
    law: BatchLawResult
    qdd: np.ndarray


def index_of(indices: np.ndarray) -> slice | np.ndarray:
    """A slice for a contiguous run of indices (NumPy then returns views, not copies)."""
    if indices.size and np.array_equal(indices, np.arange(indices[0], indices[0] + indices.size)):
        return slice(int(indices[0]), int(indices[0]) + indices.size)
    return indices


def check_joint_motors(model: mujoco.MjModel) -> None:
    """The torque map writes τ (nv,) straight into ``ctrl``: actuator i must be a gear-1 motor on
    the joint of dof i, every joint a hinge or slide. ``InvalidArgumentError`` otherwise."""
    n = model.nv
    ok = (
        model.nu == n and model.njnt == n and np.array_equal(model.jnt_dofadr, np.arange(n))
        and np.all(model.actuator_trntype == int(mujoco.mjtTrn.mjTRN_JOINT))
        and np.array_equal(model.actuator_trnid[:, 0], np.arange(n))
        and np.all(model.actuator_gear[:, 0] == 1.0) and not np.any(model.actuator_gear[:, 1:])
        and np.all(model.actuator_gaintype == int(mujoco.mjtGain.mjGAIN_FIXED))
        and np.all(model.actuator_gainprm[:, 0] == 1.0)
        and np.all(model.actuator_biastype == int(mujoco.mjtBias.mjBIAS_NONE))
        and np.all(model.actuator_dyntype == int(mujoco.mjtDyn.mjDYN_NONE))
        and np.all(model.actuator_ctrlrange[:, 0] == -model.actuator_ctrlrange[:, 1])
    )
    if not ok:
        raise InvalidArgumentError(
            "the arm model needs one gear-1 motor per joint (hinge or slide), in joint order, "
            "with a symmetric ctrlrange if limited"
        )


def torque_limits(model: mujoco.MjModel) -> np.ndarray | None:
    """The motors' torque limits (nv,) [N m] that MuJoCo applies (``ctrlrange``, infinite for an
    unlimited motor), or None when none applies (no limited motor, or ``mjDSBL_CLAMPCTRL``)."""
    clamp = not model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_CLAMPCTRL)
    limited = model.actuator_ctrllimited.astype(bool)
    if not (clamp and limited.any()):
        return None
    return np.where(limited, model.actuator_ctrlrange[:, 1], np.inf)


def available_cores() -> int:
    """The CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class BatchArmController:
    """Resolved-acceleration controller of one site on N copies of an arm.

    The measurement buffer (``jj``, ``xpos``, ``xquat``, ``time``, ``qpos``, ``qvel``, ``limit``,
    ``unstable``) and the hold targets ``q_hold`` are (N, ...) arrays, row i for arm i.

    Args:
        models, datas: N arms (hinge or slide joints, one gear-1 motor each, in joint order; the
            same nq, nv and site). They may share one model.
        site: name of the controlled site (the end-effector).
        task_space: :class:`PositionSpace` (axes) or :class:`PoseSpace` (default: position xyz).
        law: one of ``LAW_NAMES`` (``"drrac"`` default, ``"darac"``, ``"rac"``, ``"wampler_leifer"``
            with C = mean(K_D)·I).
        damping: ρ schedule of σ_min, or a float ρ; default Lin–Wu eq. (28).
        kp, kd: task-space gains K_P [1/s²], K_D [1/s], scalars or per task row.
        max_speed: Khatib's V_max [m/s] on the position rows, or None.
        control_period: Δt [s]; a multiple of ``model.opt.timestep``.
        driven_joints: indices of the joints the law drives (default all); the others are held.
        hold_kp, hold_kd: the held joints' PD gains [1/s², 1/s].
        base_position: world position (3,) [m] of the base frame (axes as the world's), in which
            x and targets are given.
        torque_hold: one of :data:`TORQUE_HOLDS`.
        num_threads: threads of the compiled kernel over the arms (default 1).
        python_physics: run physics and measurement in Python even where the kernel is built
            (the kernel's reference).
        nullspace: a posture task in the null space of the task Jacobian
            (:mod:`~drrac_gym.control.nullspace`, eq. P) added to the law's q̈*, or None (the
            paper's law). With one, the law runs in NumPy (:meth:`native_settings` is None).
    """

    #: The (N, ...) arrays with one row per arm.
    ARM_BUFFERS = ("jj", "xpos", "xquat", "time", "qpos", "qvel", "limit", "unstable", "q_hold",
                   "_torque")

    def __init__(
        self,
        models: Sequence[mujoco.MjModel],
        datas: Sequence[mujoco.MjData],
        site: str,
        *,
        task_space: TaskSpace | None = None,
        law: str = "drrac",
        damping: float | Callable[[float], float] | None = None,
        kp: float | Sequence[float] = 100.0,
        kd: float | Sequence[float] = 20.0,
        max_speed: float | None = None,
        control_period: float = 0.005,
        driven_joints: Sequence[int] | None = None,
        hold_kp: float = 64.0,
        hold_kd: float = 16.0,
        base_position: Sequence[float] = (0.0, 0.0, 0.0),
        torque_hold: str = "physics",
        num_threads: int = 1,
        python_physics: bool = False,
        nullspace: NullspacePosture | None = None,
    ) -> None:
        self.models, self.datas = list(models), list(datas)
        if not self.datas or len(self.models) != len(self.datas):
            raise InvalidArgumentError("a batch needs one model per data, and at least one arm")
        model = self.models[0]
        for m in {id(m): m for m in self.models}.values():
            check_joint_motors(m)
            if (m.nq, m.nv) != (model.nq, model.nv):
                raise InvalidArgumentError("every arm of a batch needs the same nq and nv")
        #: The keyword arguments (as given) that make another controller of the same kind.
        self.settings = {
            "task_space": task_space, "law": law, "damping": damping, "kp": kp, "kd": kd,
            "max_speed": max_speed, "control_period": control_period,
            "driven_joints": driven_joints, "hold_kp": hold_kp, "hold_kd": hold_kd,
            "base_position": base_position, "torque_hold": torque_hold, "nullspace": nullspace,
        }
        self.nullspace = nullspace
        self.task_space = PositionSpace() if task_space is None else task_space
        m = self.task_space.dim
        self.law_name = check.choice("controller", law, LAW_NAMES)
        self.damping = LinWuDamping() if damping is None else as_damping(damping)
        self.kp = check.gains("kp", kp, m)
        self.kd = check.gains("kd", kd, m)
        self.max_speed = None if max_speed is None else check.positive("max_speed", max_speed)
        self.control_period = check.positive("control_period", control_period)
        self.substeps = check.sampling_ratio(
            "control_period", self.control_period, "physics_timestep", float(model.opt.timestep)
        )
        self.torque_hold = check.choice("torque_hold", torque_hold, TORQUE_HOLDS)
        self.hold_kp = check.positive("hold_kp", hold_kp)
        self.hold_kd = check.positive("hold_kd", hold_kd, allow_zero=True)
        self.num_threads = check.positive_int("num_threads", num_threads)
        n = model.nv
        if site not in [model.site(i).name for i in range(model.nsite)]:
            names = ", ".join(repr(model.site(i).name) for i in range(model.nsite))
            raise InvalidArgumentError(f"ee_site must be a site of the model ({names}); got {site!r}")
        self.site = site
        driven = np.arange(n) if driven_joints is None else np.asarray(driven_joints, dtype=np.intp)
        if driven.ndim != 1 or driven.size < 1 or np.unique(driven).size != driven.size or (
            driven.min() < 0 or driven.max() >= n
        ):
            raise InvalidArgumentError(
                f"driven joints must be distinct joint indices in 0..{n - 1}; got {driven.tolist()}"
            )
        if driven.size < m:
            raise InvalidArgumentError(
                f"the task has {m} rows but only {driven.size} joints are driven"
            )
        self.driven = driven
        self.held = np.setdiff1d(np.arange(n), driven)
        self.law = ResolvedAccelerationController(
            self.law_name, self.damping, self.control_period,
            C=float(np.mean(self.kd)) if self.law_name == "wampler_leifer" else None,
        )
        self.base = check.finite_vector("base_position", base_position, 3)
        self._allocate(python_physics)

    def _allocate(self, python_physics: bool) -> None:
        """The measurement buffer, the index maps of task rows and driven joints, and the
        kernel's arguments."""
        from .kernel import RUN, TICK

        model, ts, N = self.models[0], self.task_space, len(self.datas)
        nv, nq = model.nv, model.nq
        self.n_arms = N
        self.q_hold = np.zeros((N, nv))
        self._site = model.site(self.site).id
        self._site_body = int(model.site_bodyid[self._site])
        self._rotation = ts.needs_rotation
        rows = 6 if self._rotation else 3
        self._rows = rows
        self.jj = np.zeros((N, 2 * rows, nv))
        self.xpos, self.xquat = np.zeros((N, 3)), np.zeros((N, 4))
        self.time, self.qpos, self.qvel = np.zeros(N), np.zeros((N, nq)), np.zeros((N, nv))
        self.limit = np.zeros((N, nv), dtype=np.uint8)
        self.unstable = np.zeros(N, dtype=np.int32)
        self._torque = np.zeros((N, nv))
        self._all_driven = self.held.size == 0
        self._driven_ix, self._held_ix = index_of(self.driven), index_of(self.held)
        task_rows = index_of(np.asarray(ts.rows))
        both_slices = isinstance(task_rows, slice) and isinstance(self._driven_ix, slice)
        self._jac_task = self.jj[:, task_rows, self._driven_ix] if both_slices else None
        self._task_rows = task_rows
        self._xdot_rows, self._jdq_rows = task_rows, index_of(np.asarray(ts.rows) + rows)
        self._position_rows = slice(0, ts.position_dim)
        self._kernel = None if python_physics else TICK
        self._run = None if python_physics else RUN
        self._addresses = (np.array([m._address for m in self.models], dtype=np.uint64),
                           np.array([d._address for d in self.datas], dtype=np.uint64))
        self._idle = np.zeros(N, dtype=np.uint8)

    # ------------------------------------------------------------------ measurement
    def gather(self) -> None:
        """Refill the measurement buffer from every arm's data."""
        if self._kernel is not None:
            self._run_kernel(self._idle, self._torque)
            return
        for i in range(self.n_arms):
            self._gather_arm(i)

    def _gather_arm(self, i: int) -> None:
        """Arm i's measurement in Python (the kernel's ``measure``, call for call)."""
        m, d, jj, rows = self.models[i], self.datas[i], self.jj[i], self._rows
        rot = self._rotation
        mujoco.mj_jacSite(m, d, jj[:3], jj[3:6] if rot else None, self._site)
        point = d.site_xpos[self._site]
        mujoco.mj_jacDot(m, d, jj[rows: rows + 3], jj[rows + 3: rows + 6] if rot else None,
                         point, self._site_body)
        self.xpos[i] = point
        if rot:
            mujoco.mju_mat2Quat(self.xquat[i], d.site_xmat[self._site])
        self.time[i] = d.time
        self.qpos[i] = d.qpos
        self.qvel[i] = d.qvel
        limit = self.limit[i]
        limit[:] = 0
        if d.nefc:
            active = d.efc_type[: d.nefc] == _LIMIT
            limit[m.jnt_dofadr[d.efc_id[: d.nefc][active]]] = 1
        self.unstable[i] = sum(d.warning.number[INSTABILITY_WARNINGS].tolist())

    def _run_kernel(self, physics: np.ndarray, qdd: np.ndarray) -> None:
        self._kernel(*self._addresses, physics, qdd, self._torque, self.jj, self.xpos, self.xquat,
                     self.time, self.qpos, self.qvel, self.limit, self.unstable, self.substeps,
                     self.torque_hold == "physics", self._site, self._site_body, self._rotation,
                     self.num_threads)

    # ------------------------------------------------------------------ control
    def native_settings(self, ticks: int, failure_speed: float
                        ) -> tuple[Callable[..., None], np.ndarray, np.ndarray] | None:
        """The compiled step (``RUN`` of :mod:`~drrac_gym.control.kernel`) and its settings
        (``_tick.c``'s ``icfg`` int32 and ``dcfg`` float64) for ``ticks`` control ticks per call,
        or None where the law must run in NumPy: no kernel, ``python_physics``, a damping
        schedule other than :class:`LinWuDamping`, :class:`ConstantDamping` and
        :class:`NakamuraDamping`, more than 16 joints, or a null-space posture task."""
        damping, model = self.damping, self.models[0]
        kinds = {ConstantDamping: (0, ("rho",)), LinWuDamping: (1, ("rho_max", "sigma_0", "k")),
                 NakamuraDamping: (2, ("rho_0", "epsilon"))}
        if (self._run is None or type(damping) not in kinds or model.nv > 16
                or self.nullspace is not None):
            return None
        kind, fields = kinds[type(damping)]
        ts = self.task_space
        form = ORIENTATION_FORMS.index(ts.form) if ts.needs_rotation else -1
        p = ts.position_dim
        axes = list(range(3)) if ts.needs_rotation else list(ts.rows)
        icfg = np.array(
            [LAW_NAMES.index(self.law_name), kind, form, int(self._rotation), ts.dim,
             self.driven.size, p, self.max_speed is not None, self._site, self._site_body,
             self.substeps, self.torque_hold == "physics", ticks,
             *ts.rows, *self.driven, *self.held, *axes], dtype=np.int32)
        params = [float(getattr(damping, f)) for f in fields]
        dcfg = np.array(
            [*params, *[0.0] * (3 - len(params)), self.control_period,
             float(np.mean(self.kd)) if self.law_name == "wampler_leifer" else 0.0,
             0.0 if self.max_speed is None else self.max_speed, self.hold_kp, self.hold_kd,
             *self.base, failure_speed**2, *np.broadcast_to(self.kp, ts.dim),
             *np.broadcast_to(self.kd, ts.dim)], dtype=np.float64)
        return self._run, icfg, dcfg

    def command_batch(self, targets: np.ndarray) -> BatchOutput:
        """One control tick's q̈* of every arm towards ``targets`` (N, state_dim), base frame,
        from the measurement buffer."""
        x = self.task_space.state(self.xpos, self.xquat, self.base)
        qvel, jj = self.qvel, self.jj
        v = np.matmul(jj, qvel[:, :, None])[:, :, 0]
        jac = self._jac_task
        if jac is None:
            jac = jj[:, self._task_rows][:, :, self.driven]
        a = task_acceleration(
            self.task_space.error(x, targets), v[:, self._xdot_rows], v[:, self._jdq_rows],
            self.kp, self.kd, max_speed=self.max_speed, speed_rows=self._position_rows,
        )
        qd = qvel if self._all_driven else qvel[:, self._driven_ix]
        result = self.law.solve_batch(jac, a, qd)
        if self.nullspace is not None:
            ns, d = self.nullspace, self._driven_ix
            result = result._replace(qdd=result.qdd + nullspace_acceleration(
                result.Vt, result.sigma.shape[1], self.qpos[:, d], qd, ns.q_rest[d], ns.kp, ns.kd))
        if self._all_driven:
            return BatchOutput(x, result, result.qdd)
        qdd = np.empty(qvel.shape)
        qdd[:, self._driven_ix] = result.qdd
        held = self._held_ix
        qdd[:, held] = (self.hold_kp * (self.q_hold[:, held] - self.qpos[:, held])
                        - self.hold_kd * qvel[:, held])
        return BatchOutput(x, result, qdd)

    def physics(self, qdd: np.ndarray, arms: np.ndarray) -> np.ndarray:
        """One tick's physics steps of the ``arms`` (N,) bool under the computed torque for
        ``qdd`` (N, nv), then :meth:`gather`. Returns each stepped arm's first-step τ (N, nv)
        [N m] (a buffer the next call overwrites)."""
        if self._kernel is not None:
            self._run_kernel(arms.view(np.uint8), np.ascontiguousarray(qdd))
            return self._torque
        for i in np.flatnonzero(arms).tolist():
            self._torque[i] = self._integrate_arm(i, qdd[i])
            self._gather_arm(i)
        return self._torque

    def _apply_torque(self, i: int, qdd: np.ndarray) -> np.ndarray:
        m, d = self.models[i], self.datas[i]
        mujoco.mj_mulM(m, d, d.ctrl, qdd)
        d.ctrl += d.qfrc_bias
        return d.ctrl

    def _integrate_arm(self, i: int, qdd: np.ndarray) -> np.ndarray:
        """Arm i's control period of physics in Python (``substeps`` × ``mj_step2`` +
        ``mj_step1``), τ recomputed at each step or held; returns the first step's τ."""
        m, d, step1, step2 = self.models[i], self.datas[i], mujoco.mj_step1, mujoco.mj_step2
        torque = self._apply_torque(i, qdd).copy()
        step2(m, d)
        step1(m, d)
        recompute = self.torque_hold == "physics"
        for _ in range(self.substeps - 1):
            if recompute:
                self._apply_torque(i, qdd)
            step2(m, d)
            step1(m, d)
        return torque

    def rho(self, sigma_min: float) -> float:
        """The damping ρ the law applies at ``sigma_min`` (0 for undamped RAC)."""
        return 0.0 if self.law_name == "rac" else float(self.damping(float(sigma_min)))
