"""``drrac_gym/Puma560Position-v0`` and ``drrac_gym/Puma560Pose-v0``: the PUMA 560 of the paper
(section 5) under a resolved-acceleration controller.

Everything is reported in the standard-DH frame {0} at the shoulder (z up along joint 1), not in
MuJoCo's world frame where the arm stands on its 0.672 m pedestal; the joint angles are the
Robotics Toolbox's. This module composes the arm (:mod:`drrac_gym.robots.puma560`: v0
:data:`~drrac_gym.robots.puma560.PUMA560`, v1 :data:`~drrac_gym.robots.puma560.PUMA560_V1`)
with a position or pose task, and documents the envs.
"""

from __future__ import annotations

from typing import Any, ClassVar

from gymnasium.utils import EzPickle

from drrac_gym.control import PoseSpace, PositionSpace
from drrac_gym.envs.arm_env import ArmEnv, SettledPoseV1, SettledSuccessV1
from drrac_gym.envs.docstrings import POSE_V1_ARGUMENTS, V0_HISTORY, document
from drrac_gym.robots.puma560 import PUMA560, PUMA560_V1, Puma560Robot
from drrac_gym.tasks import PoseTask, PositionTask

__all__ = ["Puma560PoseEnv", "Puma560PoseV1Env", "Puma560PositionEnv", "Puma560PositionV1Env"]

_DEFAULTS = {
    **PUMA560.defaults._asdict(),
    "camera": '`"three_quarter"` (also `"top"`, `"upper"`: the top of the d3 cylinder, where the '
              "paper's experiments run)",
}


class Puma560PositionEnv(ArmEnv, EzPickle):
    """PUMA 560 whose wrist centre is driven to a Cartesian target by a resolved-acceleration
    controller (DRRAC by default) on joints 1–3; joints 4–6 are held at their reset angles by a
    joint-space computed-torque PD (K_P 64, K_D 16). The paper's experiments 1 and 2.

    Model: standard DH and the Corke & Armstrong-Hélouvry (1994) consensus parameters (the
    toolbox's ``Puma560``), exact inertias, motor armature, joint limits, gravity on (cancelled by
    the computed torque), no friction. Coordinates: DH frame {0} at the shoulder (a paper point
    (x, y, z) is (−x, −y, z) here, :func:`drrac_gym.robots.puma560.paper_to_base`). Reachable set
    of the wrist centre (joint limits ignored): the shell ‖x‖ ≤ 0.8766 m minus the cylinder of
    radius d3 = 0.15005 m about joint 1; its surface is the singular circle (shoulder
    singularity), the outer sphere the stretched elbow.

    ## Action Space
    ``Box(-1, 1, (3,), float32)``. ``action_mode="absolute"`` (default): the target wrist centre
    is ``1.1 * action`` m, i.e. the cube [-1.1, 1.1]³ m about the shoulder: it reaches 0.22 m
    past the outer shell (0.877 m) and covers the whole cylinder (most of it is out of reach);
    ``"goal_offset"``: target = goal + ``action_scale`` · action (default 0.3 m);
    ``"projected_offset"`` (residual on the ``projected`` baseline): target = the goal's
    nearest reachable point kept 3 mm inside + ``action_scale`` · action (default 0.01 m), so
    the zero action is the ``projected`` baseline;
    ``"delta"``: target = previous target + ``action_scale`` · action (default 0.05 m per step).
    Targets are clipped to the cube; actions outside [-1, 1] are clipped (``info["action_clipped"]``).

    | Num | Action | Unit |
    |-----|--------|------|
    | 0 | target x (scaled) | m / 1.1 |
    | 1 | target y (scaled) | m / 1.1 |
    | 2 | target z (scaled) | m / 1.1 |

    ## Observation Space
    ``Box(-inf, inf, (28,), float32)``, DH frame {0}:

    | Num | Observation | Unit |
    |-----|-------------|------|
    | 0–5 | cos q1 … cos q6 | – |
    | 6–11 | sin q1 … sin q6 | – |
    | 12–17 | q̇1 … q̇6 | rad/s |
    | 18–20 | wrist centre x, y, z | m |
    | 21–23 | goal x, y, z | m |
    | 24–26 | goal − wrist centre | m |
    | 27 | σ_min of the wrist-centre Jacobian (joints 1–3) | m/rad |

    With ``obs_mode="dict"`` (for goal relabelling, e.g. SB3's ``HerReplayBuffer``) the
    observation is ``Dict(observation=Box((19,), float32): cos q, sin q, q̇, σ_min;
    achieved_goal=Box((3,), float64): wrist centre x, y, z; desired_goal=Box((3,), float64):
    goal)``, and ``env.unwrapped.compute_reward(achieved_goal, desired_goal, info)`` gives the
    reward for any goals, one or a batch (see :meth:`goal_reward`).

    ## Rewards
    As the two-link env: ``reward = reward_distance + reward_degenerate_speed +
    reward_target_jump + reward_failure`` with ``reward_distance = −(‖x − goal‖ − optimal_distance)``,
    ``reward_degenerate_speed = −degenerate_speed_penalty · mean over the step's ticks of
    |v_minᵀq̇|·[σ_min < 0.02]`` and ``reward_target_jump = −target_jump_penalty · ‖target −
    previous target‖``, and ``reward_failure = −failure_penalty`` on a step that ends in numerical
    failure. Each term is in ``info``; so is ``joint_limit_contacts``, the number of
    control ticks of the step with a joint-limit constraint active (per tick and joint:
    ``info["ticks"]["joint_limit"]``).

    ## Starting State
    q uniform within the joint limits shrunk by 10° with σ_min ≥ 0.05 (rejection sampling: away
    from the shoulder and elbow singularities), q̇ = 0; the goal is unreachable with probability
    ``unreachable_fraction`` (then inside the d3 cylinder with probability 0.3, z uniform over the
    box, else uniform in the box beyond the outer shell), otherwise uniform by volume in the
    reachable set. Reset options ``q0``, ``qd0`` (6 numbers), ``goal`` (3) and ``ee0`` (3, the
    wrist centre; solved by closed-form IK with the flange z-axis up and x along x0, on
    ``branch``: labels (arm, elbow, wrist) as a tuple or a string like ``"right,up,flip"``,
    default ``("right", "up", "flip")``, the paper's start; a solution outside the joint limits
    raises ``ValueError``) pin them. The paper's start is ``ee0 = paper_to_base((−0.1, 0.2,
    0.8))``: q ≈ (−21.3°, 97.3°, −125.3°, 0°, 28.0°, 21.3°).

    ## Episode End
    Truncation after 100 steps (4.5 s at the defaults) by the registered ``TimeLimit``;
    termination when the simulation goes numerically unstable (``info["numerical_failure"]``; as
    the two-link env, ``terminate_on_failure=False`` truncates instead).

    {arguments}

    {version_history}
    """

    robot_description: ClassVar[Puma560Robot] = PUMA560

    def __init__(self, *, action_mode: str = "absolute", action_scale: float | None = None,
                 **kwargs: Any) -> None:
        EzPickle.__init__(self, action_mode=action_mode, action_scale=action_scale, **kwargs)
        robot = self.robot_description
        task = PositionTask(PositionSpace("xyz"), robot.target_box(3), action_mode, action_scale)
        super().__init__(robot, task, "wrist_centre", (0, 1, 2), **kwargs)


class Puma560PoseEnv(ArmEnv, EzPickle):
    """PUMA 560 whose wrist centre and flange orientation are driven to a Cartesian pose target
    by a resolved-acceleration controller (DRRAC by default) on all six joints. The paper's
    experiment 3 (wrist singularity q5 = 0, self-motion of joints 4 and 6 under DARAC).

    Model, frames and reachable set as :class:`Puma560PositionEnv`. The task is
    x = [wrist centre (3); flange orientation], error e = [r_d − r; e_o] with e_o = f(θ) u for the
    rotation (θ, u) from the flange orientation to the desired one (base frame), f selected by
    ``orientation_error`` (the paper allows all four forms and does not say which its experiments
    used). The v0 default ``"sin_half"`` gives e_o ≈ θu/2 near θ = 0, so the orientation rows run
    at an effective stiffness K_P/2: with K_P 64, K_D 16 the small-angle loop
    θ̈ + 16 θ̇ + 32 θ = 0 has damping ratio 1.41 (poles −2.34 and −13.7 s⁻¹) where the position
    rows have the critically damped double pole at −8 s⁻¹. ``"theta"`` (and ``"sin"``, the same
    slope at 0) gives the stated gains; ``"tan_half"`` the halved ones. In experiment 3 the form
    sets DARAC's counter-rotation rate at the wrist singularity (0.052 rad/s under ``"sin_half"``,
    0.015 rad/s under ``"theta"``; ``drrac-gym reproduce``: ``puma_exp3``, ``puma_exp3_theta``),
    and the paper's claims hold under both. The task Jacobian is the 6 × 6 geometric Jacobian
    [J_v of the wrist centre; J_ω]; the speed constraint acts on the position rows only.
    Orientations are unit quaternions [w, x, y, z] of DH frame {6} (the flange) in frame {0}.

    ## Action Space
    ``Box(-1, 1, (6,), float32)``. Entries 0–2 as the position env (``"absolute"``: the cube
    [-1.1, 1.1]³ m). Entries 3–5 give the target orientation as a rotation vector θu:
    ``"absolute"``: θu = π · a / max(1, ‖a‖) (a = entries 3–5, so |θ| ≤ π and every orientation
    is reachable, see ``action_from_target``); ``"goal_offset"``: target = exp(``rotation_scale`` · a)
    ⊗ goal orientation (default π/4 rad per unit; ``"projected_offset"`` the same, 0.1 rad per
    unit); ``"delta"``: exp(``rotation_scale`` · a) ⊗
    previous target orientation (default 0.1 rad per unit). Rotation vectors in the base frame.

    | Num | Action | Unit |
    |-----|--------|------|
    | 0–2 | target wrist centre x, y, z (scaled) | m / 1.1 |
    | 3–5 | target orientation, rotation vector θu (scaled) | rad / π |

    ## Observation Space
    ``Box(-inf, inf, (39,), float32)``, DH frame {0}:

    | Num | Observation | Unit |
    |-----|-------------|------|
    | 0–5 | cos q1 … cos q6 | – |
    | 6–11 | sin q1 … sin q6 | – |
    | 12–17 | q̇1 … q̇6 | rad/s |
    | 18–20 | wrist centre x, y, z | m |
    | 21–23 | goal x, y, z | m |
    | 24–26 | goal − wrist centre | m |
    | 27–30 | flange quaternion w, x, y, z (w ≥ 0) | – |
    | 31–34 | goal quaternion w, x, y, z (w ≥ 0) | – |
    | 35–37 | orientation error e_o = f(θ) u (the chosen form) | – |
    | 38 | σ_min of the 6 × 6 task Jacobian | – |

    With ``obs_mode="dict"`` (for goal relabelling, e.g. SB3's ``HerReplayBuffer``) the
    observation is ``Dict(observation=Box((19,), float32): cos q, sin q, q̇, σ_min;
    achieved_goal=Box((7,), float64): wrist centre and flange quaternion [x, y, z, qw, qx, qy,
    qz]; desired_goal=Box((7,), float64): goal, same layout)``, and
    ``env.unwrapped.compute_reward(achieved_goal, desired_goal, info)`` gives the reward for any
    goals, one or a batch (see :meth:`goal_reward`; only the position enters it).

    ## Rewards
    As :class:`Puma560PositionEnv` (``reward_distance`` uses the position distance only).
    ``info`` adds ``ee_quat`` (flange quaternion) and ``orientation_error`` (angle θ to the goal
    orientation, rad); ``info["ticks"]`` adds ``ee_quat`` per tick.

    ## Starting State
    q uniform within the joint limits shrunk by 10° with σ_min of the 6 × 6 Jacobian ≥ 0.05
    (away from shoulder, elbow and wrist singularities), q̇ = 0. Goal position as the position
    env, goal orientation uniform on SO(3). Reset options ``q0``, ``qd0``; ``goal`` and ``ee0``
    take 7 numbers [x, y, z, qw, qx, qy, qz] (the quaternion is normalised; ``ee0`` is solved by
    closed-form IK on ``branch`` as in the position env).

    ## Episode End
    As :class:`Puma560PositionEnv` (100 steps, 4.5 s).

    {arguments}

    {version_history}
    """

    robot_description: ClassVar[Puma560Robot] = PUMA560

    def __init__(self, *, orientation_error: str = "sin_half", rotation_scale: float | None = None,
                 action_mode: str = "absolute", action_scale: float | None = None,
                 **kwargs: Any) -> None:
        EzPickle.__init__(self, orientation_error=orientation_error, rotation_scale=rotation_scale,
                          action_mode=action_mode, action_scale=action_scale, **kwargs)
        robot = self.robot_description
        task = PoseTask(PoseSpace(orientation_error), robot.target_box(3), action_mode,
                        action_scale, rotation_scale)
        super().__init__(robot, task, "flange", None, **kwargs)


class Puma560PositionV1Env(SettledSuccessV1, Puma560PositionEnv):
    __doc__ = Puma560PositionEnv.__doc__
    robot_description: ClassVar[Puma560Robot] = PUMA560_V1


class Puma560PoseV1Env(SettledPoseV1, Puma560PoseEnv):
    __doc__ = Puma560PoseEnv.__doc__
    robot_description: ClassVar[Puma560Robot] = PUMA560_V1

    def __init__(self, *, orientation_error: str = "theta", **kwargs: Any) -> None:
        super().__init__(orientation_error=orientation_error, **kwargs)


POSE_ARGUMENTS = (
    ("orientation_error", '`"sin_half"`', ('f(θ): `"sin_half"` (unit-quaternion vector part; halves '
     'the orientation gains near θ = 0), `"sin"`, `"tan_half"`, `"theta"`')),
    ("rotation_scale", "mode default", ('rad per unit orientation action for `"goal_offset"` (π/4), `"projected_offset"` (0.1) '
     'and `"delta"` (0.1); not used by `"absolute"`')),
)
V1_HISTORY = V0_HISTORY + """
- v1: physically grounded. The motors' peak torques (Armstrong, Khatib & Burdick 1986, Table 7:
  97.6, 186.4, 89.4, 24.2, 20.1, 21.3 N·m; ``ctrlrange`` in ``puma560.xml``) are applied by
  MuJoCo: the computed torque saturates there, ``info["ticks"]["torque"]`` is the applied
  torque and ``info["ticks"]["saturated"]`` says which joints saturated. Default Khatib speed
  limit V_max = 0.5 m/s (eqs. 37–38; the paper's experiments use 0.1 m/s). The reachable set
  behind ``optimal_distance`` and the baselines accounts for the joint limits
  (:class:`~drrac_gym.robots.puma560.limits.Puma560LimitedWorkspace`: exact membership by
  closed-form IK, distance by bounded least squares), and goals are drawn so that the way to
  each goal's nearest point (2 cm inside the kinematic set, where the scripted baselines end, and
  1 mm inside, where ``goal`` ends) stays on the start's IK branch, 5° inside the limits (the
  1 mm point added before v1's first release); the pose env's goal orientations keep the
  wrist 5° inside its limits on the way, and a position that admits none of 20 orientations
  is drawn again (also before v1's first release). The pose env's default orientation error is ``"theta"`` (e_o = θu: the orientation rows at the stated K_P,
  K_D; v0 keeps ``"sin_half"``). Changed in place before release (issue 28): ``torque_mode``
  (default ``"qp"``: the law's cost over the torque box; ``"clip"`` is the per-joint saturation
  of before, ``"scale"`` keeps the acceleration's direction). Changed in place before release (issue 29): ``info["is_success"]`` is settled success (within
  ``success_tolerance`` 5 mm of the optimal point at joint speed below ``settle_speed`` 0.1 rad/s
  over the last ``settle_time`` 0.1 s; before: the final distance within 2 mm of
  ``optimal_distance`` at the last instant), ``reward_type`` (``"dense"``, the default and the
  reward of before, or ``"sparse"``: −1 until settled, 0 then, with ``compute_reward`` from the
  infos' settle window), ``info["cost"]`` (the step's degenerate joint travel) and
  ``env.unwrapped.optimal_point``. The pose
  env's settled success also needs the orientation error below ``orientation_tolerance``
  (0.05 rad)."""
_DEFAULTS_V1 = {**_DEFAULTS, **PUMA560_V1.defaults._asdict()}
document(Puma560PositionEnv, _DEFAULTS)
document(Puma560PoseEnv, _DEFAULTS, POSE_ARGUMENTS)
document(Puma560PositionV1Env, _DEFAULTS_V1, history=V1_HISTORY)
document(Puma560PoseV1Env, _DEFAULTS_V1,
         (("orientation_error", '`"theta"`', ('f(θ): `"theta"` (e_o = θu, the stated gains), '
                                               '`"sin"`, `"tan_half"`, `"sin_half"` (the v0 default)')),
          POSE_ARGUMENTS[1], *POSE_V1_ARGUMENTS),
         history=V1_HISTORY)
