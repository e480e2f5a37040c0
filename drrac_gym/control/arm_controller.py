"""The controller unit: resolved-acceleration control of a MuJoCo arm's site, outside any env.

One control tick (every Δt) measures the state, forms a* (eq. 6; eqs. 37–38 with Khatib's speed
limit V_max) towards the target, and its law (RAC, DARAC eq. 12, DRRAC eqs. 24–26,
Wampler–Leifer eq. 14) maps a* to q̈* on the driven joints; joints not driven are held at their
hold angles by a joint-space computed-torque PD. The torque map is the computed torque
τ = M(q) q̈* + f(q, q̇) (eqs. 3–5), written into ``data.ctrl`` (one gear-1 motor per joint);
MuJoCo saturates it at the motors' ``ctrlrange`` where the model declares one
(:func:`torque_limits`).

:class:`ArmController` is the batch controller of :mod:`drrac_gym.control.arm_batch` with one
arm, so an arm controlled alone and the same arm in a batch get the same bits. It measures the
data at every :meth:`~ArmController.command`, so it runs in any loop of the user's.

Precondition of every call: MuJoCo's position and velocity stages are up to date for the current
state (``mj_forward`` after setting qpos/qvel by hand; ``mj_step1`` after ``mj_step2``). :meth:`tick`
keeps it: it integrates with ``mj_step2`` / ``mj_step1``.

The law lives in :mod:`drrac_gym.control.laws` (pure NumPy); this unit adds MuJoCo's Jacobians
(``mj_jacSite``, ``mj_jacDot``) and mass matrix (``mj_mulM``).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import mujoco
import numpy as np

from drrac_gym import validation as check

from .arm_batch import TORQUE_HOLDS, BatchArmController, check_joint_motors, torque_limits
from .laws import LawResult

__all__ = ["TORQUE_HOLDS", "ArmController", "ControlOutput", "check_joint_motors", "torque_limits"]


class ControlOutput(NamedTuple):
    """One control tick's command.

    Attributes:
        x: task state (state_dim,) before the tick (m; and the quaternion for a pose).
        law: the law's result on the driven joints (q̈*, σ descending, Vᵀ, ρ).
        qdd: q̈* over all joints (nv,) [rad/s²]: the law's on the driven joints, the hold PD's on
            the others.
    """

    x: np.ndarray
    law: LawResult
    qdd: np.ndarray


class ArmController(BatchArmController):
    """Resolved-acceleration controller of one site of a MuJoCo arm.

    ``ArmController(model, data, site, **kwargs)``: the keyword arguments of
    :class:`~drrac_gym.control.arm_batch.BatchArmController` (task_space, law, damping, kp, kd,
    max_speed, control_period, driven_joints, hold_kp, hold_kd, base_position, torque_hold).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, site: str,
                 **kwargs: Any) -> None:
        super().__init__([model], [data], site, **kwargs)
        self.model, self.data = model, data

    @classmethod
    def row_of(cls, batch: BatchArmController, i: int) -> ArmController:
        """Arm ``i`` of ``batch`` as a controller of its own whose buffers (measurement, hold
        targets) are that arm's rows of the batch's: what one measures the other reads."""
        one = object.__new__(cls)
        one.__dict__.update(batch.__dict__)
        rows = slice(i, i + 1)
        for name in BatchArmController.ARM_BUFFERS:
            setattr(one, name, getattr(batch, name)[rows])
        one.models, one.datas = batch.models[rows], batch.datas[rows]
        one.model, one.data = batch.models[i], batch.datas[i]
        one.n_arms, one.num_threads = 1, 1
        one.addresses = tuple(a[rows] for a in batch.addresses)
        one._jac_task = None if batch._jac_task is None else batch._jac_task[rows]
        return one

    def hold(self, q: np.ndarray) -> None:
        """Set the held joints' targets (all nv entries are stored; the driven ones unused)."""
        self.q_hold[0] = q

    def measure(self, gather: bool = True
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """x (state_dim,), the task Jacobian over the driven joints (m, n_driven), ẋ = J q̇ (m,)
        and J̇q̇ (m,), from the up-to-date data (``gather=False``: from the measurement buffer,
        which :meth:`physics` leaves current). The Jacobian is a view of a buffer that the next
        call overwrites."""
        if gather:
            self._gather_arm(0)
        x = self.task_space.state(self.xpos, self.xquat, self.base)[0]
        v = self.jj[0] @ self.qvel[0]
        jac = self._jac_task[0] if self._jac_task is not None else (
            self.jj[0, self._task_rows][:, self.driven])
        return x, jac, v[self._xdot_rows], v[self._jdq_rows]

    def command(self, target: np.ndarray) -> ControlOutput:
        """One control tick's q̈* towards ``target`` (state_dim,), base frame. Raises
        ``ValueError`` naming ``target`` when it is not state_dim finite numbers, and
        ``np.linalg.LinAlgError`` when the Jacobian is not finite or its SVD fails."""
        target = check.finite_vector("target", target, self.task_space.state_dim)
        self._gather_arm(0)
        out = self.command_batch(target[None])
        law = out.law
        if law.failed[0]:
            raise np.linalg.LinAlgError("SVD did not converge")
        return ControlOutput(out.x[0], LawResult(law.qdd[0], law.sigma[0], law.Vt[0],
                                                 float(law.rho[0])), out.qdd[0])

    def apply_torque(self, qdd: np.ndarray) -> np.ndarray:
        """Write the computed torque τ = M(q) q̈* + qfrc_bias (eqs. 3–5) for ``qdd`` (nv,) into
        ``data.ctrl`` and return that array [N m]."""
        return self._apply_torque(0, qdd)

    def integrate(self, qdd: np.ndarray) -> np.ndarray:
        """One control period of physics (``substeps`` steps of ``mj_step2`` + ``mj_step1``) under
        the computed torque for ``qdd`` (nv,): recomputed at every step (``torque_hold="physics"``)
        or held from the first. Returns the first step's τ (nv,) [N m]."""
        return self._integrate_arm(0, qdd)

    def tick(self, target: np.ndarray) -> ControlOutput:
        """:meth:`command` then :meth:`integrate`: one control period towards ``target``."""
        out = self.command(target)
        self.integrate(out.qdd)
        return out
