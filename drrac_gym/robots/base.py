"""What an env needs to know about an arm: the :class:`Robot` description.

A robot is a frozen description: its MuJoCo model, its end-effector sites, the base frame in
which positions are given, its control defaults, its reachable set, how starts and goal
positions are sampled, and its inverse kinematics (for the ``ee0`` reset option). The two-link
arm and the PUMA 560 implement it with analytic kinematics
(:mod:`~drrac_gym.robots.two_link`, :mod:`~drrac_gym.robots.puma560`); any MJCF arm of hinge
joints gets one from :class:`~drrac_gym.robots.mjcf.MJCFRobot`, with MuJoCo's kinematics and a
sampled reachable set.

Adding a robot: one file with a ``Robot`` subclass (and its MJCF in ``envs/assets``), plus an env
class that pairs it with a task (see ``envs/two_link.py``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import mujoco
import numpy as np

from drrac_gym.robots.workspace import Workspace

__all__ = ["ASSETS", "ControlDefaults", "Outline", "Robot"]

#: The folder of the arms' MJCF models.
ASSETS = Path(__file__).resolve().parent.parent / "envs" / "assets"


class Outline(NamedTuple):
    """The reachable set's boundary as drawn when rendering (base frame, m): horizontal circles
    of these radii about the base, and an upright cylinder (radius, half height) or None."""

    circles: tuple[float, ...] = ()
    cylinder: tuple[float, float] | None = None


class ControlDefaults(NamedTuple):
    """An arm's default controller and timing: K_P [1/s²], K_D [1/s], Δt [s], MuJoCo timestep [s],
    control ticks per env step, Khatib's speed limit V_max [m/s] (None: none), and the torque
    handling under the motors' limits (:mod:`drrac_gym.control.torque`)."""

    kp: float
    kd: float
    control_period: float
    physics_timestep: float
    ticks_per_step: int
    max_speed: float | None = None
    torque_mode: str = "clip"


#: The torque handling of the v1 envs (``torque_mode``): the law's cost over the torque box
#: (docs/actuator-limits.md has the measurements that chose it over "scale").
V1_TORQUE_MODE = "qp"

NO_OUTLINE = Outline()


def sample_start_within(rng: np.random.Generator, qlim: np.ndarray, margin: float,
                        sigma: Callable[[np.ndarray], float], min_sigma: float) -> np.ndarray:
    """Joint angles uniform ``margin`` [rad] inside the ranges ``qlim`` (n, 2) [rad], drawn again
    until ``sigma(q)`` (the task Jacobian's σ_min) is at least ``min_sigma``: a start off the
    singularities."""
    lo, hi = qlim[:, 0] + margin, qlim[:, 1] - margin
    while True:
        q = rng.uniform(lo, hi)
        if sigma(q) >= min_sigma:
            return q


@dataclass(frozen=True)
class Robot(ABC):
    """An arm for the envs. Positions (m) are in the base frame: world axes, origin at
    ``base_position``. Joint angles in rad, the model's hinge joints in dof order."""

    name: str
    defaults: ControlDefaults
    base_position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: Default render camera (a camera of the model), or None for MuJoCo's free camera.
    camera: str | None = None
    #: Radius (m) of the goal marker when rendering.
    marker_size: float = 0.035
    outline: Outline = NO_OUTLINE
    #: Whether the motors' torque limits (MJCF ``ctrlrange``) apply: False is the paper's ideal
    #: computed torque (v0: MuJoCo's clamp disabled, ``mjDSBL_CLAMPCTRL``), True the v1 envs.
    actuator_limits: bool = False

    @abstractmethod
    def load_model(self) -> mujoco.MjModel:
        """A new compiled model of the arm (one gear-1 motor per joint, in joint order)."""

    def build_model(self) -> mujoco.MjModel:
        """:meth:`load_model`, with MuJoCo's clamp of ``ctrl`` to ``ctrlrange`` disabled unless
        :attr:`actuator_limits`."""
        model = self.load_model()
        if not self.actuator_limits:
            model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CLAMPCTRL)
        return model

    @property
    @abstractmethod
    def workspace(self) -> Workspace:
        """The reachable set of the end-effector position (base frame)."""

    @abstractmethod
    def target_box(self, position_dim: int) -> tuple[np.ndarray, np.ndarray]:
        """Low and high corners (position_dim,) of the ``"absolute"`` action's target box [m]:
        the reachable set and well beyond."""

    @abstractmethod
    def sample_start(self, rng: np.random.Generator, pose: bool) -> np.ndarray:
        """A start configuration q (nv,) away from singularities (of the pose task's Jacobian
        when ``pose``, else of the position task's) and from joint limits."""

    @abstractmethod
    def sample_goal_position(
        self, rng: np.random.Generator, unreachable_fraction: float, box: tuple[np.ndarray, np.ndarray],
        q0: np.ndarray,
    ) -> np.ndarray:
        """A goal position for an episode starting at q0 (nv,): out of reach (within ``box``) with
        probability ``unreachable_fraction``, else reachable."""

    def accepts_orientation(self, q0: np.ndarray, position: np.ndarray, quat: np.ndarray) -> bool:
        """Whether a pose goal's orientation ``quat`` (with the position goal ``position``) suits
        an episode from q0; every orientation here (robots with joint-limit-aware goals refine
        it)."""
        return True

    @abstractmethod
    def inverse_kinematics(
        self, position: np.ndarray, rotation: np.ndarray | None, branch: Any
    ) -> np.ndarray:
        """Joint angles (nv,) that put the end-effector at ``position`` (base frame) and, when
        given, the rotation matrix (3, 3); ``branch`` picks among the solutions (robot-specific,
        None for the default). Raises ``ValueError`` if there is none."""
