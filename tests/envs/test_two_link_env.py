"""TwoLink-v0: the Gymnasium contract, the two-rate loop, bad input and the paper's behaviour."""

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from drrac_gym.control import LinWuDamping
from drrac_gym.envs.arm_env import CONTROLLERS

ENV_ID = "drrac_gym/TwoLink-v0"
STEP_INFO = {"ee", "goal", "target", "sigma", "rho", "distance", "optimal_distance", "is_success",
             "numerical_failure", "action_clipped", "mujoco_warnings", "ticks"}
TICK_KEYS = {"time", "ee", "qpos", "qvel", "sigma_min", "degenerate_speed", "torque"}


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_passes_the_gymnasium_checker(make_env, controller):
    check_env(make_env(controller=controller).unwrapped, skip_render_check=True)


@pytest.mark.lab
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_passes_the_sb3_checker(make_env, sb3_check_env, controller):
    sb3_check_env(make_env(controller=controller).unwrapped, warn=False)


def test_info_keys_and_types_follow_the_contract(make_env):
    env = make_env()
    obs, info = env.reset(seed=3)
    assert set(info) == STEP_INFO - {"ticks"}
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert set(info) >= STEP_INFO
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert type(info["numerical_failure"]) is bool and type(info["action_clipped"]) is bool
    assert obs.dtype == np.float32 and obs.shape == env.observation_space.shape
    ticks = info["ticks"]
    assert set(ticks) >= TICK_KEYS
    assert all(len(v) == env.unwrapped.ticks_per_step for v in ticks.values())
    assert ticks["ee"].shape == (10, 2) and ticks["torque"].shape == (10, 2)
    np.testing.assert_allclose(np.diff(ticks["time"]), 0.005)
    assert np.all(np.diff(info["sigma"]) <= 0.0)
    reward_terms = sum(v for k, v in info.items() if k.startswith("reward_"))
    assert reward == pytest.approx(reward_terms)
    assert info["reward_distance"] == pytest.approx(-(info["distance"] - info["optimal_distance"]))


def test_same_seed_gives_identical_rollouts_and_pickling_keeps_that(make_env, rollout, assert_same):
    env = make_env()
    first = rollout(env, seed=7)
    assert_same(first, rollout(env, seed=7))
    clone = pickle.loads(pickle.dumps(env))
    assert_same(first, rollout(clone, seed=7))
    clone.close()
    assert not np.array_equal(first[0], rollout(env, seed=8)[0])


def test_observation_layout(make_env):
    env = make_env()
    obs, info = env.reset(seed=0, options={"q0": [0.3, -1.1], "qd0": [0.5, 0.25], "goal": [0.2, 1.4]})
    q = np.array([0.3, -1.1])
    np.testing.assert_allclose(obs[:4], np.r_[np.cos(q), np.sin(q)], rtol=1e-6)
    np.testing.assert_allclose(obs[4:6], [0.5, 0.25])
    np.testing.assert_allclose(obs[6:8], info["ee"], rtol=1e-6)
    np.testing.assert_allclose(obs[8:10], [0.2, 1.4], rtol=1e-6)
    np.testing.assert_allclose(obs[10:12], [0.2, 1.4] - info["ee"], rtol=1e-5, atol=1e-7)
    assert obs[12] == pytest.approx(info["sigma"][-1], rel=1e-6)
    assert info["optimal_distance"] == pytest.approx(np.hypot(0.2, 1.4) - 1.0)


def test_ee0_option_solves_inverse_kinematics_on_the_chosen_branch(make_env):
    env = make_env()
    for branch in (1, -1):
        _, info = env.reset(seed=0, options={"ee0": [0.3, 0.6], "branch": branch})
        np.testing.assert_allclose(info["ee"], [0.3, 0.6], atol=1e-12)
        assert np.sign(env.unwrapped.data.qpos[1]) == branch


def test_ideal_computed_torque_gives_the_commanded_acceleration_over_the_tick(make_env):
    """torque_hold="physics": q̈ = q̈* holds over the whole tick, so q̇ moves by exactly Δt q̈*."""
    env = make_env(ticks_per_step=2)
    env.reset(seed=0, options={"ee0": [0.2, 0.7], "goal": [0.5, 0.5]})
    ticks = env.step(env.unwrapped.action_from_target([0.5, 0.5]))[4]["ticks"]
    np.testing.assert_allclose(ticks["qvel"][1] - ticks["qvel"][0], 0.005 * ticks["qacc"][0], atol=1e-9)


def test_torque_hold_control_holds_the_torque_not_the_acceleration(make_env):
    env = make_env(ticks_per_step=2, torque_hold="control")
    env.reset(seed=0, options={"ee0": [0.2, 0.7], "goal": [0.5, 0.5]})
    ticks = env.step(env.unwrapped.action_from_target([0.5, 0.5]))[4]["ticks"]
    gap = np.abs(ticks["qvel"][1] - ticks["qvel"][0] - 0.005 * ticks["qacc"][0]).max()
    assert 1e-6 < gap < 0.1 * np.abs(0.005 * ticks["qacc"][0]).max()


@pytest.mark.parametrize("controller", ["drrac", "darac"])
@pytest.mark.parametrize("action_mode", ["absolute", "goal_offset", "delta"])
def test_a_reachable_target_is_reached(make_env, controller, action_mode):
    env = make_env(controller=controller, action_mode=action_mode, max_episode_steps=None)
    goal = np.array([-0.4, 0.5])
    env.reset(seed=0, options={"ee0": [0.6, 0.2], "goal": goal})
    for _ in range(40):
        action = env.unwrapped.action_from_target(
            np.clip(goal, env.unwrapped.target + [-0.05] * 2, env.unwrapped.target + [0.05] * 2)
            if action_mode == "delta" else goal
        )
        info = env.step(action)[4]
    assert info["distance"] < 1e-3
    np.testing.assert_allclose(info["target"], goal, atol=1e-6)


def test_action_outside_the_box_is_clipped_and_reported(make_env):
    env = make_env()
    env.reset(seed=0)
    info = env.step(np.array([3.0, -0.5]))[4]
    assert info["action_clipped"] and info["target"] == pytest.approx([1.3, -0.65])
    assert not env.step(np.array([0.5, -0.5]))[4]["action_clipped"]


def test_unreachable_fraction_controls_the_sampled_goals(make_env):
    env = make_env(unreachable_fraction=1.0)
    ws = env.unwrapped.workspace
    goals = [env.reset(seed=s)[1]["goal"] for s in range(200)]
    assert not any(ws.contains(g) for g in goals)
    assert any(np.hypot(*g) < 0.1 for g in goals) and any(np.hypot(*g) > 1.0 for g in goals)
    env = make_env(unreachable_fraction=0.0)
    assert all(ws.contains(env.reset(seed=s)[1]["goal"]) for s in range(50))
    starts = [env.reset(seed=s)[1]["sigma"][-1] for s in range(100)]
    assert min(starts) > 0.05


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"controler": "drrac"}, TypeError, "controler"),
        ({"controller": "pid"}, ValueError, "controller"),
        ({"kp": -1.0}, ValueError, "kp"),
        ({"kd": [20.0, 20.0, 20.0]}, ValueError, "kd"),
        ({"control_period": 0.0042}, ValueError, "control_period"),
        ({"physics_timestep": -0.001}, ValueError, "physics_timestep"),
        ({"ticks_per_step": 0}, ValueError, "ticks_per_step"),
        ({"torque_hold": "zoh"}, ValueError, "torque_hold"),
        ({"action_mode": "relative"}, ValueError, "action_mode"),
        ({"unreachable_fraction": 1.5}, ValueError, "unreachable_fraction"),
        ({"max_speed": 0.0}, ValueError, "max_speed"),
        ({"failure_penalty": -1.0}, ValueError, "failure_penalty"),
        ({"failure_penalty": float("nan")}, ValueError, "failure_penalty"),
        ({"damping": -0.1}, ValueError, "damping"),
        ({"damping": "lin-wu"}, TypeError, "damping"),
        ({"render_mode": "ascii"}, ValueError, "render_mode"),
        ({"kp": ["100", "100"]}, ValueError, "kp"),
        ({"ticks_per_step": 2.5}, TypeError, "ticks_per_step"),
        ({"control_period": 1.0, "physics_timestep": 5e-324}, ValueError, "physics_timestep"),
        ({"control_period": 1.0, "physics_timestep": 1e-6}, ValueError, "at most 10000 times"),
        ({"damping": LinWuDamping}, TypeError, "damping"),
        ({"damping": lambda sigma: None}, TypeError, "damping"),
        ({"damping": lambda sigma: -1.0}, ValueError, "damping"),
    ],
)
def test_bad_constructor_arguments_name_the_parameter(kwargs, error, match):
    with pytest.raises(error, match=match):
        gym.make(ENV_ID, **kwargs)


@pytest.mark.parametrize(
    "action, match",
    [([np.nan, 0.0], "finite"), ([np.inf, 0.0], "finite"), ([0.1, 0.2, 0.3], "shape"),
     (["a", "b"], "numeric"), (0.5, "shape"), (["0.5", "0.1"], "numeric"),
     ([True, False], "numeric"), ([10**400, 0], "numeric")],
)
def test_bad_actions_raise_and_leave_the_env_usable(make_env, action, match, rollout, assert_same):
    env, fresh = make_env(), make_env()
    expected = rollout(fresh, seed=5)
    env.reset(seed=5)
    with pytest.raises(ValueError, match=match):
        env.step(action)
    assert_same(expected, rollout(env, seed=5))


@pytest.mark.parametrize(
    "options, match",
    [({"q0": [0.0]}, "q0"), ({"q0": [np.nan, 0.0]}, "q0"), ({"qd0": [0.0, np.inf]}, "qd0"),
     ({"goal": [0.1, 0.2, 0.3]}, "goal"), ({"ee0": [0.0, 1.5]}, "ee0"), ({"ee0": "far"}, "ee0"),
     ({"target": [0.0, 0.5]}, "unknown"), ({"q0": [0.0, 1.0], "ee0": [0.0, 0.5]}, "exclusive"),
     ({"ee0": [0.0, 0.5], "branch": 2}, "branch"),
     ({"ee0": [0.0, 0.5], "branch": np.array([1, -1])}, "branch"),
     ({"qd0": [1e300, 0.0]}, "qd0"), ({"goal": [1e39, 0.0]}, "goal"), ({"q0": [True, False]}, "q0")],
)
def test_bad_reset_options_raise_and_leave_the_env_usable(make_env, options, match, rollout, assert_same):
    env, fresh = make_env(), make_env()
    expected = rollout(fresh, seed=5)
    env.reset(seed=5)
    env.step(env.action_space.sample())
    with pytest.raises(ValueError, match=match):
        env.reset(seed=9, options=options)
    assert_same(expected, rollout(env, seed=5))


def test_action_from_target_rejects_targets_outside_the_box(make_env):
    env = make_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="cannot be commanded"):
        env.unwrapped.action_from_target([2.0, 0.0])
    with pytest.raises(ValueError, match="target"):
        env.unwrapped.action_from_target([np.nan, 0.0])
