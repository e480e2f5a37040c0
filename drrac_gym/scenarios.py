"""The paper's scenarios as data, and a runner that commands a fixed target every control tick.

A :class:`Scenario` pins the start state and the commanded target; :func:`run_scenario` runs it
under one controller and returns the concatenated per-tick trace (``info["ticks"]`` of every
step). These feed ``drrac-gym reproduce``, the notebooks and the claim tests.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import Any

import gymnasium as gym
import numpy as np

from drrac_gym.control import ArmController, TickLoop
from drrac_gym.control.rotations import mat_to_quat
from drrac_gym.metrics import concatenate_ticks, episode_metrics
from drrac_gym.robots.panda.kinematics import ee_pose, jacobian
from drrac_gym.robots.panda.params import QREADY
from drrac_gym.robots.puma560 import QR, Puma560WristWorkspace, base_to_paper, fk, paper_to_base


@dataclass(frozen=True)
class Scenario:
    """A fixed-target run of the paper.

    Attributes:
        name: identifier, e.g. ``"two_link_outside"``.
        env_id: registered env id.
        reset_options: ``reset`` options pinning the start (``ee0``/``q0``, ``qd0``).
        target: the commanded (and goal) task-space point, base frame.
        duration: simulated time (s).
        env_kwargs: constructor kwargs besides ``controller``.
        description: one line for tables and figure titles.
        limit_scale: factor on the motors' torque limits (``ctrlrange``) of a v1 env.
    """

    name: str
    env_id: str
    reset_options: dict[str, Any]
    target: tuple[float, ...]
    duration: float
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    limit_scale: float = 1.0


@dataclass
class ScenarioRun:
    """Result of one scenario under one controller: the trace and the final step's info."""

    scenario: Scenario
    controller: str
    trace: dict[str, np.ndarray]
    final_info: dict[str, Any]
    control_period: float

    @property
    def error(self) -> np.ndarray:
        """Task-position error ‖x − target‖ per tick (m)."""
        p = self.trace["ee"].shape[1]
        return np.linalg.norm(self.trace["ee"] - np.asarray(self.scenario.target[:p]), axis=1)

    @property
    def nullspace_speed(self) -> np.ndarray:
        """‖q̇_N‖ per tick (rad/s): the driven joints' velocity (the first n_d columns of
        ``qvel``, n_d the width of ``v_min``) less its components along the task's m right
        singular directions, sqrt(max(0, ‖q̇_d‖² − Σ_{i<m} (v_iᵀq̇)²)); 0 up to rounding on a
        non-redundant arm."""
        qd = self.trace["qvel"][:, : self.trace["v_min"].shape[1]]
        rows = np.sum(self.trace["singular_speed"] ** 2, axis=1)
        return np.sqrt(np.maximum(0.0, np.sum(qd**2, axis=1) - rows))

    def first_time(self, mask: np.ndarray) -> float | None:
        """Time (s) of the first tick where the boolean ``mask`` (T,) holds; None if never."""
        hit = np.flatnonzero(mask)
        return float(self.trace["time"][hit[0]]) if hit.size else None


TWO_LINK_OUTSIDE = Scenario(
    name="two_link_outside",
    env_id="drrac_gym/TwoLink-v0",
    reset_options={"ee0": (0.0, 0.5)},
    target=(0.0, 1.2),
    duration=2.0,
    description="two-link, tip (0, 0.5) → target (0, 1.2) outside the workspace (Figs. 3/4)",
)

TWO_LINK_SINGULAR = Scenario(
    name="two_link_singular",
    env_id="drrac_gym/TwoLink-v0",
    reset_options={"ee0": (0.0, 0.5)},
    target=(0.0, 1.0),
    duration=2.0,
    description="two-link, tip (0, 0.5) → target (0, 1), the singular point (Fig. 5)",
)


def scenario_steps(
    scenario: Scenario, controller: str, duration: float | None = None, **env_kwargs: Any
) -> Iterator[tuple[gym.Env, dict[str, Any]]]:
    """Step through ``scenario`` under ``controller`` for ``duration`` s (default: the
    scenario's), commanding its target at every tick: yields ``(env, info)`` after the reset and
    after every step, and stops early on truncation. Extra ``env_kwargs`` override the
    scenario's (e.g. ``render_mode``). The env is closed when the generator ends or is closed."""
    kwargs = {**scenario.env_kwargs, **env_kwargs, "controller": controller}
    # (max_episode_steps=None would keep the registered limit: lift it, the duration rules.)
    env = gym.make(scenario.env_id, max_episode_steps=2**62, **kwargs)
    try:
        base = env.unwrapped
        if scenario.limit_scale != 1.0:
            base.model.actuator_ctrlrange[:] *= scenario.limit_scale
            base.controller = ArmController(base.model, base.data, base.controller.site,
                                            **base.controller.settings)
            base.tick_loop = TickLoop(base.controller, base.ticks_per_step)
        _, info = env.reset(
            seed=0, options={**scenario.reset_options, "goal": np.asarray(scenario.target)}
        )
        yield env, info
        action = base.action_from_target(np.asarray(scenario.target))
        steps = max(1, round((scenario.duration if duration is None else duration) / base.dt))
        for _ in range(steps):
            _, _, terminated, truncated, info = env.step(action)
            yield env, info
            if terminated or truncated:
                break
    finally:
        env.close()


def run_scenario(
    scenario: Scenario, controller: str, duration: float | None = None, **env_kwargs: Any
) -> ScenarioRun:
    """Run ``scenario`` under ``controller`` (see :func:`scenario_steps`) and collect its trace."""
    ticks = []
    for env, info in scenario_steps(scenario, controller, duration, **env_kwargs):
        if "ticks" in info:
            ticks.append(info["ticks"])
    return ScenarioRun(scenario, controller, concatenate_ticks(ticks), info,
                       env.unwrapped.control_period)


# ---------------------------------------------------------------------------- PUMA 560 (section 5)
def _puma_scenarios() -> dict[str, Scenario]:
    start = tuple(paper_to_base((-0.1, 0.2, 0.8)))
    branch = ("right", "up", "flip")
    # Experiment 1's target needs q1 = ±180° on the right arm, outside joint 1's ±160°: only the
    # left arm (q1 = −90° there) reaches it without crossing the singular circle. See PUMA_EXP1.
    left_arm = ("left", "up", "noflip")
    exp1_target = tuple(paper_to_base((0.15, -0.15, 0.8)))
    paper = {"max_speed": 0.1}  # K_P 64, K_D 16, Δt 3 ms, Lin–Wu ρ are the env defaults
    # The paper allows four orientation errors e_o = f(θ) u and does not say which its
    # experiments used: experiment 3 runs under the v0 pose env's default sin(θ/2) (e_o ≈ θu/2
    # near zero: the orientation rows at K_P/2) and, as a check, under θ (the stated K_P).
    sin_half = {**paper, "orientation_error": "sin_half"}
    theta = {**paper, "orientation_error": "theta"}
    T_qr = fk(QR)
    qr_pose = tuple(np.r_[T_qr[:3, 3], mat_to_quat(T_qr[:3, :3])])
    exp3 = Scenario(
        name="puma_exp3",
        env_id="drrac_gym/Puma560Pose-v0",
        reset_options={"ee0": start + (1.0, 0.0, 0.0, 0.0), "branch": branch},
        target=qr_pose,
        duration=6.0,
        env_kwargs=sin_half,
        description="PUMA exp. 3: pose target = wrist centre and flange orientation of qr "
        "(q5 = 0, wrist singular); e_o = sin(θ/2) u",
    )
    return {
        "PUMA_EXP1": Scenario(
            name="puma_exp1",
            env_id="drrac_gym/Puma560Position-v0",
            reset_options={"ee0": start, "branch": left_arm},
            target=exp1_target,
            duration=12.0,
            env_kwargs=paper,
            description="PUMA exp. 1: wrist centre paper (−0.1, 0.2, 0.8) → (0.15, −0.15, 0.8), "
            "the straight path crosses the unreachable cylinder (left arm)",
        ),
        "PUMA_EXP1_RIGHT_ARM": Scenario(
            name="puma_exp1_right_arm",
            env_id="drrac_gym/Puma560Position-v0",
            reset_options={"ee0": start, "branch": branch},
            target=exp1_target,
            duration=12.0,
            env_kwargs=paper,
            description="beyond the paper: PUMA exp. 1 from the right arm, where the target needs "
            "q1 = ±180° (joint 1 stops at ±160°)",
        ),
        "PUMA_EXP2": Scenario(
            name="puma_exp2",
            env_id="drrac_gym/Puma560Position-v0",
            reset_options={"ee0": start, "branch": branch},
            target=tuple(paper_to_base((-0.05, 0.05, 0.8))),
            duration=12.0,
            env_kwargs=paper,
            description="PUMA exp. 2: target paper (−0.05, 0.05, 0.8), inside the unreachable "
            "cylinder",
        ),
        "PUMA_EXP3": exp3,
        "PUMA_EXP3_THETA": replace(
            exp3, name="puma_exp3_theta", env_kwargs=theta,
            description="PUMA exp. 3 with e_o = θ u (orientation rows at the stated K_P 64)",
        ),
        "PUMA_ONE_SAMPLE": Scenario(
            name="puma_one_sample",
            env_id="drrac_gym/Puma560Pose-v0",
            reset_options={"q0": tuple(QR), "qd0": (0.0, 0.0, 0.0, 0.05, 0.0, 0.0)},
            target=qr_pose,
            duration=0.045,
            env_kwargs=sin_half,
            description="PUMA one-sample removal (eq. 27): at qr with q̇4 = 0.05 rad/s, target qr",
        ),
    }


_PUMA = _puma_scenarios()
#: The paper's PUMA 560 experiments 1–3 (paper frame mapped with ``paper_to_base``; V_max 0.1 m/s).
#: All start at the wrist centre paper (−0.1, 0.2, 0.8); the paper does not give the arm
#: configuration. Experiments 2 and 3 start on the "right, up, flip" branch,
#: q ≈ (−21.3°, 97.3°, −125.3°, 0, 28.0°, 21.3°), the side of experiment 3's target ``qr``.
#: Experiment 1 starts on the "left, up, noflip" branch, q ≈ (74.4°, 82.7°, −49.3°, 0, −33.4°,
#: −74.4°): on the right arm its target's only solution is q1 = ±180°, outside joint 1's ±160°
#: range (Craig's PUMA 560 has the same range), so from there it is reachable only by crossing
#: the singular circle onto the left arm (``PUMA_EXP1_RIGHT_ARM`` shows what happens then).
#: Orientation: experiments 1 and 2 run the position env (the wrist centre only, joints 4–6 held);
#: experiment 3 and the one-sample run state the pose env's ``orientation_error`` in their
#: ``env_kwargs``: ``"sin_half"`` (e_o = sin(θ/2) u, the v0 default), and ``PUMA_EXP3_THETA``
#: repeats experiment 3 under ``"theta"`` (e_o = θ u).
PUMA_EXP1: Scenario = _PUMA["PUMA_EXP1"]
PUMA_EXP2: Scenario = _PUMA["PUMA_EXP2"]
PUMA_EXP3: Scenario = _PUMA["PUMA_EXP3"]
#: Experiment 3 under the orientation error e_o = θ u instead of the v0 default sin(θ/2) u.
PUMA_EXP3_THETA: Scenario = _PUMA["PUMA_EXP3_THETA"]
#: Beyond the paper: experiment 1 from the right arm. DARAC's slide goes the long way round and
#: jams joint 1 at −160°; DRRAC crosses the singular circle once onto the left arm and converges.
PUMA_EXP1_RIGHT_ARM: Scenario = _PUMA["PUMA_EXP1_RIGHT_ARM"]
#: Beyond the paper (eq. 27): DRRAC removes the null-direction joint rate in one sample.
PUMA_ONE_SAMPLE: Scenario = _PUMA["PUMA_ONE_SAMPLE"]
PUMA_SCENARIOS: tuple[Scenario, ...] = (
    PUMA_EXP1, PUMA_EXP1_RIGHT_ARM, PUMA_EXP2, PUMA_EXP3, PUMA_EXP3_THETA, PUMA_ONE_SAMPLE
)


# ------------------------------------------------------------- Franka Emika Panda (beyond the paper)
def _panda_scenarios() -> dict[str, Scenario]:
    position, rotation = ee_pose(QREADY)
    down = tuple(mat_to_quat(rotation))
    position_jacobian = jacobian(QREADY)[:3]
    projector = np.eye(7) - np.linalg.pinv(position_jacobian) @ position_jacobian
    swivel = projector[:, 2] / np.linalg.norm(projector[:, 2])
    return {
        "PANDA_POSE_BOUNDARY": Scenario(
            name="panda_pose_boundary",
            env_id="drrac_gym/PandaPose-v1",
            reset_options={"q0": tuple(QREADY)},
            target=(1.0, 0.0, 0.4) + down,
            duration=5.0,
            description="Panda pose: ready pose → flange at (1, 0, 0.4) m pointing down, 0.14 m "
            "beyond the reach",
        ),
        "PANDA_NULLSPACE_DRIFT": Scenario(
            name="panda_nullspace_drift",
            env_id="drrac_gym/PandaPosition-v1",
            reset_options={"q0": tuple(QREADY), "qd0": tuple(swivel)},
            target=tuple(position),
            duration=1.5,
            env_kwargs={"ticks_per_step": 10},
            description="Panda position: at the ready pose with 1 rad/s of null-space joint "
            "velocity, holding the flange's position",
        ),
    }


_PANDA = _panda_scenarios()
#: Beyond the paper, on ``PandaPose-v1`` (v1 physics at the env's defaults): from Franka's ready
#: pose ``QREADY`` to a pose target whose position (1, 0, 0.4) m lies 0.14 m outside the
#: reachable set, with the ready pose's orientation (flange z axis pointing down). The pose
#: workspace's boundary there is a singularity, not a joint limit: DRRAC comes to rest with the
#: elbow stretched (q4 ≈ −0.47 rad, where shoulder, elbow and wrist line up past the 0.0825 m
#: offsets; σ_min of the 6 × 7 Jacobian ≈ 0), every joint > 0.3 rad inside its range.
PANDA_POSE_BOUNDARY: Scenario = _PANDA["PANDA_POSE_BOUNDARY"]
#: Beyond the paper, on ``PandaPosition-v1``: at ``QREADY`` with the unit null-space joint
#: velocity ``qd0`` = N e₃ / ‖N e₃‖ (N = I − J⁺J of the 3 × 7 position Jacobian there, e₃ a
#: unit rate of joint 3 alone: joints 1, 3 and 5 turn at −0.73, 0.63 and −0.26 rad/s), the
#: flange's position as target, for 1.5 s (10 ticks per step, so 50 steps of 30 ms).
PANDA_NULLSPACE_DRIFT: Scenario = _PANDA["PANDA_NULLSPACE_DRIFT"]


def puma_experiment_summary() -> list[str]:
    """One line of measured numbers per PUMA scenario and law (``python -m drrac_gym.scenarios``)."""
    ws, lines = Puma560WristWorkspace(), []
    for sc in PUMA_SCENARIOS:
        for law in ("darac", "drrac"):
            run = run_scenario(sc, law)
            tr, goal = run.trace, np.asarray(sc.target[:3])
            m = episode_metrics(tr, goal, ws.distance(goal), control_period=run.control_period)
            low = tr["sigma_min"] < 0.01
            limit = tr["joint_limit"].any(axis=1)
            lines.append(
                f"{sc.name:19s} {law:5s} t(σ<0.01)="
                f"{tr['time'][np.argmax(low)] if low.any() else float('nan'):.3f}s "
                f"fluct={m['fluctuation_count']} final_err={run.error[-1]:.2e}m "
                f"final_ee(paper)={np.round(base_to_paper(tr['ee'][-1]), 4).tolist()} "
                f"settle={m['settling_time']} limit_t="
                f"{tr['time'][np.argmax(limit)] if limit.any() else None} "
                f"q5={tr['qpos'][-1, 4]:.4f} qd4,qd6={tr['qvel'][-1, 3]:.4f},{tr['qvel'][-1, 5]:.4f} "
                f"|v_min·qd|[0,1]={tr['degenerate_speed'][0]:.2e},{tr['degenerate_speed'][min(1, len(low) - 1)]:.2e}"
            )
    return lines


if __name__ == "__main__":
    print("\n".join(puma_experiment_summary()))
