"""The controller's typed spec, and its C mirror that crosses into the compiled step.

:class:`ControllerSpec` is what a controller is, once validated: the law and its damping schedule,
the task gains, Khatib's speed limit, the control period, which joints the law drives and the
held joints' PD, and the torque handling. :class:`~drrac_gym.control.BatchArmController` builds it
from its keyword arguments; :func:`pack` writes it, with the arm's own numbers (site, body, physics
steps per tick, task rows), into the bytes of ``_tick.c``'s ``spec_t``, field by field through
:class:`CSpec`.

The names of the laws, damping schedules and orientation forms, and the struct's layout, are
checked against the kernel's own ``tables()`` when the kernel loads
(:func:`layout_mismatch`): a kernel built from other sources is not used.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from typing import Any

import numpy as np

from .command import ORIENTATION_FORMS
from .damping import ConstantDamping, DampingSchedule, LinWuDamping, NakamuraDamping
from .laws import LAW_NAMES
from .torque import TORQUE_MODES

__all__ = ["DAMPINGS", "MAX_JOINTS", "MAX_ROWS", "CSpec", "ControllerSpec", "layout_mismatch",
           "pack"]

#: The damping schedules the kernel evaluates, in ``_law.h``'s enum order: name -> (class, the
#: parameters in ``spec_t.dparam``'s order).
DAMPINGS: dict[str, tuple[type, tuple[str, ...]]] = {
    "constant": (ConstantDamping, ("rho",)),
    "lin_wu": (LinWuDamping, ("rho_max", "sigma_0", "k")),
    "nakamura": (NakamuraDamping, ("rho_0", "epsilon")),
}
#: The kernel's largest arm (joints) and task (rows): ``LAW_MAXN``, ``LAW_MAXM``.
MAX_JOINTS, MAX_ROWS = 16, 6
_I32, _F64 = ctypes.c_int32, ctypes.c_double


@dataclass(frozen=True)
class ControllerSpec:
    """A validated resolved-acceleration controller (units: s, m, rad).

    Attributes:
        law: one of ``LAW_NAMES``. damping: ρ(σ_min), eq. (28) by default.
        kp, kd: (m,) task gains K_P [1/s²], K_D [1/s] of eq. (6).
        max_speed: Khatib's V_max [m/s] on the position rows (eqs. 37–38), or None.
        control_period: Δt [s]. wampler_leifer_c: Wampler–Leifer's scalar C [1/s] (else 0).
        driven, held: joint indices the law drives / the joint PD holds.
        hold_kp, hold_kd: the held joints' PD gains [1/s², 1/s].
        torque_hold: ``"physics"`` (τ at every physics step) or ``"control"`` (held over Δt).
        base: (3,) world position of the base frame [m].
        torque_mode: ``"clip"``, ``"scale"`` or ``"qp"`` under the motors' limits
            (:mod:`drrac_gym.control.torque`); qp_max_iter: the qp's iteration bound.
    """

    law: str
    damping: DampingSchedule
    kp: np.ndarray
    kd: np.ndarray
    max_speed: float | None
    control_period: float
    wampler_leifer_c: float
    driven: tuple[int, ...]
    held: tuple[int, ...]
    hold_kp: float
    hold_kd: float
    torque_hold: str
    base: tuple[float, float, float]
    torque_mode: str = "clip"
    qp_max_iter: int = 50

    @property
    def compiled_damping(self) -> str | None:
        """The kernel's name of :attr:`damping`, or None for a schedule only Python evaluates."""
        return next((name for name, (cls, _) in DAMPINGS.items()
                     if type(self.damping) is cls), None)


class CSpec(ctypes.Structure):
    """``_tick.c``'s ``spec_t``, field for field (ctypes pads as the C compiler does; the kernel's
    ``tables()`` gives the offsets that :func:`layout_mismatch` compares)."""

    _fields_ = [
        *[(name, _I32) for name in ("law", "damping", "form", "rotation", "m", "nd", "nv", "p",
                                     "speed_limited", "site", "body", "nsub", "recompute",
                                     "ticks", "torque_mode", "limited", "qp_max_iter")],
        ("task_rows", _I32 * MAX_ROWS), ("driven", _I32 * MAX_JOINTS),
        ("held", _I32 * MAX_JOINTS), ("axes", _I32 * 3),
        ("dparam", _F64 * 3),
        *[(name, _F64) for name in ("dt", "c", "max_speed", "hold_kp", "hold_kd")],
        ("base", _F64 * 3), ("fail2", _F64),
        ("kp", _F64 * MAX_ROWS), ("kd", _F64 * MAX_ROWS), ("limit", _F64 * MAX_JOINTS),
    ]


def layout_mismatch(tables: dict[str, Any]) -> str | None:
    """What differs between the kernel's ``tables()`` and this module's names and layout (None
    when nothing does)."""
    ours = {"laws": LAW_NAMES, "dampings": tuple(DAMPINGS), "forms": ORIENTATION_FORMS,
            "torque_modes": TORQUE_MODES}
    for key, names in ours.items():
        if tuple(tables[key]) != names:
            return f"its {key} are {tables[key]}, not {names}"
    layout = tuple((name, getattr(CSpec, name).offset, getattr(CSpec, name).size)
                   for name, _ in CSpec._fields_)
    if tuple(map(tuple, tables["spec"])) != layout or tables["spec_size"] != ctypes.sizeof(CSpec):
        return "its spec_t is laid out otherwise than drrac_gym.control.spec.CSpec"
    if (tables["max_joints"], tables["max_rows"]) != (MAX_JOINTS, MAX_ROWS):
        return f"it takes {tables['max_joints']} joints and {tables['max_rows']} task rows"
    return None


def pack(spec: ControllerSpec, *, nv: int, task_rows: tuple[int, ...], axes: tuple[int, ...],
         form: str | None, rotation: bool, site: int, body: int, substeps: int, ticks: int,
         failure_speed: float, limits: np.ndarray | None) -> bytes | None:
    """The bytes of ``spec_t`` for ``spec`` on an arm of ``nv`` joints whose task reads
    ``task_rows`` of the site's 6-row Jacobian (position rows on ``axes``; orientation ``form``,
    or None for a position task); ``ticks`` control ticks per call, ``failure_speed`` [rad/s],
    the motors' torque ``limits`` (nv,) [N m] or None.
    None where the kernel cannot run it (a damping schedule of the user's, a larger arm)."""
    damping = spec.compiled_damping
    if damping is None or nv > MAX_JOINTS or len(task_rows) > MAX_ROWS:
        return None
    _, fields = DAMPINGS[damping]
    m = len(task_rows)
    c = CSpec(
        law=LAW_NAMES.index(spec.law), damping=tuple(DAMPINGS).index(damping),
        form=-1 if form is None else ORIENTATION_FORMS.index(form), rotation=int(rotation),
        m=m, nd=len(spec.driven), nv=nv, p=len(axes), speed_limited=spec.max_speed is not None,
        site=site, body=body, nsub=substeps, recompute=spec.torque_hold == "physics", ticks=ticks,
        dt=spec.control_period, c=spec.wampler_leifer_c,
        max_speed=0.0 if spec.max_speed is None else spec.max_speed,
        hold_kp=spec.hold_kp, hold_kd=spec.hold_kd, fail2=failure_speed**2,
        torque_mode=TORQUE_MODES.index(spec.torque_mode), limited=limits is not None,
        qp_max_iter=spec.qp_max_iter,
    )
    if limits is not None:
        c.limit[:nv] = np.asarray(limits, dtype=float).tolist()
    c.task_rows[:m] = task_rows
    c.driven[:len(spec.driven)] = spec.driven
    c.held[:len(spec.held)] = spec.held
    c.axes[:len(axes)] = axes
    c.dparam[:len(fields)] = [float(getattr(spec.damping, f)) for f in fields]
    c.base[:] = spec.base
    c.kp[:m] = np.broadcast_to(spec.kp, m).tolist()
    c.kd[:m] = np.broadcast_to(spec.kd, m).tolist()
    return bytes(c)
