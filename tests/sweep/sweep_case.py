"""The small sweep of the tests in this folder (see conftest.py)."""

from __future__ import annotations

from drrac_gym.sweep import SweepConfig

CONFIG = SweepConfig(
    envs=("drrac_gym/TwoLink-v1",), controllers=("darac", "drrac"), algos=("ppo", "td3"),
    seeds=(0, 1), timesteps=2048, eval_episodes=3, eval_seed=100_000, eval_freq=1024,
    curve_episodes=3, n_envs=4,
    hyperparams=("ppo:policy_kwargs=dict(net_arch=[16, 16])", "ppo:n_epochs=2",
                 "td3:no_such_kwarg=1"),
)
#: Bootstrap replications in the tests (the statistics' plumbing, not their precision).
REPS = 100

