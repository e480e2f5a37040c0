"""v1: settled success, the sparse reward and its ``compute_reward``, ``info["cost"]``; v0 keeps
the paper's reward and success (the recorded rollouts check that)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from drrac_gym.baselines import make_baseline
from drrac_gym.wrappers import EpisodeMetrics

V1 = ("drrac_gym/TwoLink-v1", "drrac_gym/Puma560Position-v1", "drrac_gym/Puma560Pose-v1")
OUTSIDE = {"ee0": [0.0, 0.5], "goal": [0.0, 1.2]}  # 0.2 m beyond the two-link arm's reach


def rollout(env, policy, seed=None, options=None):
    obs, info = env.reset(seed=seed, options=options)
    steps = []
    while True:
        action, _ = policy.predict(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        steps.append((obs, reward, info))
        if terminated or truncated:
            return steps


@pytest.mark.parametrize("name", ["reward_type", "success_tolerance", "settle_speed",
                                  "settle_time", "orientation_tolerance"])
def test_v0_refuses_the_v1_kwargs(name):
    with pytest.raises(TypeError, match=f"unknown keyword argument.*{name}"):
        gym.make("drrac_gym/TwoLink-v0", **{name: "sparse" if name == "reward_type" else 0.01})


def test_bad_values_are_named():
    with pytest.raises(ValueError, match="reward_type"):
        gym.make("drrac_gym/TwoLink-v1", reward_type="shaped")
    with pytest.raises(ValueError, match="settle_speed"):
        gym.make("drrac_gym/TwoLink-v1", settle_speed=-1.0)
    with pytest.raises(TypeError, match="orientation_tolerance"):
        gym.make("drrac_gym/TwoLink-v1", orientation_tolerance=0.1)


@pytest.mark.parametrize("env_id", V1)
def test_sparse_rewards_are_minus_one_until_settled_then_zero(env_id):
    env = gym.make(env_id, reward_type="sparse", obs_mode="dict")
    flat = gym.make(env_id, reward_type="sparse")  # the same episode, for the baseline to read
    policy = make_baseline("detour", flat)
    _, info = env.reset(seed=5000)
    flat_obs, _ = flat.reset(seed=5000)
    assert info["is_success"] is False  # no tick yet
    rewards, successes, infos, achieved, desired = [], [], [], [], []
    while True:
        action, _ = policy.predict(flat_obs)
        flat_obs, *_ = flat.step(action)
        obs, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        successes.append(info["is_success"])
        infos.append(info)
        achieved.append(obs["achieved_goal"])
        desired.append(obs["desired_goal"])
        if terminated or truncated:
            break
    rewards = np.array(rewards)
    assert set(rewards) <= {-1.0, 0.0}
    assert np.array_equal(rewards == 0.0, successes)
    assert successes[-1], "detour comes to rest within 5 mm of the optimal point"
    one = [env.unwrapped.compute_reward(a, g, i) for a, g, i in zip(achieved, desired, infos)]
    assert one == rewards.tolist()
    batch = env.unwrapped.compute_reward(np.array(achieved), np.array(desired), np.array(infos))
    assert batch.tolist() == rewards.tolist()


def test_a_relabelled_goal_is_settled_at_its_own_optimal_point():
    env = gym.make("drrac_gym/TwoLink-v1", reward_type="sparse", obs_mode="dict")
    obs, _ = env.reset(seed=0, options={"ee0": [0.3, 0.4], "goal": [0.3, 0.4]})
    for _ in range(5):
        obs, reward, _, _, info = env.step(env.unwrapped.action_from_target([0.3, 0.4]))
    assert reward == 0.0
    ee = obs["achieved_goal"]
    far = ee * (1.3 / np.linalg.norm(ee))  # out of reach: its optimal point is at r = 1 m
    near = ee * (1.003 / np.linalg.norm(ee))  # 3 mm out of reach: settled 3 mm from it
    r = env.unwrapped.compute_reward(np.stack([ee] * 3), np.stack([ee + [0.006, 0.0], far, near]),
                                     [info] * 3)
    assert r.tolist() == [-1.0, -1.0, -1.0]  # 0.7 m from ee; 6 mm and 0.3 m off; not near r=1
    at_edge = env.unwrapped.compute_reward(ee, ee * (1.0 + 0.0 / np.linalg.norm(ee)), info)
    assert at_edge == 0.0
    with pytest.raises(ValueError, match="copy_info_dict"):
        env.unwrapped.compute_reward(ee, ee, {"distance": 0.0})


@pytest.mark.parametrize("controller", ["darac", "drrac"])
def test_settled_at_the_nearest_reachable_point_of_an_unreachable_goal(controller):
    env = EpisodeMetrics(gym.make("drrac_gym/TwoLink-v1", controller=controller))
    steps = rollout(env, make_baseline("projected", env), options=OUTSIDE)
    info = steps[-1][2]
    assert info["is_success"] and info["episode_metrics"]["success"]
    # Commanding the goal drives the arm onto the singular boundary: DARAC keeps fluctuating
    # there to the end (never at rest: never a success), DRRAC comes to rest on it.
    info = rollout(env, make_baseline("goal", env), options=OUTSIDE)[-1][2]
    speeds = info["ticks"]["qvel"]
    assert info["is_success"] is (controller == "drrac")
    assert bool(np.abs(speeds).max() > 0.1) is (controller == "darac")


@pytest.mark.parametrize("env_id", V1 + ("drrac_gym/PandaPosition-v1",))
def test_cost_is_non_negative_and_sums_to_the_degenerate_joint_travel(env_id):
    env = EpisodeMetrics(gym.make(env_id, controller="darac"))
    for seed, name in ((1, "goal"), (2, "goal"), (3, "detour")):
        steps = rollout(env, make_baseline(name, env), seed=seed)
        costs = np.array([info["cost"] for _, _, info in steps])
        metrics = steps[-1][2]["episode_metrics"]
        assert (costs >= 0.0).all()
        assert costs.sum() == pytest.approx(metrics["degenerate_joint_travel"], rel=1e-6, abs=1e-12)
        assert metrics["cost"] == pytest.approx(costs.sum(), rel=1e-12, abs=1e-15)


def test_the_metric_success_is_the_last_step_s_is_success():
    env = EpisodeMetrics(gym.make("drrac_gym/TwoLink-v1", controller="darac"))
    for seed in range(6):
        info = rollout(env, make_baseline("goal", env), seed=seed)[-1][2]
        assert info["episode_metrics"]["success"] == info["is_success"]


def test_the_thresholds_are_kwargs():
    env = gym.make("drrac_gym/TwoLink-v1", success_tolerance=0.01, settle_time=0.2)
    base = env.unwrapped
    assert (base.success_tolerance, base.settle_speed, base.settle_time) == (0.01, 0.1, 0.2)
    assert base.success.window == 40  # 0.2 s at Δt 5 ms
    assert gym.make("drrac_gym/Puma560Pose-v1").unwrapped.orientation_tolerance == 0.05


@pytest.mark.lab
def test_her_trains_on_the_sparse_dict_env():
    sb3 = pytest.importorskip("stable_baselines3", reason="needs the 'train' extra")
    from stable_baselines3 import HerReplayBuffer

    env = gym.make("drrac_gym/TwoLink-v1", reward_type="sparse", obs_mode="dict")
    model = sb3.SAC("MultiInputPolicy", env, learning_starts=100, batch_size=64,
                    replay_buffer_class=HerReplayBuffer,
                    replay_buffer_kwargs={"n_sampled_goal": 4, "copy_info_dict": True},
                    policy_kwargs={"net_arch": [32, 32]}, seed=0, device="cpu")
    model.learn(300)
    buffer = model.replay_buffer
    sample = buffer.sample(64)
    assert set(np.unique(sample.rewards.numpy())) <= {-1.0, 0.0}
    assert buffer.size() > 0
