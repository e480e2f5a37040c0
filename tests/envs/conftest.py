import gymnasium as gym
import numpy as np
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


def _rollout(env, seed, steps=5, actions_seed=1):
    """Observations, rewards and per-tick joint angles of a seeded random-action rollout."""
    rng = np.random.default_rng(actions_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, _, _, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        out += [obs, np.array([reward]), info["ticks"]["qpos"]]
    return out


def _assert_same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


@pytest.fixture
def rollout():
    return _rollout


@pytest.fixture
def assert_same():
    return _assert_same
