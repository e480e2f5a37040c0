"""``drrac_gym/PandaPosition-v1`` and ``drrac_gym/PandaPose-v1``: the Franka Emika Panda, a
7-DoF redundant arm, under a resolved-acceleration controller (v1 physics).

Positions are in Franka's frame 0 (the base, MuJoCo's world frame here); the end-effector is the
flange, or ``ee_offset`` m past it along its z axis. The arm:
:class:`~drrac_gym.robots.panda.robot.PandaRobot`; the optional posture task:
:mod:`drrac_gym.control.nullspace`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from gymnasium.utils import EzPickle

from drrac_gym.control import PoseSpace, PositionSpace
from drrac_gym.control.nullspace import posture
from drrac_gym.envs.arm_env import ArmEnv, SettledPoseV1, SettledSuccessV1
from drrac_gym.envs.docstrings import POSE_V1_ARGUMENTS, document
from drrac_gym.robots.panda import PandaRobot
from drrac_gym.robots.panda.params import QREADY
from drrac_gym.tasks import PoseTask, PositionTask

__all__ = ["PandaPoseV1Env", "PandaPositionV1Env"]

ROBOT = PandaRobot()


def _robot_and_posture(ee_offset: float, nullspace_kp: float, nullspace_kd: float,
                       q_rest: Sequence[float] | None):
    robot = replace(ROBOT, ee_offset=ee_offset)
    return robot, posture(nullspace_kp, nullspace_kd, QREADY if q_rest is None else q_rest, 7)


class PandaPositionV1Env(SettledSuccessV1, ArmEnv, EzPickle):
    """Franka Emika Panda whose end-effector position is driven to a Cartesian target by a
    resolved-acceleration controller (DRRAC by default) on all seven joints: a 3-row task on 7
    joints, so four redundant degrees of freedom (self-motion that the end-effector does not see).

    Model (``assets/panda.xml``): Franka's modified-DH kinematics, joint ranges and motor torque
    limits (87 N m joints 1–4, 12 N m joints 5–7, applied by MuJoCo), the identified inertias of
    Gaz et al. (IEEE RA-L 2019), gravity on (cancelled by the computed torque), no friction,
    contacts off. Coordinates: Franka's frame 0 at the base, z up along joint 1; at q = 0 the
    flange is at (0.088, 0, 0.926) m pointing down. Reachable set: FK of the joint box, sampled
    (100 000 configurations) and refined by bounded least squares
    (:class:`~drrac_gym.robots.panda.reach.PandaWorkspace`), which ``optimal_distance``, the
    goals and the scripted baselines use; the shoulder (frame 1, 0.333 m up) is its centre, the
    reach about 0.855 m from it.

    Redundancy: neither law moves the arm in the null space of the task Jacobian by itself. DARAC
    (eq. 12) commands no null-space acceleration, so a null-space joint velocity (``qd0``, or one
    left by the task motion) is never damped: the arm keeps moving in its self-motion manifold.
    DRRAC's rate term (eq. 26) commands −q̇_N/Δt there and removes it in one control period.
    ``self_motion`` (:mod:`drrac_gym.metrics`) measures it. The optional posture task adds
    N (K_n (q_rest − q) − D_n q̇) to q̈*, N the null-space projector (``nullspace_kp``,
    ``nullspace_kd``, ``q_rest``; off by default: the paper's law; with it the law runs in
    NumPy, not in the compiled kernel).

    ## Action Space
    ``Box(-1, 1, (3,), float32)``. ``action_mode="absolute"`` (default): the target is the
    shoulder (0, 0, 0.333) m + 1.105 · action m, a cube reaching 0.25 m past the reach (see
    ``env.unwrapped.target_low``, ``target_high``); ``"goal_offset"``: target = goal +
    ``action_scale`` · action (default 0.3 m); ``"projected_offset"``: target = the
    goal's nearest reachable point 3 mm inside + ``action_scale`` · action (default 0.01 m: the
    zero action is the ``projected`` baseline); ``"delta"``: target = previous target +
    ``action_scale`` · action (default 0.05 m per step). Targets are clipped to the cube; actions
    outside [-1, 1] are clipped (``info["action_clipped"]``).

    | Num | Action | Unit |
    |-----|--------|------|
    | 0–2 | target x, y, z (scaled) | m / 1.105 about the shoulder |

    ## Observation Space
    ``Box(-inf, inf, (31,), float32)``, frame 0:

    | Num | Observation | Unit |
    |-----|-------------|------|
    | 0–6 | cos q1 … cos q7 | – |
    | 7–13 | sin q1 … sin q7 | – |
    | 14–20 | q̇1 … q̇7 | rad/s |
    | 21–23 | end-effector x, y, z | m |
    | 24–26 | goal x, y, z | m |
    | 27–29 | goal − end-effector | m |
    | 30 | σ_min of the 3 × 7 position Jacobian | m/rad |

    ``obs_mode="dict"``: ``Dict(observation=Box((22,), float32): cos q, sin q, q̇, σ_min;
    achieved_goal=Box((3,), float64); desired_goal=Box((3,), float64))`` with
    ``env.unwrapped.compute_reward(achieved_goal, desired_goal, info)``.

    ## Rewards
    As the PUMA envs: ``reward = reward_distance + reward_degenerate_speed + reward_target_jump +
    reward_failure`` with ``reward_distance = −(‖x − goal‖ − optimal_distance)``; each term is in
    ``info``, and so are ``joint_limit_contacts`` and, per tick, ``info["ticks"]["joint_limit"]``
    and ``info["ticks"]["saturated"]`` (the joints whose computed torque exceeded the motor's
    limit; ``info["ticks"]["torque"]`` is the applied, clipped torque).

    ## Starting State
    q uniform within the joint ranges shrunk by 10° with σ_min of the task Jacobian ≥ 0.05,
    q̇ = 0. The goal is unreachable with probability ``unreachable_fraction`` (uniform in the
    cube outside the reachable set), otherwise FK of a configuration uniform within the ranges
    shrunk by 5°; either way it is on the start's branch: the straight way to it (an unreachable
    goal: to its nearest point 2 cm inside) is tracked from the start by pseudo-inverse IK 5°
    inside the ranges and off singularities (:func:`~drrac_gym.robots.panda.reach.follow`).
    Reset options ``q0``, ``qd0`` (7 numbers; a null-space ``qd0`` shows self-motion), ``goal``
    (3) and ``ee0`` (3; Newton IK from ``branch``, 7 joint angles, default Franka's ready pose
    (0, −π/4, 0, −3π/4, 0, π/2, π/4), within the ranges).

    ## Episode End
    Truncation after 100 steps (4.5 s at the defaults) by the registered ``TimeLimit``;
    termination on a numerical failure (``info["numerical_failure"]``; ``terminate_on_failure=False``
    truncates instead).

    {arguments}

    {version_history}
    """

    def __init__(self, *, ee_offset: float = 0.0, nullspace_kp: float = 0.0,
                 nullspace_kd: float = 0.0, q_rest: Sequence[float] | None = None,
                 action_mode: str = "absolute", action_scale: float | None = None,
                 **kwargs: Any) -> None:
        EzPickle.__init__(self, ee_offset=ee_offset, nullspace_kp=nullspace_kp,
                          nullspace_kd=nullspace_kd, q_rest=q_rest, action_mode=action_mode,
                          action_scale=action_scale, **kwargs)
        robot, task_posture = _robot_and_posture(ee_offset, nullspace_kp, nullspace_kd, q_rest)
        task = PositionTask(PositionSpace("xyz"), robot.target_box(3), action_mode, action_scale)
        super().__init__(robot, task, "ee", None, task_posture, **kwargs)


class PandaPoseV1Env(SettledPoseV1, ArmEnv, EzPickle):
    """Franka Emika Panda whose end-effector pose (position and orientation) is driven to a
    Cartesian target by a resolved-acceleration controller (DRRAC by default) on all seven
    joints: a 6-row task on 7 joints, one redundant degree of freedom (the elbow's swivel).

    Model, frames, reachable set, redundancy and posture task as :class:`PandaPositionV1Env`.
    The task is x = [end-effector position; orientation], e = [r_d − r; e_o], e_o = f(θ) u for
    the rotation from the end-effector orientation to the desired one (base frame), f by
    ``orientation_error`` (default ``"theta"``: e_o = θu, the orientation rows at the stated K_P,
    K_D). The task Jacobian is the 6 × 7 geometric Jacobian; the speed constraint acts on the
    position rows only. Orientations are unit quaternions [w, x, y, z] of the end-effector frame
    (the flange's axes) in frame 0.

    ## Action Space
    ``Box(-1, 1, (6,), float32)``. Entries 0–2 as the position env. Entries 3–5 give the target
    orientation as a rotation vector θu: ``"absolute"``: θu = π · a / max(1, ‖a‖);
    ``"goal_offset"``: exp(``rotation_scale`` · a) ⊗ goal orientation (default π/4 rad per unit);
    ``"delta"``: exp(``rotation_scale`` · a) ⊗ previous target orientation (default 0.1 rad per
    unit). Rotation vectors in the base frame.

    | Num | Action | Unit |
    |-----|--------|------|
    | 0–2 | target x, y, z (scaled) | m / 1.105 about the shoulder |
    | 3–5 | target orientation, rotation vector θu (scaled) | rad / π |

    ## Observation Space
    ``Box(-inf, inf, (42,), float32)``, frame 0:

    | Num | Observation | Unit |
    |-----|-------------|------|
    | 0–6 | cos q1 … cos q7 | – |
    | 7–13 | sin q1 … sin q7 | – |
    | 14–20 | q̇1 … q̇7 | rad/s |
    | 21–23 | end-effector x, y, z | m |
    | 24–26 | goal x, y, z | m |
    | 27–29 | goal − end-effector | m |
    | 30–33 | end-effector quaternion w, x, y, z (w ≥ 0) | – |
    | 34–37 | goal quaternion w, x, y, z (w ≥ 0) | – |
    | 38–40 | orientation error e_o = f(θ) u | – |
    | 41 | σ_min of the 6 × 7 task Jacobian | – |

    ``obs_mode="dict"``: ``observation=Box((22,), float32)``, ``achieved_goal`` and
    ``desired_goal`` ``Box((7,), float64)`` [x, y, z, qw, qx, qy, qz]; ``compute_reward`` uses the
    position only.

    ## Rewards
    As :class:`PandaPositionV1Env` (``reward_distance`` uses the position distance only).
    ``info`` adds ``ee_quat`` and ``orientation_error`` (angle θ to the goal orientation, rad);
    ``info["ticks"]`` adds ``ee_quat`` per tick.

    ## Starting State
    q uniform within the ranges shrunk by 10° with σ_min of the 6 × 7 Jacobian ≥ 0.05, q̇ = 0.
    Goal position as the position env; goal orientation uniform on SO(3) among those whose pose
    path from the start (position on the way of the position env, orientation on the geodesic)
    is tracked by pseudo-inverse IK of the 6 × 7 Jacobian 5° inside the ranges, off singularities
    (a position admitting none of 20 orientations is drawn again). Reset options ``q0``, ``qd0``;
    ``goal`` and ``ee0`` take 7 numbers [x, y, z, qw, qx, qy, qz] (``ee0`` by Newton IK from
    ``branch`` as in the position env).

    ## Episode End
    As :class:`PandaPositionV1Env` (100 steps, 4.5 s).

    {arguments}

    {version_history}
    """

    def __init__(self, *, ee_offset: float = 0.0, nullspace_kp: float = 0.0,
                 nullspace_kd: float = 0.0, q_rest: Sequence[float] | None = None,
                 orientation_error: str = "theta", rotation_scale: float | None = None,
                 action_mode: str = "absolute", action_scale: float | None = None,
                 **kwargs: Any) -> None:
        EzPickle.__init__(self, ee_offset=ee_offset, nullspace_kp=nullspace_kp,
                          nullspace_kd=nullspace_kd, q_rest=q_rest,
                          orientation_error=orientation_error, rotation_scale=rotation_scale,
                          action_mode=action_mode, action_scale=action_scale, **kwargs)
        robot, task_posture = _robot_and_posture(ee_offset, nullspace_kp, nullspace_kd, q_rest)
        task = PoseTask(PoseSpace(orientation_error), robot.target_box(3), action_mode,
                        action_scale, rotation_scale)
        super().__init__(robot, task, "ee", None, task_posture, **kwargs)


PANDA_ARGUMENTS = (
    ("ee_offset", "`0`", "end-effector distance past the flange along its z axis (m, 0 to 0.5)"),
    ("nullspace_kp", "`0`", ("posture stiffness K_n (1/s²) of q̈* += N (K_n (q_rest − q) − D_n q̇), "
                             "N the null-space projector; 0 with `nullspace_kd` 0: off (the paper's law)")),
    ("nullspace_kd", "`0`", "posture damping D_n (1/s)"),
    ("q_rest", "`None`", "rest posture (7 angles, rad) of the posture task; None: Franka's ready pose"),
)
POSE_ARGUMENTS = (
    ("orientation_error", '`"theta"`', ('f(θ): `"theta"` (e_o = θu, the stated gains), `"sin"`, '
                                        '`"tan_half"`, `"sin_half"`')),
    ("rotation_scale", "mode default", ('rad per unit orientation action for `"goal_offset"` (π/4), `"projected_offset"` (0.1) '
                                        'and `"delta"` (0.1); not used by `"absolute"`')),
)
HISTORY = """## Version History
- v1: initial version (unreleased until 0.2.0), in the v1 setting of the PUMA and two-link envs:
  motor torque limits (``torque_mode``, default ``"qp"``: the law's cost over the torque box), default
  Khatib speed limit V_max = 0.5 m/s, joint-limit-aware reachable set and goals on the start's
  branch; K_P 64, K_D 16, Δt 3 ms, MuJoCo timestep 1 ms, 15 ticks per step (the PUMA's).
  Changed in place before release (issue 29): settled success (``success_tolerance``,
  ``settle_speed``, ``settle_time``; the pose env also ``orientation_tolerance``), ``reward_type``
  (``"dense"``, the default, or ``"sparse"``) and ``info["cost"]``, as in the other v1 envs."""
_DEFAULTS = {**ROBOT.defaults._asdict(), "camera": '`"three_quarter"` (also `"front"`)'}
document(PandaPositionV1Env, _DEFAULTS, PANDA_ARGUMENTS, history=HISTORY)
document(PandaPoseV1Env, _DEFAULTS, PANDA_ARGUMENTS + POSE_ARGUMENTS + POSE_V1_ARGUMENTS,
         history=HISTORY)
