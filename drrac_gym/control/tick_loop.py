"""The tick loop: an env step's control ticks for N arms, numerical-failure detection and rollback.

Each tick the :class:`~drrac_gym.control.BatchArmController` commands q̈* for every arm from its
measurement buffer (one batched law); the loop checks, per arm, that the tick would not end above
:data:`FAILURE_JOINT_SPEED` (exactly so under the ideal computed torque), records the state, and
integrates the tick's physics steps of the arms still running. It runs one of the law's two
implementations: the compiled step of :mod:`drrac_gym.control.kernel` (law, physics and
measurement in C, one call per env step) where it is built and can run the controller's spec,
else the NumPy reference law with Python physics (the same MuJoCo calls in the same order). A
failed arm (SVD failure, speed, or one of MuJoCo's instability warnings) stops there and is
restored to the state saved at the step's start; the other arms go on.

A single env is a batch of one: an arm gets the same bits alone or among others.

Invariant: whenever control code runs, ``mj_step1`` (positions, velocities, mass matrix, bias
forces) is up to date for the current state, and ``mj_step2`` integrates.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from . import kernel
from .arm_batch import BatchArmController, torque_limits
from .command import row_dot
from .laws import singular_values

__all__ = ["FAILURE_JOINT_SPEED", "TickLoop", "TickRecords"]

#: Joint speed (rad/s) beyond which the simulation counts as numerically failed.
FAILURE_JOINT_SPEED = 1.0e3
_FAILURE_SPEED2 = FAILURE_JOINT_SPEED**2


class TickRecords(NamedTuple):
    """The state measured at each of a step's control ticks; ``ticks_per_step`` rows each (after
    a failure at tick k, rows k… are zeros and ``valid`` is False there).

    Shapes below are one arm's: T ticks, n joints, m task rows, d driven joints, p position
    components. :meth:`TickLoop.run` returns them with a leading axis of N arms; :meth:`arm`
    picks one.
    """

    time: np.ndarray              # (T,) s
    ee: np.ndarray                # (T, p) m, base frame
    ee_quat: np.ndarray | None    # (T, 4) flange quaternion (pose tasks), else None
    qpos: np.ndarray              # (T, nq) rad
    qvel: np.ndarray              # (T, n) rad/s
    sigma: np.ndarray             # (T, m) singular values of the task Jacobian, descending
    singular_speed: np.ndarray    # (T, m) |v_iᵀ q̇| over the driven joints, rad/s
    v_min: np.ndarray             # (T, d) right-singular vector of σ_min
    qacc: np.ndarray              # (T, n) q̈*, rad/s²
    rho: np.ndarray               # (T,) damping ρ
    torque: np.ndarray            # (T, n) τ applied at the tick's first physics step, N m
    saturated: np.ndarray | None  # (T, n) bool: the joint's applied τ at its motor's limit
                                  # (None without actuator limits)
    joint_limit: np.ndarray       # (T, n) bool: a joint-limit constraint active
    valid: np.ndarray             # (T,) bool
    torque_scale: np.ndarray | None = None     # (T,) s of torque_mode "scale" (else None)
    active_joints: np.ndarray | None = None    # (T,) int: joints the qp holds at a limit ("qp")
    torque_fallback: np.ndarray | None = None  # (T,) bool: the qp fell back to "scale", or the
                                               # bias alone exceeded a limit and τ was clipped

    def arm(self, i: int) -> TickRecords:
        """Arm i's records (views) of a batch's."""
        return TickRecords(*(None if field is None else field[i] for field in self))

    def rows(self, arms: np.ndarray) -> TickRecords:
        """The records of the ``arms`` (indices) of a batch's."""
        return TickRecords(*(None if field is None else field[arms] for field in self))

    def as_info(self) -> dict[str, np.ndarray]:
        """``info["ticks"]``: the fields that are not None, and ``sigma_min`` and
        ``degenerate_speed`` (the last columns of ``sigma`` and ``singular_speed``)."""
        info = {name: value for name, value in zip(self._fields, self) if value is not None}
        if self.sigma is not None:
            info["sigma_min"] = self.sigma[..., -1]
        if self.singular_speed is not None:
            info["degenerate_speed"] = self.singular_speed[..., -1]
        return info


class TickLoop:
    """Runs ``ticks_per_step`` control ticks of ``controller``'s N arms: in one compiled call,
    law included, where the kernel is built, ``compiled`` is True and
    :meth:`BatchArmController.compiled_spec` allows it; else with the NumPy reference law and
    Python physics."""

    def __init__(self, controller: BatchArmController, ticks_per_step: int,
                 compiled: bool = True) -> None:
        self.controller = controller
        self.ticks_per_step = ticks_per_step
        for m in {id(m): m for m in controller.models}.values():
            # On an unstable state MuJoCo would reset the data to the model's qpos0 and go on;
            # the loop detects the warning and restores the step's start instead.
            m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        model = controller.models[0]
        self._state_spec = int(mujoco.mjtState.mjSTATE_INTEGRATION)
        self._saved = np.empty((controller.n_arms, mujoco.mj_stateSize(model, self._state_spec)))
        self.torque_limits = torque_limits(model)
        mode = controller.torque_mode if self.torque_limits is not None else "clip"
        #: The torque-handling records this loop keeps (TickRecords fields), by torque_mode.
        self._torque_fields = {"clip": (), "scale": ("torque_scale", "torque_fallback"),
                               "qp": ("active_joints", "torque_fallback")}[mode]
        self._spec = (controller.compiled_spec(ticks_per_step, FAILURE_JOINT_SPEED)
                      if compiled and kernel.RUN is not None else None)

    @property
    def compiled(self) -> bool:
        """Whether a step's ticks run in one compiled call, law included."""
        return self._spec is not None

    def run(self, targets: np.ndarray, arms: np.ndarray | None = None
            ) -> tuple[TickRecords, np.ndarray]:
        """The step's ticks of the ``arms`` (N,) bool (default all) towards ``targets``
        (N, state_dim), leaving the controller's measurement (``sigma`` included) at the state each
        arm ends in; returns the records (N, T, ...) and which arms failed (N,) bool (those are
        back at the step's start, with ``ctrl`` zero; arms not run have invalid rows)."""
        ctl, T = self.controller, self.ticks_per_step
        N, nq, nv = ctl.n_arms, ctl.qpos.shape[1], ctl.qvel.shape[1]
        ts = ctl.task_space
        mdim, nd = ts.dim, ctl.driven.size
        running = np.ones(N, dtype=bool) if arms is None else np.array(arms, dtype=bool)
        for i in range(N) if arms is None else np.flatnonzero(running).tolist():
            mujoco.mj_getState(ctl.models[i], ctl.datas[i], self._saved[i], self._state_spec)
        time, x = np.zeros((N, T)), np.zeros((N, T, ts.state_dim))
        qpos, qvel, qacc = np.zeros((N, T, nq)), np.zeros((N, T, nv)), np.zeros((N, T, nv))
        sigma, vt, rho = np.zeros((N, T, mdim)), np.zeros((N, T, nd, nd)), np.zeros((N, T))
        torque, limit = np.zeros((N, T, nv)), np.zeros((N, T, nv), dtype=bool)
        valid = np.zeros((N, T), dtype=bool)
        handling = (np.ones((N, T)), np.zeros((N, T), dtype=np.int32),
                    np.zeros((N, T), dtype=bool))
        failed = np.zeros(N, dtype=bool)
        if self._spec is not None:
            kernel.RUN(self._spec, *ctl.addresses, running,
                       np.ascontiguousarray(targets, dtype=float),
                       ctl.q_hold, ctl.jj, ctl.xpos, ctl.xquat, ctl.time, ctl.qpos, ctl.qvel,
                       ctl.limit, ctl.unstable, ctl.sigma, ctl.active_set, time, x, qpos, qvel,
                       sigma, vt, qacc, rho, torque, limit, valid, *handling, failed,
                       ctl.num_threads)
        else:
            self._python_ticks(running, targets, failed, time, x, qpos, qvel, sigma, vt, qacc,
                               rho, torque, limit, valid, handling)
            done = np.flatnonzero(running & ~failed)
            if done.size:
                ctl.sigma[done] = singular_values(ctl.task_jacobian(done))
        if failed.any():
            restored = np.flatnonzero(failed)
            for i in restored.tolist():
                m, d = ctl.models[i], ctl.datas[i]
                mujoco.mj_setState(m, d, self._saved[i], self._state_spec)
                d.ctrl[:] = 0.0
                mujoco.mj_forward(m, d)
            ctl.gather(restored)
        return self._records(valid, time, x, qpos, qvel, sigma, vt, qacc, rho, torque, limit,
                             handling), failed

    def _python_ticks(self, running, targets, failed, time, x, qpos, qvel, sigma, vt, qacc, rho,
                      torque, limit, valid, handling) -> None:
        """The ticks with the NumPy law and Python physics (the compiled ``run``'s reference),
        into the records."""
        ctl, dt = self.controller, self.controller.control_period
        for i in range(ctl.n_arms):  # the measurement only: σ is taken at the step's end, and
            ctl._gather_arm(i)       # the qp's warm start carries over, as in the compiled step
        bad0 = ctl.unstable.copy()
        for k in range(self.ticks_per_step):
            out = ctl.command_batch(targets)
            law = out.law
            step = ctl.qvel + dt * out.qdd
            ok = row_dot(step, step) < _FAILURE_SPEED2
            if law.failed.any():
                ok &= ~law.failed
            if not ok.all():
                failed |= running & ~ok
                running &= ok
                if not running.any():
                    break
            time[:, k], x[:, k], qpos[:, k], qvel[:, k] = ctl.time, out.x, ctl.qpos, ctl.qvel
            sigma[:, k], vt[:, k], rho[:, k] = law.sigma, law.Vt, law.rho
            qacc[:, k], limit[:, k] = out.qdd, ctl.limit
            torque[:, k] = ctl.physics(out.qdd, running)
            for array, now in zip(handling, (ctl.torque_scale, ctl.active_joints, ctl.fallback)):
                array[:, k] = now
            ok = (row_dot(ctl.qvel, ctl.qvel) < _FAILURE_SPEED2) & (ctl.unstable == bad0)
            if not ok.all():
                failed |= running & ~ok
                running &= ok
            valid[:, k] = running

    def _records(self, valid, time, x, qpos, qvel, sigma, vt, qacc, rho, torque, limit, handling
                 ) -> TickRecords:
        """The records with invalid rows zeroed, the singular speeds, the saturation and the
        torque handling of the loop's mode."""
        ctl = self.controller
        ts = ctl.task_space
        p, mdim = ts.position_dim, ts.dim
        if not valid.all():
            invalid = ~valid
            for array in (time, x, qpos, qvel, sigma, vt, qacc, rho, torque, limit, *handling):
                array[invalid] = 0
        driven = ctl._driven_ix
        speeds = np.abs(np.matmul(vt[..., :mdim, :], qvel[..., driven, None])[..., 0])
        saturated = None
        if self.torque_limits is not None:
            if not self._torque_fields:  # "clip": MuJoCo applies ctrl clamped to ctrlrange
                torque = np.clip(torque, -self.torque_limits, self.torque_limits)
            saturated = np.abs(torque) >= self.torque_limits * (1.0 - 1e-12)
        kept = dict(zip(("torque_scale", "active_joints", "torque_fallback"), handling))
        return TickRecords(
            time=time, ee=x[..., :p], ee_quat=x[..., p:] if ts.state_dim > p else None,
            qpos=qpos, qvel=qvel, sigma=sigma, singular_speed=speeds, v_min=vt[..., mdim - 1, :],
            qacc=qacc, rho=rho, torque=torque, saturated=saturated, joint_limit=limit,
            valid=valid, **{name: kept[name] for name in self._torque_fields},
        )
