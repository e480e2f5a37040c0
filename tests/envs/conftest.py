import gymnasium as gym
import pytest

import drrac_gym  # noqa: F401  (registers the envs)



@pytest.fixture
def make_env():
    envs = []

    def make(env_id="drrac_gym/TwoLink-v0", **kwargs):
        env = gym.make(env_id, **kwargs)
        envs.append(env)
        return env

    yield make
    for env in envs:
        env.close()
