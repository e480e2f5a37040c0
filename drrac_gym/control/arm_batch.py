"""Resolved-acceleration control of N copies of a MuJoCo arm at once: one batched law per tick.

:class:`BatchArmController` holds N (model, data) pairs of the same arm and a measurement buffer
for them (site Jacobians ``[J_p; J_r; J̇_p; J̇_r]``, site position and orientation, time, q, q̇, active joint limits,
MuJoCo's instability count). Each tick it reads the buffer, forms a* (eq. 6; eqs. 37–38 with
V_max) and solves the law for all arms with one batched SVD
(:meth:`~drrac_gym.control.controller.ResolvedAccelerationController.solve_batch`); the held
joints get their joint-space PD. :meth:`physics` runs the tick's physics steps under the computed
torque τ = M(q) q̈* + f(q, q̇) (eqs. 3–5) and refills the buffer. This is the Python reference;
:meth:`compiled_spec` hands the same controller to the compiled step of
:mod:`drrac_gym.control.kernel`, which :class:`~drrac_gym.control.tick_loop.TickLoop` runs. Every
arm's row has the bits it would get alone: :class:`~drrac_gym.control.ArmController` is this class
with N = 1.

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

from .command import task_acceleration
from .controller import BatchLawResult, ResolvedAccelerationController
from .damping import LinWuDamping, as_damping
from .laws import LAW_NAMES, LAWS, singular_values
from .nullspace import NullspacePosture, nullspace_acceleration
from .spec import ControllerSpec, pack
from .task_space import PositionSpace, TaskSpace
from .torque import QP_MIN_RHO, TORQUE_MODES, box_qp, qp_problem, scale_factor

__all__ = ["TORQUE_HOLDS", "TORQUE_MODES", "BatchArmController", "BatchOutput",
           "check_joint_motors", "torque_limits"]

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
        torque_mode: how τ is made to fit the motors' limits (``ctrlrange``), one of
            :data:`~drrac_gym.control.torque.TORQUE_MODES`: ``"clip"`` (default, per joint, as
            MuJoCo clamps), ``"scale"`` or ``"qp"`` (:mod:`drrac_gym.control.torque`). Without
            limits in the model all three are the computed torque itself.
        qp_max_iter: the qp's iteration bound (then it falls back to ``"scale"``).
        num_threads: threads of the compiled step over the arms (default 1).
        nullspace: a posture task in the null space of the task Jacobian
            (:mod:`~drrac_gym.control.nullspace`, eq. P) added to the law's q̈*, or None (the
            paper's law). With one, the law runs in NumPy (:meth:`compiled_spec` is None).
    """

    #: The (N, ...) arrays with one row per arm.
    ARM_BUFFERS = ("jj", "xpos", "xquat", "time", "qpos", "qvel", "limit", "unstable", "sigma",
                   "q_hold", "_torque", "torque_scale", "active_joints", "active_set", "fallback",
                   "_qp_A", "_qp_b")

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
        torque_mode: str = "clip",
        qp_max_iter: int = 50,
        num_threads: int = 1,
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
            "base_position": base_position, "torque_hold": torque_hold,
            "torque_mode": torque_mode, "qp_max_iter": qp_max_iter, "nullspace": nullspace,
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
        self.torque_mode = check.choice("torque_mode", torque_mode, TORQUE_MODES)
        self.qp_max_iter = check.positive_int("qp_max_iter", qp_max_iter)
        self.limits = torque_limits(model)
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
        self.spec = ControllerSpec(
            law=self.law_name, damping=self.damping, kp=self.kp, kd=self.kd,
            max_speed=self.max_speed, control_period=self.control_period,
            wampler_leifer_c=float(np.mean(self.kd)) if self.law_name == "wampler_leifer" else 0.0,
            driven=tuple(self.driven.tolist()), held=tuple(self.held.tolist()),
            hold_kp=self.hold_kp, hold_kd=self.hold_kd, torque_hold=self.torque_hold,
            base=tuple(self.base.tolist()), torque_mode=self.torque_mode,
            qp_max_iter=self.qp_max_iter,
        )
        self._allocate()

    def _allocate(self) -> None:
        """The measurement buffer, the index maps of task rows and driven joints, and the arms'
        addresses for the compiled step."""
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
        self.sigma = np.zeros((N, ts.dim))
        self._torque = np.zeros((N, nv))
        #: Per arm, the last tick's torque handling: the scale s, the qp's active joints and
        #: active set (its warm start), whether it fell back (qp -> scale, or h alone too large
        #: -> clip).
        self.torque_scale, self.active_joints = np.ones(N), np.zeros(N, dtype=np.int32)
        self.active_set = np.zeros((N, nv), dtype=np.int8)
        self.fallback = np.zeros(N, dtype=bool)
        self._qp_A = np.zeros((N, ts.dim + nv, nv))
        self._qp_b = np.zeros((N, ts.dim + nv))
        self._qp = (self.limits is not None and self.torque_mode == "qp"
                    and LAWS[self.law_name].damped)
        self._all_driven = self.held.size == 0
        self._driven_ix, self._held_ix = index_of(self.driven), index_of(self.held)
        task_rows = index_of(np.asarray(ts.rows))
        both_slices = isinstance(task_rows, slice) and isinstance(self._driven_ix, slice)
        self._jac_task = self.jj[:, task_rows, self._driven_ix] if both_slices else None
        self._task_rows = task_rows
        self._xdot_rows, self._jdq_rows = task_rows, index_of(np.asarray(ts.rows) + rows)
        self._position_rows = slice(0, ts.position_dim)
        self.addresses = (np.array([m._address for m in self.models], dtype=np.uint64),
                          np.array([d._address for d in self.datas], dtype=np.uint64))

    # ------------------------------------------------------------------ measurement
    def gather(self, arms: np.ndarray | None = None) -> None:
        """Refill the measurement buffer from the data of the ``arms`` (indices; default every
        arm), ``sigma`` included."""
        arms = np.arange(self.n_arms) if arms is None else np.asarray(arms, dtype=np.intp)
        for i in arms.tolist():
            self._gather_arm(i)
        self.sigma[arms] = singular_values(self.task_jacobian(arms))
        self.active_set[arms] = 0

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

    # ------------------------------------------------------------------ control
    def compiled_spec(self, ticks: int, failure_speed: float) -> bytes | None:
        """:attr:`spec` as the compiled step's ``spec_t`` (:func:`~drrac_gym.control.spec.pack`)
        for ``ticks`` control ticks per call and a failure speed [rad/s], or None where only
        Python runs it (a damping schedule of the user's, more than 16 joints, a null-space
        posture task)."""
        if self.nullspace is not None:
            return None
        ts = self.task_space
        return pack(self.spec, nv=self.models[0].nv, task_rows=tuple(ts.rows),
                    axes=(0, 1, 2) if ts.needs_rotation else tuple(ts.rows),
                    form=ts.form if ts.needs_rotation else None, rotation=self._rotation,
                    site=self._site, body=self._site_body, substeps=self.substeps, ticks=ticks,
                    failure_speed=failure_speed, limits=self.limits)

    def task_jacobian(self, rows: slice | np.ndarray) -> np.ndarray:
        """The task Jacobians over the driven joints (N_rows, m, n_driven) of the buffer's
        ``rows``, as last measured (a view where the index maps allow it)."""
        if self._jac_task is not None:
            return self._jac_task[rows]
        return self.jj[rows][:, self._task_rows][:, :, self.driven]

    def command_batch(self, targets: np.ndarray) -> BatchOutput:
        """One control tick's q̈* of every arm towards ``targets`` (N, state_dim), base frame,
        from the measurement buffer."""
        x = self.task_space.state(self.xpos, self.xquat, self.base)
        qvel, jj = self.qvel, self.jj
        v = np.matmul(jj, qvel[:, :, None])[:, :, 0]
        jac = self.task_jacobian(slice(None))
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
            qdd = result.qdd
        else:
            qdd = np.empty(qvel.shape)
            qdd[:, self._driven_ix] = result.qdd
            held = self._held_ix
            qdd[:, held] = (self.hold_kp * (self.q_hold[:, held] - self.qpos[:, held])
                            - self.hold_kd * qvel[:, held])
        if self._qp:
            self._qp_rows(jac, a, qd, result.rho, qdd)
        return BatchOutput(x, result, qdd)

    def _qp_rows(self, jac: np.ndarray, a: np.ndarray, qd: np.ndarray, rho: np.ndarray,
                 qdd: np.ndarray) -> None:
        """The qp's least-squares rows of this tick (:mod:`~drrac_gym.control.torque`):
        A = [J S_d; ρ S_d; S_h], b = [a*; −ρ w; q̈_h*] over all nv joints (S: the driven and
        held columns), ρ at least :data:`~drrac_gym.control.torque.QP_MIN_RHO`."""
        m, nd = jac.shape[1], self.driven.size
        rho = np.maximum(rho, QP_MIN_RHO)
        w = LAWS[self.law_name].rate(qd, self.control_period, self.law.C)
        A, b = self._qp_A, self._qp_b
        A[:] = 0.0
        A[:, :m, self.driven] = jac
        A[:, m + np.arange(nd), self.driven] = rho[:, None]
        A[:, m + nd + np.arange(self.held.size), self.held] = 1.0
        b[:, :m] = a
        b[:, m:m + nd] = 0.0 if w is None else -rho[:, None] * w
        b[:, m + nd:] = qdd[:, self.held]

    def physics(self, qdd: np.ndarray, arms: np.ndarray) -> np.ndarray:
        """One tick's physics steps of the ``arms`` (N,) bool under the computed torque for
        ``qdd`` (N, nv), then :meth:`gather`. Returns each stepped arm's first-step τ (N, nv)
        [N m] (a buffer the next call overwrites)."""
        for i in np.flatnonzero(arms).tolist():
            self._torque[i] = self._integrate_arm(i, qdd[i])
            self._gather_arm(i)
        return self._torque

    def _apply_torque(self, i: int, qdd: np.ndarray) -> np.ndarray:
        """τ into ``data.ctrl``: M(q) q̈* + h, made to fit the limits by :attr:`torque_mode`
        (recording the tick's scale, active joints and fallback on arm i's rows)."""
        m, d = self.models[i], self.datas[i]
        mujoco.mj_mulM(m, d, d.ctrl, qdd)
        if self.limits is None or self.torque_mode == "clip":
            d.ctrl += d.qfrc_bias
            return d.ctrl
        a, h, limit = d.ctrl.copy(), d.qfrc_bias, self.limits
        d.ctrl += h
        s, active, fallback, solved = 1.0, 0, False, False
        if np.any(np.abs(d.ctrl) > limit):
            if self._qp and not np.any(np.abs(h) > limit):
                Minv = np.empty((m.nv, m.nv))
                mujoco.mj_solveM(m, d, Minv, np.eye(m.nv))
                H, g = qp_problem(Minv, h, self._qp_A[i], self._qp_b[i])
                out = box_qp(H, g, -limit, limit, self.active_set[i], self.qp_max_iter)
                solved, fallback = out.converged, not out.converged
                if solved:
                    d.ctrl[:] = out.x
                    self.active_set[i] = out.active
                    active = int(np.count_nonzero(out.active))
            if not solved:
                s, infeasible = scale_factor(a, h, limit)
                fallback |= infeasible
                # (h + s·a lands on a limit up to an ulp: clipped there)
                d.ctrl[:] = np.clip(a + h if infeasible else h + s * a, -limit, limit)
        self.torque_scale[i], self.active_joints[i], self.fallback[i] = s, active, fallback
        return d.ctrl

    def _integrate_arm(self, i: int, qdd: np.ndarray) -> np.ndarray:
        """Arm i's control period of physics in Python (``substeps`` × ``mj_step2`` +
        ``mj_step1``), τ recomputed at each step or held; returns the first step's τ (and keeps
        that step's torque handling in the arm's rows)."""
        m, d, step1, step2 = self.models[i], self.datas[i], mujoco.mj_step1, mujoco.mj_step2
        torque = self._apply_torque(i, qdd).copy()
        first = self.torque_scale[i], self.active_joints[i], self.fallback[i]
        step2(m, d)
        step1(m, d)
        recompute = self.torque_hold == "physics"
        for _ in range(self.substeps - 1):
            if recompute:
                self._apply_torque(i, qdd)
            step2(m, d)
            step1(m, d)
        self.torque_scale[i], self.active_joints[i], self.fallback[i] = first
        return torque

    def rho(self, sigma_min: float) -> float:
        """The damping ρ the law applies at ``sigma_min`` (0 for undamped RAC)."""
        return 0.0 if self.law_name == "rac" else float(self.damping(float(sigma_min)))
