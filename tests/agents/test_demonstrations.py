"""``agents/demonstrations.py``: the scripted-baseline warm start of ``drrac-gym train --demo``
(replay prefill, VecNormalize statistics, behaviour cloning, critic warm-up with a frozen actor)."""

import csv
import json

import gymnasium as gym
import numpy as np
import pytest

torch = pytest.importorskip("torch", reason="needs the 'train' extra")
from drrac_gym.agents.demonstrations import (
    BehaviourCloning,
    fill_replay_buffer,
    frozen,
    rollout_demonstrations,
    update_normalization,
)
from drrac_gym.agents.train import main

from drrac_gym.baselines import make_baseline
from drrac_gym.evaluation import run_episode
from drrac_gym.wrappers import EpisodeMetrics

KWARGS = {"controller": "darac", "action_mode": "goal_offset", "action_scale": 0.5}


@pytest.fixture
def env():
    env = gym.make("drrac_gym/TwoLink-v0", **KWARGS)
    yield env
    env.close()


def _demos(env, episodes=3, noise=0.0, baseline="projected"):
    return rollout_demonstrations(env, make_baseline(baseline, env), episodes, noise, seed=7,
                                  rng=np.random.default_rng(0))


def test_noiseless_demonstrations_are_the_baselines_episodes(env):
    demos = _demos(env)
    ends = np.flatnonzero(demos["done"])
    assert list(demos["episode"][ends]) == [0, 1, 2] and ends[-1] == len(demos["done"]) - 1
    np.testing.assert_array_equal(demos["obs"][1:], np.where(demos["done"][:-1, None],
                                                             demos["obs"][1:], demos["next_obs"][:-1]))
    starts = np.r_[0, ends[:-1] + 1]
    for i, (start, end) in enumerate(zip(starts, ends)):
        row = run_episode(EpisodeMetrics(env), make_baseline("projected", env), 7 + i)
        assert demos["reward"][start:end + 1].sum() == pytest.approx(row["return"], rel=1e-5)
    # An episode ends by the time limit (bootstrapped) unless the arm blew up (terminated).
    assert np.all(demos["timeout"][ends] == (np.diff(np.r_[-1, ends]) == 60))


def test_noise_perturbs_the_actions_within_the_box(env):
    clean, noisy = _demos(env, episodes=1), _demos(env, episodes=1, noise=0.3)
    assert np.all(np.abs(noisy["action"]) <= 1.0)
    assert np.std(noisy["action"][:5] - clean["action"][:5]) > 0.1


def _sac(env, **kwargs):
    from stable_baselines3 import SAC
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize(DummyVecEnv([lambda: env]), gamma=0.95)
    return SAC("MlpPolicy", venv, seed=0, device="cpu", learning_starts=0, batch_size=64,
               policy_kwargs={"net_arch": [32, 32]}, **kwargs)


def test_normalization_statistics_match_the_demonstrations(env):
    model = _sac(env)
    demos = _demos(env)
    vn = model.get_vec_normalize_env()
    update_normalization(vn, demos)
    np.testing.assert_allclose(vn.obs_rms.mean, demos["obs"].mean(axis=0), rtol=1e-3, atol=1e-6)
    assert vn.ret_rms.count == pytest.approx(len(demos["reward"]), abs=1e-3)


def test_behaviour_cloning_moves_the_actor_to_the_demonstrated_actions(env):
    model = _sac(env)
    demos = _demos(env, episodes=5, noise=0.05)
    update_normalization(model.get_vec_normalize_env(), demos)
    fill_replay_buffer(model.replay_buffer, demos)
    assert model.replay_buffer.size() == len(demos["reward"])
    obs = torch.as_tensor(model.get_vec_normalize_env().normalize_obs(demos["obs"]))

    def error():
        with torch.no_grad():
            return float(np.mean((model.actor(obs, deterministic=True).numpy() - demos["action"]) ** 2))

    before = error()
    cloning = BehaviourCloning(model, demos, 64, np.random.default_rng(0))
    for _ in range(500):
        cloning.step()
    assert error() < 0.2 * before


def test_q_filter_leaves_the_actor_alone_where_its_own_action_is_valued_as_high(env):
    model = _sac(env)
    demos = _demos(env)
    with torch.no_grad():  # demonstrated action == the actor's own: Q(s, a_demo) > Q(s, π(s)) nowhere
        obs = torch.as_tensor(model.get_vec_normalize_env().normalize_obs(demos["obs"]))
        demos["action"] = model.actor(obs, deterministic=True).numpy()
    actor = [p.detach().clone() for p in model.actor.parameters()]
    cloning = BehaviourCloning(model, demos, 64, np.random.default_rng(0))
    assert cloning.step(q_filter=True) == 0.0
    assert all(torch.equal(a, p) for a, p in zip(actor, model.actor.parameters()))
    assert cloning.step(q_filter=False) != 0.0
    assert not all(torch.equal(a, p) for a, p in zip(actor, model.actor.parameters()))


def test_frozen_actor_is_unchanged_by_training_while_the_critic_learns(env):
    from stable_baselines3.common.logger import configure

    model = _sac(env)
    model.set_logger(configure(None, []))
    fill_replay_buffer(model.replay_buffer, _demos(env))
    actor = [p.detach().clone() for p in model.actor.parameters()]
    critic = [p.detach().clone() for p in model.critic.parameters()]
    with frozen(model.actor):
        model.train(gradient_steps=20, batch_size=64)
    assert all(torch.equal(a, p) for a, p in zip(actor, model.actor.parameters()))
    assert all(p.requires_grad for p in model.actor.parameters())
    assert not all(torch.equal(c, p) for c, p in zip(critic, model.critic.parameters()))


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_demo_run_evaluates_the_warm_started_policy_first(tmp_path, algo):
    out = tmp_path / "run"
    kwargs = json.dumps({"action_mode": "goal_offset", "action_scale": 0.5})
    argv = ["--algo", algo, "--controller", "darac", "--env-kwargs", kwargs, "--timesteps", "200",
            "--hyperparams", "learning_starts=0", "policy_kwargs=dict(net_arch=[16, 16])",
            "--demo", "projected", "--demo-margin", "0.05", "--demo-episodes", "2",
            "--bc-steps", "20", "--critic-warmup-steps", "10", "--bc-per-rollout", "2",
            "--eval-freq", "200", "--eval-episodes", "1", "--final-eval-episodes", "0",
            "--checkpoint-freq", "0", "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    with open(out / "evaluations.csv") as f:
        assert [int(r["timesteps"]) for r in csv.DictReader(f)] == [0, 200]
    manifest = json.loads((out / "manifest.json").read_text())
    assert "--demo projected --demo-margin 0.05 --demo-episodes 2" in manifest["command"]


def test_cached_demonstrations_are_computed_once_and_read_back(tmp_path, monkeypatch):
    from drrac_gym.agents import demonstrations as module

    args = ("drrac_gym/TwoLink-v0", KWARGS, "projected", None, 2, 0.1, 7)
    first = module.demonstrations(*args, cache=str(tmp_path))
    assert len(list(tmp_path.glob("*.npz"))) == 1
    monkeypatch.setattr(module, "rollout_demonstrations", None)  # a second rollout would fail
    again = module.demonstrations(*args, cache=str(tmp_path))
    assert first.keys() == again.keys()
    for key in first:
        np.testing.assert_array_equal(first[key], again[key])
