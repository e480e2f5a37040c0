"""The runs a sweep expands to: per-algorithm timesteps and their learning-curve frequency."""

import pytest

from drrac_gym.sweep.spec import SweepConfig, SweepError, expand, parse_timesteps


def test_timesteps_parse_a_default_and_per_algorithm_entries():
    assert parse_timesteps(["40000", "SAC:8000"]) == (40000, (("sac", 8000),))
    assert parse_timesteps(["td3:5"]) == (100_000, (("td3", 5),))
    for bad in (["x"], ["sac:0"], ["ppo:1.5"]):
        with pytest.raises(SweepError, match="--timesteps"):
            parse_timesteps(bad)


def test_each_algorithm_runs_its_own_timesteps_with_a_tenth_as_curve_frequency():
    config = SweepConfig(envs=("drrac_gym/TwoLink-v1",), controllers=("darac",),
                         algos=("ppo", "sac"), seeds=(0,), timesteps=40000,
                         algo_timesteps=(("sac", 8000),), eval_freq=None, baselines=())
    runs = {r.algo: r for r in expand(config)}
    assert (runs["ppo"].timesteps, runs["ppo"].eval_freq) == (40000, 4000)
    assert (runs["sac"].timesteps, runs["sac"].eval_freq) == (8000, 800)
