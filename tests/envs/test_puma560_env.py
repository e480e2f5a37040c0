"""Puma560Position-v0 and Puma560Pose-v0: the Gymnasium contract, IK starts, bad input, tracking."""

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from drrac_gym.control.rotations import mat_to_quat
from drrac_gym.envs.arm_env import CONTROLLERS
from drrac_gym.robots.puma560 import QLIM, QR, fk, flange_jacobian, paper_to_base, wrist_centre

POSITION, POSE = "drrac_gym/Puma560Position-v0", "drrac_gym/Puma560Pose-v0"
ENVS = (POSITION, POSE)
STEP_INFO = {"ee", "goal", "target", "sigma", "rho", "distance", "optimal_distance", "is_success",
             "numerical_failure", "action_clipped", "joint_limit_contacts", "mujoco_warnings", "ticks"}
TICK_KEYS = {"time", "ee", "qpos", "qvel", "sigma_min", "degenerate_speed", "torque", "joint_limit"}
PAPER_Q = np.deg2rad([-21.29, 97.30, -125.31, 0.0, 28.01, 21.29])
START = paper_to_base([-0.1, 0.2, 0.8])


def pose(q):
    T = fk(q)
    return np.r_[T[:3, 3], mat_to_quat(T[:3, :3])]


@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_passes_the_gymnasium_checker(make_env, env_id, controller):
    check_env(make_env(env_id, controller=controller).unwrapped, skip_render_check=True)


@pytest.mark.lab
@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_passes_the_sb3_checker(make_env, sb3_check_env, env_id, controller):
    sb3_check_env(make_env(env_id, controller=controller).unwrapped, warn=False)


@pytest.mark.parametrize("env_id", ENVS)
def test_info_and_ticks_follow_the_contract(make_env, env_id):
    env = make_env(env_id)
    pose_env = env_id == POSE
    extra = {"ee_quat", "orientation_error"} if pose_env else set()
    obs, info = env.reset(seed=3)
    assert set(info) == (STEP_INFO | extra) - {"ticks"}
    obs, reward, _terminated, _truncated, info = env.step(env.action_space.sample())
    assert set(info) >= STEP_INFO | extra
    assert type(reward) is float and type(info["joint_limit_contacts"]) is int
    assert obs.dtype == np.float32 and obs.shape == env.observation_space.shape
    assert env.observation_space.shape == ((39,) if pose_env else (28,))
    assert env.action_space.shape == ((6,) if pose_env else (3,))
    ticks = info["ticks"]
    assert set(ticks) >= TICK_KEYS | ({"ee_quat"} if pose_env else set())
    assert all(len(v) == 15 for v in ticks.values())
    assert ticks["ee"].shape == (15, 3) and ticks["torque"].shape == (15, 6)
    np.testing.assert_allclose(np.diff(ticks["time"]), 0.003)
    assert info["sigma"].shape == ((6,) if pose_env else (3,))
    assert env.spec.max_episode_steps == 100 and env.unwrapped.dt == pytest.approx(0.045)
    if pose_env:
        np.testing.assert_allclose(np.linalg.norm(ticks["ee_quat"], axis=1), 1.0)
        assert 0.0 <= info["orientation_error"] <= np.pi


@pytest.mark.parametrize("env_id", ENVS)
def test_same_seed_gives_identical_rollouts_and_pickling_keeps_that(make_env, env_id, rollout, assert_same):
    env = make_env(env_id)
    first = rollout(env, seed=7)
    assert_same(first, rollout(env, seed=7))
    clone = pickle.loads(pickle.dumps(env))
    assert_same(first, rollout(clone, seed=7))
    clone.close()
    assert not np.array_equal(first[0], rollout(env, seed=8)[0])


def test_observation_layout_and_frame(make_env):
    env = make_env(POSE)
    q = PAPER_Q
    goal = pose(QR)
    obs, info = env.reset(seed=0, options={"q0": q, "qd0": np.full(6, 0.1), "goal": goal})
    ee = wrist_centre(q)
    np.testing.assert_allclose(info["ee"], ee, atol=1e-12)  # DH frame {0}, not MuJoCo's world
    np.testing.assert_allclose(info["ee_quat"], pose(q)[3:], atol=1e-12)
    np.testing.assert_allclose(obs[:12], np.r_[np.cos(q), np.sin(q)], atol=1e-6)
    np.testing.assert_allclose(obs[12:18], 0.1, rtol=1e-6)
    np.testing.assert_allclose(obs[18:21], ee, atol=1e-6)
    np.testing.assert_allclose(obs[21:24], goal[:3], atol=1e-6)
    np.testing.assert_allclose(obs[27:31], info["ee_quat"], atol=1e-6)
    np.testing.assert_allclose(obs[31:35], goal[3:], atol=1e-6)
    assert np.linalg.norm(obs[35:38]) == pytest.approx(np.sin(info["orientation_error"] / 2), rel=1e-5)
    sigma = np.linalg.svd(flange_jacobian(q), compute_uv=False)
    np.testing.assert_allclose(info["sigma"], sigma, atol=1e-9)
    assert obs[38] == pytest.approx(sigma[-1], rel=1e-5)


def test_ee0_with_the_paper_branch_gives_the_paper_start(make_env):
    env = make_env(POSITION)
    env.reset(seed=0, options={"ee0": START, "branch": ("right", "up", "flip")})
    np.testing.assert_allclose(env.unwrapped.data.qpos, PAPER_Q, atol=2e-4)
    env.reset(seed=0, options={"ee0": START})  # the default branch is the paper's
    np.testing.assert_allclose(env.unwrapped.data.qpos, PAPER_Q, atol=2e-4)
    pose_env = make_env(POSE)
    _, info = pose_env.reset(seed=0, options={"ee0": np.r_[START, 1, 0, 0, 0], "branch": "right,up,flip"})
    np.testing.assert_allclose(pose_env.unwrapped.data.qpos, PAPER_Q, atol=2e-4)
    np.testing.assert_allclose(info["ee"], START, atol=1e-12)
    _, info = env.reset(seed=0, options={"ee0": START, "branch": "left,down"})
    np.testing.assert_allclose(info["ee"], START, atol=1e-12)


def test_sampled_starts_are_inside_the_limits_and_away_from_singularities(make_env):
    for env_id in ENVS:
        env = make_env(env_id, unreachable_fraction=0.0)
        for seed in range(30):
            _, info = env.reset(seed=seed)
            q = env.unwrapped.data.qpos
            assert np.all(q > QLIM[:, 0]) and np.all(q < QLIM[:, 1])
            assert info["sigma"][-1] >= 0.05
            assert env.unwrapped.workspace.contains(info["goal"][:3])


def test_unreachable_goals_cover_both_regions(make_env):
    env = make_env(POSITION, unreachable_fraction=1.0)
    ws = env.unwrapped.workspace
    goals = np.array([env.reset(seed=s)[1]["goal"] for s in range(200)])
    assert not any(ws.contains(g) for g in goals)
    radial = np.hypot(goals[:, 0], goals[:, 1])
    assert np.any(radial < ws.d3) and np.any(np.linalg.norm(goals, axis=1) > ws.R_out)
    assert np.all(np.abs(goals) <= 1.1)


def target_from_action(env, action):
    base = env.unwrapped
    return base.task.target_from_action(np.asarray(action, dtype=float), base.goal, base.target)


def test_action_box_covers_the_shell_and_the_cylinder(make_env):
    env = make_env(POSITION)
    env.reset(seed=0)
    ws = env.unwrapped.workspace
    for target in ([ws.R_out + 0.2, 0, 0], [0, 0, -ws.R_out - 0.2], [0, 0, 0.5]):
        a = env.unwrapped.action_from_target(target)
        np.testing.assert_allclose(target_from_action(env, a), target, atol=1e-6)


@pytest.mark.parametrize("action_mode", ["absolute", "goal_offset", "delta"])
def test_pose_action_round_trips_the_target(make_env, action_mode):
    env = make_env(POSE, action_mode=action_mode)
    start = pose(PAPER_Q)
    env.reset(seed=0, options={"q0": PAPER_Q, "goal": start})
    rng = np.random.default_rng(0)
    for _ in range(10):
        small = action_mode != "absolute"
        quat = mat_to_quat(fk(PAPER_Q + rng.uniform(-0.05, 0.05, 6) if small else
                              rng.uniform(QLIM[:, 0], QLIM[:, 1]))[:3, :3])
        target = np.r_[start[:3] + rng.uniform(-0.03, 0.03, 3), quat]
        if action_mode == "goal_offset":
            env.unwrapped.goal = np.r_[target[:3], start[3:]]
            env.unwrapped.action_reference = env.unwrapped.goal  # goal_offset: the goal
        a = env.unwrapped.action_from_target(target)
        back = target_from_action(env, a)
        np.testing.assert_allclose(back[:3], target[:3], atol=1e-6)
        assert abs(abs(float(back[3:] @ target[3:])) - 1.0) < 1e-9


@pytest.mark.parametrize("controller", ["drrac", "darac"])
def test_a_reachable_target_is_reached(make_env, controller):
    env = make_env(POSITION, controller=controller)
    goal = paper_to_base([0.3, 0.2, 0.5])
    env.reset(seed=0, options={"ee0": START, "goal": goal})
    for _ in range(40):
        info = env.step(env.unwrapped.action_from_target(goal))[4]
    assert info["distance"] < 1e-4 and info["joint_limit_contacts"] == 0
    # joints 4–6 held at their start by the joint PD
    np.testing.assert_allclose(env.unwrapped.data.qpos[3:], PAPER_Q[3:], atol=2e-4)
    pose_env = make_env(POSE, controller=controller)
    goal = pose(PAPER_Q + np.deg2rad([20, -10, 15, 10, 20, -30]))
    pose_env.reset(seed=0, options={"q0": PAPER_Q, "goal": goal})
    for _ in range(100):  # sin(θ/2) halves the orientation gain: the slow pole is ≈ 2.3 /s
        info = pose_env.step(pose_env.unwrapped.action_from_target(goal))[4]
    assert info["distance"] < 1e-4 and info["orientation_error"] < 1e-3


@pytest.mark.parametrize("form", ["theta", "tan_half", "sin", "sin_half"])
def test_every_orientation_error_form_reaches_the_orientation(make_env, form):
    env = make_env(POSE, orientation_error=form)
    goal = pose(PAPER_Q + np.deg2rad([0, 0, 0, 30, -10, 40]))
    env.reset(seed=0, options={"q0": PAPER_Q, "goal": goal})
    for _ in range(100):
        info = env.step(env.unwrapped.action_from_target(goal))[4]
    assert info["orientation_error"] < 1e-3


def test_joint_limit_contacts_are_counted(make_env):
    env = make_env(POSITION)
    q0 = PAPER_Q.copy()
    q0[0] = QLIM[0, 1] - 1e-3
    qd0 = np.zeros(6)
    qd0[0] = 2.0
    env.reset(seed=0, options={"q0": q0, "qd0": qd0})
    info = env.step(env.unwrapped.action_from_target(env.unwrapped.target))[4]
    assert info["joint_limit_contacts"] >= 1 and info["ticks"]["joint_limit"][:, 0].any()
    assert not info["ticks"]["joint_limit"][:, 1:].any()


@pytest.mark.parametrize(
    "env_id, kwargs, match",
    [(POSITION, {"kp": [64.0] * 6}, "kp"), (POSE, {"kd": [16.0] * 3}, "kd"),
     (POSE, {"orientation_error": "euler"}, "orientation_error"),
     (POSE, {"rotation_scale": -1.0}, "rotation_scale"), (POSITION, {"control_period": 0.0025}, "control_period")],
)
def test_bad_constructor_arguments_name_the_parameter(env_id, kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize(
    "env_id, options, match",
    [(POSITION, {"q0": [0.0] * 3}, "q0"), (POSITION, {"goal": [0.1, 0.2]}, "goal"),
     (POSE, {"goal": [0.1, 0.2, 0.3]}, "goal"), (POSE, {"goal": [0.3, 0.2, 0.5, 0, 0, 0, 0]}, "quaternion"),
     (POSITION, {"ee0": [0.0, 0.0, 0.5]}, "ee0"), (POSITION, {"ee0": [2.0, 0.0, 0.0]}, "ee0"),
     (POSITION, {"ee0": START, "branch": "right,sideways"}, "branch"),
     (POSITION, {"ee0": START, "branch": 3}, "branch"),
     (POSITION, {"ee0": START, "branch": ("right", "up", "noflip")}, "joint limits"),
     (POSE, {"ee0": START}, "ee0"), (POSE, {"qd0": [np.nan] * 6}, "qd0"),
     (POSITION, {"q0": QLIM[:, 1] + 0.1}, "joint limits")],
)
def test_bad_reset_options_raise_and_leave_the_env_usable(make_env, env_id, options, match, rollout, assert_same):
    env, fresh = make_env(env_id), make_env(env_id)
    expected = rollout(fresh, seed=5)
    env.reset(seed=5)
    with pytest.raises(ValueError, match=match):
        env.reset(seed=9, options=options)
    assert_same(expected, rollout(env, seed=5))


@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("action, match", [([np.nan] * 6, "finite|shape"), ([0.1, 0.2], "shape")])
def test_bad_actions_raise(make_env, env_id, action, match):
    env = make_env(env_id)
    env.reset(seed=0)
    n = env.action_space.shape[0]
    with pytest.raises(ValueError, match=match):
        env.step(action if len(action) != 6 else action[:n])


def test_workspace_project_inside_and_detour_waypoint():
    from drrac_gym.robots.puma560 import Puma560WristWorkspace

    ws = Puma560WristWorkspace()
    rng = np.random.default_rng(0)
    for x in rng.uniform(-1.1, 1.1, (300, 3)):
        p = ws.project_inside(x, 0.02)
        assert ws.contains(p) and np.hypot(p[0], p[1]) >= ws.d3 + 0.02 - 1e-12
        np.testing.assert_allclose(ws.project_inside(x, 0.0), ws.project(x), atol=2e-3)
        if ws.contains(x) and np.hypot(x[0], x[1]) > 0.2 and np.linalg.norm(x) < 0.8:
            np.testing.assert_allclose(p, x)
    with pytest.raises(ValueError, match="margin"):
        ws.project_inside([0.3, 0.0, 0.3], -0.1)
    start, goal = paper_to_base([-0.1, 0.2, 0.8]), paper_to_base([0.15, -0.15, 0.8])
    w = ws.detour_waypoint(start, goal, 0.03)
    assert w is not None and ws.contains(w) and np.hypot(w[0], w[1]) >= ws.d3 + 0.03 - 1e-9
    assert ws.detour_waypoint(start, paper_to_base([-0.3, 0.3, 0.7]), 0.03) is None


#: A configuration far from every singularity of the PUMA (σ_min of the 6 × 6 Jacobian > 0.1).
REGULAR_Q = np.array([0.3, 1.0, -2.2, 0.4, 0.9, 0.2])


def _step_response(form, position_step, rotation_step, q0=REGULAR_Q):
    """Normalised error (1 at the start) over 1.08 s of a small pose step from ``q0``."""
    from drrac_gym.control.rotations import quat_multiply, quaternion_angle, rotvec_to_quat

    env = gym.make(POSE, orientation_error=form)
    start = pose(q0)
    goal = np.r_[start[:3] + position_step, quat_multiply(rotvec_to_quat(rotation_step), start[3:])]
    _, info = env.reset(seed=0, options={"q0": q0, "goal": goal})
    assert info["sigma"][-1] > 0.1  # far from every singularity: the damping is off (ρ < 1e-5)
    action = env.unwrapped.action_from_target(goal)
    errors = []
    for _ in range(24):
        ticks = env.step(action)[4]["ticks"]
        errors.append(np.linalg.norm(ticks["ee"] - goal[:3], axis=1) if np.any(position_step)
                      else quaternion_angle(ticks["ee_quat"], goal[3:]))
    env.close()
    errors = np.concatenate(errors)
    return errors / errors[0]


def test_orientation_step_under_theta_has_the_position_rows_time_constant():
    """With e_o = θu (``"theta"``) a 0.01 rad orientation step decays as a 0.01 m position step
    under the same K_P 64, K_D 16 (critically damped, e(t) = e0 (1 + 8t) exp(−8t)), to within 1 %
    of the step; with ``"sin_half"`` (e_o ≈ θu/2: stiffness K_P/2, damping ratio 1.41) it is
    slower."""
    position = _step_response("theta", np.array([0.01, 0.0, 0.0]), np.zeros(3))
    theta = _step_response("theta", np.zeros(3), np.array([0.0, 0.0, 0.01]))
    sin_half = _step_response("sin_half", np.zeros(3), np.array([0.0, 0.0, 0.01]))
    np.testing.assert_allclose(theta, position, atol=0.01)
    t = 0.003 * np.arange(position.size)
    analytic = (1.0 + 8.0 * t) * np.exp(-8.0 * t)
    np.testing.assert_allclose(position, analytic / analytic[0], atol=0.02)
    assert np.max(sin_half - position) > 0.2
