"""SB3VecEnv: Stable-Baselines3 sees what DummyVecEnv over the single envs gives it."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import drrac_gym  # noqa: F401  (registers the envs)

sb3 = pytest.importorskip("stable_baselines3")
torch = pytest.importorskip("torch")
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

from drrac_gym.vector import SB3VecEnv

ENV_ID = "drrac_gym/TwoLink-v1"


def batched(num_envs=3, env_id=ENV_ID, **kwargs):
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                        autoreset_mode=AutoresetMode.SAME_STEP, **kwargs)
    return SB3VecEnv(venv)


def dummy(num_envs=3, env_id=ENV_ID, **kwargs):
    return make_vec_env(lambda: gym.make(env_id, **kwargs), n_envs=num_envs, vec_env_cls=DummyVecEnv)


@pytest.mark.parametrize("env_id", [ENV_ID, "drrac_gym/Puma560Pose-v1"])
def test_steps_resets_and_terminal_infos_are_dummy_vec_envs(env_id):
    ours, ref = batched(env_id=env_id), dummy(env_id=env_id)
    for vec in (ours, ref):
        vec.seed(5)
    np.testing.assert_array_equal(ours.reset(), ref.reset())
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(gym.spec(env_id).max_episode_steps + 3):
        a = rng.uniform(-1, 1, (3, *ours.action_space.shape)).astype(np.float32)
        (o1, r1, d1, i1), (o2, r2, d2, i2) = ours.step(a), ref.step(a)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        assert r1.dtype == r2.dtype and d1.dtype == d2.dtype
        np.testing.assert_array_equal(d1, d2)
        for mine, theirs in zip(i1, i2):
            assert mine["distance"] == theirs["distance"]
            assert ("terminal_observation" in mine) == ("terminal_observation" in theirs)
            if "terminal_observation" in mine:
                ended += 1
                np.testing.assert_array_equal(mine["terminal_observation"],
                                              theirs["terminal_observation"])
                assert mine["TimeLimit.truncated"] == theirs["TimeLimit.truncated"]
                assert "episode_metrics" in mine
    assert ended >= 3
    assert [r["goal"].tolist() for r in ours.reset_infos] == [
        r["goal"].tolist() for r in ref.reset_infos]
    ours.close()
    ref.close()


def test_ppo_learns_the_same_parameters_as_with_dummy_vec_env():
    def learn(vec):
        model = sb3.PPO("MlpPolicy", vec, n_steps=32, batch_size=32, n_epochs=2, seed=0,
                        device="cpu", policy_kwargs={"net_arch": [16, 16]})
        model.learn(192)
        return torch.cat([p.detach().flatten() for p in model.policy.parameters()])

    ref = make_vec_env(lambda: gym.make(ENV_ID), n_envs=3, seed=3, vec_env_cls=DummyVecEnv)
    ours = VecMonitor(batched())
    ours.seed(3)
    assert torch.equal(learn(ours), learn(ref))


def test_sub_env_access_and_refusals():
    vec = batched(num_envs=2, controller="darac")
    assert vec.get_attr("control_period") == [0.005, 0.005]
    assert vec.env_method("action_from_target", [0.0, 0.5], indices=[1])[0].shape == (2,)
    assert vec.env_is_wrapped(gym.Wrapper) == [False, False]
    vec.close()
    with pytest.raises(ValueError, match="SAME_STEP"):
        SB3VecEnv(gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point"))
    with pytest.raises(ValueError, match="batched vector env"):
        SB3VecEnv(gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="sync"))
