"""PandaPosition-v1 and PandaPose-v1: the Gymnasium contract, v1 physics, redundancy (DARAC
keeps a null-space velocity, DRRAC removes it), the posture task, goals and baselines."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from drrac_gym.baselines import DetourPolicy, GoalPolicy, ProjectedGoalPolicy
from drrac_gym.control.rotations import mat_to_quat
from drrac_gym.envs.arm_env import CONTROLLERS
from drrac_gym.robots.panda.kinematics import ee_pose, jacobian
from drrac_gym.robots.panda.params import QLIM, QREADY
from drrac_gym.wrappers import EpisodeMetrics

POSITION, POSE = "drrac_gym/PandaPosition-v1", "drrac_gym/PandaPose-v1"
ENVS = (POSITION, POSE)


def null_velocity(q, rows=3):
    """A unit joint velocity (rad/s) in the null space of the task Jacobian at q."""
    return np.linalg.svd(jacobian(q)[:rows])[2][-1]


@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_passes_the_gymnasium_checker(make_env, env_id, controller):
    check_env(make_env(env_id, controller=controller).unwrapped, skip_render_check=True)


@pytest.mark.lab
@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_passes_the_sb3_checker(make_env, sb3_check_env, env_id, controller):
    sb3_check_env(make_env(env_id, controller=controller).unwrapped, warn=False)


@pytest.mark.parametrize("env_id, obs_size, action_size", [(POSITION, 31, 3), (POSE, 42, 6)])
def test_spaces_and_frame(make_env, env_id, obs_size, action_size):
    env = make_env(env_id)
    assert env.observation_space.shape == (obs_size,)
    assert env.action_space.shape == (action_size,)
    assert env.spec.max_episode_steps == 100
    q = QREADY + 0.1
    obs, info = env.reset(seed=0, options={"q0": q})
    p, r = ee_pose(q)
    np.testing.assert_allclose(info["ee"], p, atol=1e-12)
    np.testing.assert_allclose(obs[21:24], p, atol=1e-6)
    np.testing.assert_allclose(obs[:7], np.cos(q), atol=1e-7)
    if env_id == POSE:
        np.testing.assert_allclose(info["ee_quat"], mat_to_quat(r), atol=1e-12)


@pytest.mark.parametrize("env_id", ENVS)
def test_v1_physics_torque_limits_and_default_speed_limit(make_env, env_id):
    env = make_env(env_id, max_speed=None)
    assert make_env(env_id).unwrapped.controller.max_speed == 0.5
    env.reset(seed=3)
    limit = env.unwrapped.model.actuator_ctrlrange[:, 1]
    rng = np.random.default_rng(0)
    saturated = 0
    for _ in range(10):
        ticks = env.step(rng.uniform(-1, 1, env.action_space.shape))[4]["ticks"]
        assert np.all(np.abs(ticks["torque"]) <= limit)
        saturated += int(ticks["saturated"].sum())
    assert saturated > 0


def test_ee_offset_moves_the_controlled_point(make_env):
    env = make_env(POSITION, ee_offset=0.1)
    _, info = env.reset(seed=0, options={"q0": QREADY})
    np.testing.assert_allclose(info["ee"], ee_pose(QREADY, 0.1)[0], atol=1e-12)
    assert env.unwrapped.workspace.ee_offset == 0.1


@pytest.mark.parametrize("env_id", ENVS)
def test_starts_are_inside_the_limits_and_off_singularities(make_env, env_id):
    env = make_env(env_id)
    rows = 6 if env_id == POSE else 3
    for seed in range(5):
        _, info = env.reset(seed=seed)
        q = env.unwrapped.data.qpos
        assert np.all(q > QLIM[:, 0] + np.deg2rad(10) - 1e-12)
        assert np.all(q < QLIM[:, 1] - np.deg2rad(10) + 1e-12)
        assert np.linalg.svd(jacobian(q)[:rows], compute_uv=False)[-1] >= 0.05


def hold(env_id, controller, seconds=1.5, **kwargs):
    """Start at Franka's ready pose with a unit null-space joint velocity, command its own
    position for ``seconds``; returns the episode metrics and the final joint angles."""
    steps = 50
    env = EpisodeMetrics(gym.make(env_id, controller=controller, ticks_per_step=10,
                                  max_episode_steps=steps, **kwargs))
    assert steps * env.unwrapped.dt == pytest.approx(seconds)
    goal = ee_pose(QREADY)[0]
    env.reset(seed=0, options={"q0": QREADY, "qd0": null_velocity(QREADY), "goal": goal})
    action = env.unwrapped.action_from_target(goal)
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(action)
    assert truncated and not terminated and info["distance"] < 1e-4
    q = env.unwrapped.data.qpos.copy()
    env.close()
    return info["episode_metrics"], q


def test_drrac_removes_a_null_space_velocity_and_darac_keeps_it():
    """The 4-dim null space of the 3 × 7 position Jacobian: DRRAC's rate term (eq. 26) removes
    the velocity in one period (self-motion about Δt = 3 ms of 1 rad/s, plus the task's
    correction), DARAC commands no null-space acceleration, so the arm drifts at 1 rad/s."""
    drrac, _ = hold(POSITION, "drrac")
    darac, q = hold(POSITION, "darac")
    assert drrac["self_motion"] < 0.02
    assert darac["self_motion"] > 0.3
    assert np.linalg.norm(q - QREADY) > 0.3
    assert not drrac["numerical_failure"] and not darac["numerical_failure"]


@pytest.mark.parametrize("controller", ["darac", "drrac"])
def test_the_posture_task_returns_the_arm_to_q_rest_without_moving_the_end_effector(controller):
    kwargs = {"nullspace_kp": 300.0, "nullspace_kd": 35.0, "q_rest": QREADY}
    metrics, q = hold(POSITION, controller, **kwargs)
    assert np.linalg.norm(q - QREADY) < 0.01
    free, _ = hold(POSITION, "darac")
    assert metrics["self_motion"] < 0.2 * free["self_motion"]


def test_the_posture_term_lies_in_the_null_space():
    """Eq. (P): J N (...) = 0, and N (...) is the projection of the PD onto the null space."""
    from drrac_gym.control.nullspace import nullspace_acceleration

    rng = np.random.default_rng(0)
    for rows in (3, 6):
        q, qd, rest = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
        J = jacobian(q)[:rows]
        Vt = np.linalg.svd(J)[2]
        term = nullspace_acceleration(Vt[None], rows, q[None], qd[None], rest, 7.0, 2.0)[0]
        np.testing.assert_allclose(J @ term, 0.0, atol=1e-12)
        projector = np.eye(7) - np.linalg.pinv(J) @ J
        np.testing.assert_allclose(term, projector @ (7.0 * (rest - q) - 2.0 * qd), atol=1e-12)


@pytest.mark.parametrize("env_id", ENVS)
def test_posture_runs_the_law_in_numpy_and_the_batch_equals_the_single_env(env_id):
    kwargs = {"nullspace_kp": 100.0, "nullspace_kd": 20.0}
    assert gym.make(env_id).unwrapped.tick_loop.compiled  # the paper's law: compiled
    single = gym.make(env_id, **kwargs)
    assert not single.unwrapped.tick_loop.compiled
    venv = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", **kwargs)
    assert not venv.tick_loop.compiled
    obs, _ = venv.reset(seed=4)
    o, _ = single.reset(seed=5)
    np.testing.assert_array_equal(obs[1], o)
    rng = np.random.default_rng(0)
    for _ in range(5):
        a = rng.uniform(-1, 1, (2, *single.action_space.shape))
        assert venv.step(a)[0][1].tobytes() == single.step(a[1])[0].tobytes()
    venv.close()
    single.close()


@pytest.mark.parametrize("env_id", ENVS)
def test_compiled_law_equals_the_numpy_law(env_id):
    """Without the posture task the step runs in the compiled kernel; the NumPy reference gives
    the same ticks to round-off."""
    from drrac_gym.control import TickLoop

    compiled, reference = gym.make(env_id).unwrapped, gym.make(env_id).unwrapped
    reference.tick_loop = TickLoop(reference.controller, reference.ticks_per_step, compiled=False)
    for env in (compiled, reference):
        env.reset(seed=2, options={"qd0": null_velocity(QREADY)})
    rng = np.random.default_rng(1)
    for _ in range(4):
        a = rng.uniform(-1, 1, compiled.action_space.shape)
        ta, tb = compiled.step(a)[4]["ticks"], reference.step(a)[4]["ticks"]
        np.testing.assert_allclose(ta["qpos"], tb["qpos"], atol=1e-9)
        np.testing.assert_allclose(ta["torque"], tb["torque"], atol=1e-6)


@pytest.mark.parametrize("kwargs, match", [
    ({"nullspace_kp": -1.0}, "nullspace_kp"), ({"nullspace_kd": float("nan")}, "nullspace_kd"),
    ({"nullspace_kp": 1.0, "q_rest": [0.0] * 6}, "q_rest"), ({"ee_offset": 2.0}, "ee_offset"),
])
@pytest.mark.parametrize("env_id", ENVS)
def test_bad_arguments_name_the_parameter(env_id, kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(env_id, **kwargs)


def test_ee0_is_solved_from_the_branch(make_env):
    env = make_env(POSE)
    target = np.r_[ee_pose(QREADY + 0.2)[0], mat_to_quat(ee_pose(QREADY + 0.2)[1])]
    _, info = env.reset(seed=0, options={"ee0": target, "branch": QREADY})
    np.testing.assert_allclose(info["ee"], target[:3], atol=1e-8)
    with pytest.raises(ValueError, match="branch"):
        env.reset(options={"ee0": target, "branch": [0.0] * 3})


@pytest.mark.parametrize("env_id", ENVS)
def test_reachable_goals_are_reached_by_the_goal_policy(make_env, env_id):
    """Goals on the start's branch: commanded straight, the arm gets there within the limits."""
    env = make_env(env_id, unreachable_fraction=0.0)
    policy = GoalPolicy(env)
    reached = 0
    for seed in range(4):
        obs, _ = env.reset(seed=100 + seed)
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(policy.predict(obs)[0])
            done = terminated or truncated
        assert not info["numerical_failure"]
        reached += info["distance"] < 0.005
    assert reached >= 3


@pytest.mark.parametrize("policy", [GoalPolicy, ProjectedGoalPolicy, DetourPolicy])
@pytest.mark.parametrize("env_id", ENVS)
def test_scripted_baselines_run_without_numerical_failure(make_env, env_id, policy):
    env = make_env(env_id)
    pi = policy(env)
    obs, _ = env.reset(seed=7)
    for _ in range(30):
        obs, _, terminated, _, info = env.step(pi.predict(obs)[0])
        assert not terminated and not info["numerical_failure"]


@pytest.mark.parametrize("env_id", ENVS)
def test_renders_a_frame(make_env, env_id):
    env = make_env(env_id, render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and len(np.unique(frame.reshape(-1, 3), axis=0)) > 10
