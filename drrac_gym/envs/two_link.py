"""``drrac_gym/TwoLink-v0``: the planar two-link arm of the paper (section 3.3)."""

from __future__ import annotations

from dataclasses import replace
from typing import Any, ClassVar

from gymnasium.utils import EzPickle

from drrac_gym.control import PositionSpace
from drrac_gym.envs.arm_env import ArmEnv, SettledSuccessV1
from drrac_gym.envs.docstrings import V0_HISTORY, document
from drrac_gym.robots.base import V1_TORQUE_MODE
from drrac_gym.robots.two_link import TwoLinkRobot
from drrac_gym.tasks import PositionTask

ROBOT = TwoLinkRobot()
#: v1: the motors' torque limits (25 N m, 8 N m) and a default speed limit V_max (m/s).
ROBOT_V1 = replace(ROBOT, actuator_limits=True,
                   defaults=ROBOT.defaults._replace(max_speed=1.0, torque_mode=V1_TORQUE_MODE))


class TwoLinkEnv(ArmEnv, EzPickle):
    """Planar two-link arm (links 0.55 m and 0.45 m, horizontal plane) whose tip is driven to a
    Cartesian target by a resolved-acceleration controller (DRRAC by default).

    The policy chooses the target; the built-in controller turns it into joint torques every
    control tick. The reachable workspace is the annulus 0.1 m <= r <= 1.0 m; both circles are
    singular (q2 = π and q2 = 0). Masses: link 1 1.0 kg, link 2 0.8 kg, uniform rods (see the
    XML); under the default ideal computed torque the closed loop does not depend on them.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``. ``action_mode="absolute"`` (default): the target tip position
    is ``1.3 * action`` m, i.e. the box [-1.3, 1.3]² m (about 40 % of it is out of reach);
    ``"goal_offset"``: target = goal + ``action_scale`` · action (default 0.3 m);
    ``"projected_offset"`` (residual on the ``projected`` baseline): target = the goal's
    nearest reachable point kept 3 mm inside + ``action_scale`` · action (default 0.01 m), so
    the zero action is the ``projected`` baseline;
    ``"delta"``: target = previous target + ``action_scale`` · action (default 0.05 m per step).
    Targets are clipped to the box; actions outside [-1, 1] are clipped (``info["action_clipped"]``).

    | Num | Action | Unit |
    |-----|--------|------|
    | 0 | target x (scaled) | m / 1.3 |
    | 1 | target y (scaled) | m / 1.3 |

    ## Observation Space
    ``Box(-inf, inf, (13,), float32)``, base frame at joint 1:

    | Num | Observation | Unit |
    |-----|-------------|------|
    | 0–1 | cos q1, cos q2 | – |
    | 2–3 | sin q1, sin q2 | – |
    | 4–5 | q̇1, q̇2 | rad/s |
    | 6–7 | tip x, y | m |
    | 8–9 | goal x, y | m |
    | 10–11 | goal − tip | m |
    | 12 | σ_min of the tip Jacobian | m/rad |

    With ``obs_mode="dict"`` (for goal relabelling, e.g. SB3's ``HerReplayBuffer``) the
    observation is ``Dict(observation=Box((7,), float32): cos q, sin q, q̇, σ_min;
    achieved_goal=Box((2,), float64): tip x, y; desired_goal=Box((2,), float64):
    goal)``, and ``env.unwrapped.compute_reward(achieved_goal, desired_goal, info)`` gives the
    reward for any goals, one or a batch (see :meth:`goal_reward`).

    ## Rewards
    ``reward = reward_distance + reward_degenerate_speed + reward_target_jump + reward_failure``
    with
    ``reward_distance = −(‖tip − goal‖ − optimal_distance)`` (0 is the best possible, also for an
    unreachable goal), ``reward_degenerate_speed = −degenerate_speed_penalty · mean over the step's
    ticks of |v_minᵀq̇|·[σ_min < 0.02]`` (rad/s) and ``reward_target_jump =
    −target_jump_penalty · ‖target − previous target‖`` (m) and ``reward_failure =
    −failure_penalty`` on the step that ends in a numerical failure (else 0), so that a blow-up,
    which ends the episode, never saves a policy the rewards it would have collected.
    Each term is in ``info``.

    ## Starting State
    q1 ~ U(−π, π), |q2| ~ U(0.35, π − 0.35) with a random sign, q̇ = 0; the goal is unreachable
    with probability ``unreachable_fraction`` (then in the hole r < 0.1 m with probability 0.2,
    else uniform in the box beyond r = 1.0 m), otherwise uniform (by area) in the annulus. Reset
    options ``q0``, ``qd0``, ``ee0`` (with ``branch`` = +1 or −1, the sign of sin q2; default +1)
    and ``goal`` pin them.

    ## Episode End
    Truncation after 60 steps (3 s at the defaults) by the registered ``TimeLimit``. Termination
    when the simulation goes numerically unstable (``info["numerical_failure"]``; the state is
    restored to the step's start so the observation stays finite): the blow-up has no successor
    state, and bootstrapping from the restored start would value the failure as a loop that
    repeats it forever. ``terminate_on_failure=False`` truncates instead.

    {arguments}

    {version_history}
    """

    robot_description: ClassVar[TwoLinkRobot] = ROBOT

    def __init__(self, *, action_mode: str = "absolute", action_scale: float | None = None,
                 **kwargs: Any) -> None:
        EzPickle.__init__(self, action_mode=action_mode, action_scale=action_scale, **kwargs)
        robot = self.robot_description
        task = PositionTask(PositionSpace("xy"), robot.target_box(2), action_mode, action_scale)
        super().__init__(robot, task, "ee", None, **kwargs)


class TwoLinkV1Env(SettledSuccessV1, TwoLinkEnv):
    __doc__ = TwoLinkEnv.__doc__
    robot_description: ClassVar[TwoLinkRobot] = ROBOT_V1


_CAMERA = '`"top"` (`"upper"`: the half y > −0.3 m, 1.7× closer)'
document(TwoLinkEnv, {**ROBOT.defaults._asdict(), "camera": _CAMERA})
document(TwoLinkV1Env, {**ROBOT_V1.defaults._asdict(), "camera": _CAMERA}, history=V0_HISTORY + """
- v1: physically grounded. The motors' torque limits, 25 N·m and 8 N·m (design values,
  ``ctrlrange`` in ``two_link.xml``), are applied by MuJoCo: the computed torque saturates
  there, ``info["ticks"]["torque"]`` is the applied torque and ``info["ticks"]["saturated"]``
  says which joints saturated. Default Khatib speed limit V_max = 1.0 m/s (eqs. 37–38): the
  detour baseline's torques stay below the limits while the goal policy's fluctuation at the
  boundary under DARAC remains. The arm has no joint limits: its reachable set is v0's.
  Changed in place before release (issue 28): ``torque_mode`` (default ``"qp"``: the law's cost
  over the torque box; ``"clip"`` is the per-joint saturation of before, ``"scale"`` keeps the
  acceleration's direction); DRRAC now rests at the boundary where clipping made it swing.
  Changed in place before release (issue 29): ``info["is_success"]`` is settled success (within
  ``success_tolerance`` 5 mm of the optimal point at joint speed below ``settle_speed`` 0.1 rad/s
  over the last ``settle_time`` 0.1 s; before: the final distance within 2 mm of
  ``optimal_distance`` at the last instant), ``reward_type`` (``"dense"``, the default and the
  reward of before, or ``"sparse"``: −1 until settled, 0 then, with ``compute_reward`` from the
  infos' settle window), ``info["cost"]`` (the step's degenerate joint travel) and
  ``env.unwrapped.optimal_point``.""")
