"""The physically grounded v1 envs: torques saturate at the motors' limits, default speed limits,
joint-limit-aware goals."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import drrac_gym  # noqa: F401  (registers the envs)
from drrac_gym.envs.arm_env import CONTROLLERS

V1 = ["drrac_gym/TwoLink-v1", "drrac_gym/Puma560Position-v1", "drrac_gym/Puma560Pose-v1"]
SPEED = {"drrac_gym/TwoLink-v1": 1.0, "drrac_gym/Puma560Position-v1": 0.5,
         "drrac_gym/Puma560Pose-v1": 0.5}


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("env_id", V1)
def test_applied_torque_is_within_the_motor_limits(env_id, controller):
    env = gym.make(env_id, controller=controller, max_speed=None)  # as hard as it gets
    env.reset(seed=3)
    model = env.unwrapped.model
    limit = model.actuator_ctrlrange[:, 1]
    rng = np.random.default_rng(0)
    saturated = 0
    for _ in range(15):
        info = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))[4]
        ticks = info["ticks"]
        assert np.all(np.abs(ticks["torque"]) <= limit)
        np.testing.assert_allclose(np.abs(ticks["torque"][ticks["saturated"]]),
                                   np.broadcast_to(limit, ticks["saturated"].shape)[ticks["saturated"]],
                                   rtol=1e-12)
        saturated += int(ticks["saturated"].sum())
        # MuJoCo applies the clamped control: the actuator force is within the limits too.
        assert np.all(np.abs(env.unwrapped.data.actuator_force) <= limit + 1e-12)
    assert saturated > 0  # full-box targets without a speed limit exceed these motors
    env.close()


@pytest.mark.parametrize("env_id", V1)
def test_v1_has_a_default_speed_limit_and_v0_none(env_id):
    assert gym.make(env_id).unwrapped.controller.max_speed == SPEED[env_id]
    assert gym.make(env_id, max_speed=None).unwrapped.controller.max_speed is None
    v0 = gym.make(env_id.replace("-v1", "-v0")).unwrapped
    assert v0.controller.max_speed is None
    assert v0.model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_CLAMPCTRL)
    assert "saturated" not in v0.step(v0.action_space.sample())[4]["ticks"] if v0.reset(seed=0) else True


@pytest.mark.parametrize("env_id", ["drrac_gym/Puma560Position-v1", "drrac_gym/Puma560Pose-v1"])
def test_puma_v1_goals_are_reached_on_the_start_branch_within_the_limits(env_id):
    from drrac_gym.robots.puma560 import Puma560Robot

    env = gym.make(env_id)
    for seed in range(8):
        _, info = env.reset(seed=seed)
        q0 = env.unwrapped.data.qpos.copy()
        assert Puma560Robot._within_limits_on_the_way(q0, info["goal"][:3])
        if env_id.endswith("Pose-v1"):
            assert env.unwrapped.robot.accepts_orientation(q0, info["goal"][:3], info["goal"][3:])
        reachable = env.unwrapped.workspace.contains(info["goal"][:3])
        assert (info["optimal_distance"] == 0.0) == reachable


def test_puma_v1_goal_policy_end_point_is_inside_the_joint_limits():
    """Where ``goal`` ends, 1 mm inside the kinematic set at the goal's nearest point, joints 1–3
    on the start's branch are 5° inside their limits (a stretched arm with joint 2 at its stop
    would otherwise be the task's doing, not the controller's)."""
    from drrac_gym.robots import puma560 as kin
    from drrac_gym.robots.puma560 import QLIM, branch_of
    from drrac_gym.robots.puma560 import robot as pr

    env = gym.make("drrac_gym/Puma560Position-v1", unreachable_fraction=1.0)
    for seed in range(12):
        _, info = env.reset(seed=seed)
        q0 = env.unwrapped.data.qpos.copy()
        end = pr._WORKSPACE.project_inside(info["goal"][:3], pr.GOAL_BOUNDARY)
        q = kin.ik_wrist_centre(end, *branch_of(q0))
        lo, hi = QLIM[:3, 0] + pr.GOAL_LIMIT_MARGIN, QLIM[:3, 1] - pr.GOAL_LIMIT_MARGIN
        wrapped = lo + np.mod(q - lo, 2 * np.pi)  # the turn of joint 1 nearest the limits' range
        assert np.all(wrapped <= hi + 1e-9), (seed, np.rad2deg(q))


def test_pose_v1_orientation_rows_run_at_the_stated_gains_by_default():
    """v1 defaults to e_o = θu (see test_puma560_env's step-response test); v0 keeps sin(θ/2)."""
    assert gym.make("drrac_gym/Puma560Pose-v1").unwrapped.task.space.form == "theta"
    assert gym.make("drrac_gym/Puma560Pose-v0").unwrapped.task.space.form == "sin_half"


@pytest.mark.parametrize("seed", [5058, 5218, 5238])
def test_pose_v1_goal_orientation_is_accepted_even_where_its_first_position_admits_none(seed):
    """From these starts the first goal position drawn admits almost no orientation that keeps
    the wrist inside its limits on the way; the goal is then drawn again, not taken as it is."""
    env = gym.make("drrac_gym/Puma560Pose-v1")
    _, info = env.reset(seed=seed)
    q0 = env.unwrapped.data.qpos.copy()
    assert env.unwrapped.robot.accepts_orientation(q0, info["goal"][:3], info["goal"][3:])
    env.close()
