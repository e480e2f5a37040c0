"""The action head at zero: an untrained policy whose deterministic action is 0 everywhere."""

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
from stable_baselines3 import PPO, SAC, TD3  # noqa: E402

import drrac_gym  # noqa: F401, E402
from drrac_gym.agents.residual import zero_action_head  # noqa: E402



@pytest.mark.parametrize("algo", [PPO, SAC, TD3])
def test_zeroed_head_acts_zero_in_every_state(algo):
    env = gym.make("drrac_gym/TwoLink-v1", action_mode="projected_offset")
    model = algo("MlpPolicy", env, seed=0, device="cpu")
    obs = np.stack([env.observation_space.sample() for _ in range(32)])
    assert np.abs(model.predict(obs, deterministic=True)[0]).max() > 1e-3
    zero_action_head(model)
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], 0.0)
    env.close()
