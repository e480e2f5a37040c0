"""``drrac_gym/TwoLink-v0``: the planar two-link arm of the paper (section 3.3)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from drrac_gym.envs.arm_env import ResolvedAccelerationArmEnv
from drrac_gym.robots.two_link import TwoLinkKinematics

#: |q2| is sampled in [MIN_ELBOW, π − MIN_ELBOW] at reset, keeping σ_min >= 0.07 (away from both
#: singular circles).
MIN_ELBOW = 0.35
#: Share of unreachable goals that fall in the hole r < 0.1 m (the rest lie beyond 1.0 m).
HOLE_SHARE = 0.2


class TwoLinkEnv(ResolvedAccelerationArmEnv):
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
    which truncates the episode, never saves a policy the rewards it would have collected.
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

    ## Arguments
    | Parameter | Default | Description |
    |-----------|---------|-------------|
    | `controller` | `"drrac"` | `"drrac"` (eq. 24), `"darac"` (eq. 12), `"rac"` (undamped), `"wampler_leifer"` (eq. 14, C = mean(kd)·I) |
    | `damping` | `LinWuDamping()` | ρ schedule of σ_min (eq. 28), or a float for constant ρ |
    | `kp` | `100` | task-space stiffness K_P (1/s²), scalar or per axis |
    | `kd` | `20` | task-space damping K_D (1/s), scalar or per axis |
    | `max_speed` | `None` | Khatib speed limit V_max (m/s, eqs. 37–38) |
    | `control_period` | `0.005` | Δt of the control law (s) |
    | `physics_timestep` | `0.0005` | MuJoCo timestep (s); must divide `control_period` |
    | `ticks_per_step` | `10` | control ticks per env step (policy at 20 Hz) |
    | `torque_hold` | `"physics"` | `"physics"`: τ recomputed every physics step (ideal computed torque); `"control"`: τ held over Δt |
    | `action_mode` | `"absolute"` | `"absolute"`, `"goal_offset"` or `"delta"` |
    | `action_scale` | mode default | m per unit action for `"goal_offset"` (0.3) and `"delta"` (0.05) |
    | `unreachable_fraction` | `0.5` | share of sampled goals out of reach |
    | `degenerate_speed_penalty` | `0.01` | weight of the degenerate joint speed term |
    | `target_jump_penalty` | `0.05` | weight of the target jump term |
    | `failure_penalty` | `10` | reward of a step that ends in numerical failure (subtracted) |
    | `terminate_on_failure` | `True` | a numerical failure terminates the episode (False: truncates it) |
    | `obs_mode` | `"flat"` | `"flat"`: the Box above; `"dict"`: the goal-env Dict (see Observation Space), with `compute_reward` |
    | `render_mode` | `None` | `"rgb_array"`, `"human"` or None |
    | `width`, `height` | `480` | frame size (pixels) |
    | `camera` | `"top"` | `"top"`, `"upper"` (the half y > −0.3 m, 1.7× closer), a camera id, or -1 (MuJoCo's free camera) |
    """

    xml_file: ClassVar[str] = "two_link.xml"
    task_dim: ClassVar[int] = 2
    position_dim: ClassVar[int] = 2
    driven_joints: ClassVar[tuple[int, ...]] = (0, 1)
    target_low: ClassVar[np.ndarray] = np.array([-1.3, -1.3])
    target_high: ClassVar[np.ndarray] = np.array([1.3, 1.3])
    default_kp: ClassVar[float] = 100.0
    default_kd: ClassVar[float] = 20.0
    default_control_period: ClassVar[float] = 0.005
    #: 0.5 ms, not 1 ms: at 1 ms MuJoCo's semi-implicit Euler misplaces q by ½h²q̈ per step,
    #: and with DARAC's q̈* of ~10⁴ rad/s² at the boundary that error alone turns the paper's
    #: fluctuation into a blow-up; from 0.5 ms down (checked to 0.1 ms) the motion is converged.
    default_physics_timestep: ClassVar[float] = 0.0005
    default_ticks_per_step: ClassVar[int] = 10
    default_camera: ClassVar[str] = "top"

    kinematics = TwoLinkKinematics()
    workspace = kinematics.workspace

    def _scene_markers(self) -> list:
        from drrac_gym.envs import rendering as r

        markers = super()._scene_markers()
        for radius in (self.workspace.r_inner, self.workspace.r_outer):
            markers += r.circle(self._base, radius, r.LINE_WIDTH, r.BOUNDARY_RGBA)
        return markers

    def _sample_start(self) -> np.ndarray:
        rng = self.np_random
        q2 = rng.uniform(MIN_ELBOW, np.pi - MIN_ELBOW) * rng.choice((-1.0, 1.0))
        return np.array([rng.uniform(-np.pi, np.pi), q2])

    def _sample_goal(self) -> np.ndarray:
        rng, ws = self.np_random, self.workspace
        angle = rng.uniform(-np.pi, np.pi)
        direction = np.array([np.cos(angle), np.sin(angle)])
        if rng.random() >= self.unreachable_fraction:
            return direction * np.sqrt(rng.uniform(ws.r_inner**2, ws.r_outer**2))
        if rng.random() < HOLE_SHARE:
            return direction * ws.r_inner * np.sqrt(rng.random())
        while True:
            goal = rng.uniform(self.target_low, self.target_high)
            if np.hypot(goal[0], goal[1]) > ws.r_outer:
                return goal

    def _inverse_kinematics(self, ee0: np.ndarray, branch: Any) -> np.ndarray:
        branch = 1 if branch is None else branch
        if isinstance(branch, bool) or not isinstance(branch, (int, np.integer)) or branch not in (1, -1):
            raise ValueError(f"branch must be +1 or -1 (the sign of sin q2), got {branch!r}")
        return self.kinematics.inverse(ee0, elbow=int(branch))
