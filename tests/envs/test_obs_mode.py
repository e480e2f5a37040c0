"""``obs_mode="dict"``: the goal-env observation and ``compute_reward`` (HER relabelling)."""

import warnings

import numpy as np
import pytest

from drrac_gym.envs import ENV_SPECS

ENVS = list(ENV_SPECS)


@pytest.mark.lab
@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("obs_mode", ["flat", "dict"])
def test_sb3_checker_passes_without_warnings(make_env, sb3_check_env, env_id, obs_mode):
    env = make_env(env_id, obs_mode=obs_mode)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env.unwrapped, warn=True)
    assert hasattr(env.unwrapped, "compute_reward") == (obs_mode == "dict")


@pytest.mark.parametrize("env_id", ENVS)
def test_dict_observation_holds_the_flat_observations_parts(make_env, env_id):
    flat, goal_env = make_env(env_id), make_env(env_id, obs_mode="dict")
    f, _ = flat.reset(seed=3)
    d, info = goal_env.reset(seed=3)
    n = goal_env.unwrapped.n_joints
    np.testing.assert_array_equal(d["observation"], np.r_[f[: 3 * n], f[-1:]])
    np.testing.assert_array_equal(d["achieved_goal"][: len(info["ee"])], info["ee"])
    np.testing.assert_array_equal(d["desired_goal"], info["goal"])
    assert goal_env.observation_space.contains(d)


def _rollout(env, goal, actions):
    """Seeded rollout from the same start with fixed actions and the given goal."""
    obs, _ = env.reset(seed=5, options={"goal": goal} if goal is not None else None)
    steps = []
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        steps.append((obs, reward, info))
        if terminated or truncated:
            break
    return steps


@pytest.mark.parametrize("env_id", ENVS)
@pytest.mark.parametrize("controller", ["darac", "drrac"])
def test_compute_reward_equals_the_step_reward_for_any_goal(make_env, env_id, controller):
    """In "absolute" action mode the motion does not depend on the goal, so re-running the same
    actions with another goal gives the reward HER's relabelling must reproduce: exactly."""
    env = make_env(env_id, obs_mode="dict", controller=controller, max_speed=None).unwrapped
    rng = np.random.default_rng(0)
    env.reset(seed=5)
    goal, q0 = env.goal.copy(), env.data.qpos.copy()
    # Mostly the goal itself (arrivals at the boundary under DARAC: degenerate-speed penalties),
    # then random targets (target-jump penalties).
    far = goal[: env.position_dim] * 1.3 / max(np.linalg.norm(goal[: env.position_dim]), 1e-9)
    push = env.action_from_target(
        np.r_[np.clip(far, env.target_low, env.target_high), goal[env.position_dim :]]
    )
    actions = [push] * 12 + list(rng.uniform(-1, 1, (8, *env.action_space.shape)))
    first = _rollout(env, None, actions)
    # Drawn for the episode's start (from the end state, which may press on a joint limit, a v1
    # goal can take its 1000 tries).
    other_goal = env.task.sample_goal(env.np_random, env.robot, env.unreachable_fraction, q0)
    second = _rollout(env, other_goal, actions)
    assert len(first) == len(second)
    achieved = np.array([obs["achieved_goal"] for obs, _, _ in first])
    infos = [info for _, _, info in first]
    for relabel, steps in ((goal, first), (other_goal, second)):
        rewards = np.array([reward for _, reward, _ in steps])
        desired = np.broadcast_to(relabel, achieved.shape)
        batch = env.compute_reward(achieved, desired, np.array(infos))
        assert batch.shape == (len(steps),)
        np.testing.assert_array_equal(batch, rewards)
        assert env.compute_reward(achieved[-1], relabel, infos[-1]) == rewards[-1]
    # The redundant 3-link arm's DARAC swing grows into a numerical failure before it enters the
    # singular band: there the goal-free term that relabelling must carry is the failure penalty.
    # The Panda's joint limits stop it before the singular band (sigma_min about 0.05 there).
    if not env_id.startswith("drrac_gym/Panda"):
        assert any(info["reward_degenerate_speed"] < 0 or info["reward_failure"] < 0
                   for info in infos)
    assert any(info["reward_target_jump"] < 0 for info in infos)


def test_compute_reward_needs_one_info_per_goal(make_env):
    env = make_env(obs_mode="dict").unwrapped
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    with pytest.raises(ValueError, match="one info per goal"):
        env.compute_reward(np.zeros((3, 2)), np.zeros((3, 2)), [info, info])


def test_compute_reward_without_the_step_info_says_what_is_missing(make_env):
    env = make_env(obs_mode="dict").unwrapped
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match="reward_degenerate_speed.*copy_info_dict=True"):
        env.compute_reward(obs["achieved_goal"], obs["desired_goal"], {})


def test_bad_obs_mode_names_the_parameter(make_env):
    with pytest.raises(ValueError, match="obs_mode"):
        make_env(obs_mode="image")
