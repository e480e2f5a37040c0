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


def test_train_args_reach_each_algorithm_s_runs_and_the_sweep_s_settings_win(tmp_path):
    from drrac_gym.sweep.run import train_namespace

    config = SweepConfig(envs=("drrac_gym/TwoLink-v1",), controllers=("darac",),
                         algos=("ppo", "sac"), seeds=(3,), timesteps=64, baselines=(),
                         train_args=("sac:--demo oracle --demo-episodes 7 --seed 9",))
    runs = {r.algo: r for r in expand(config)}
    assert runs["ppo"].train_args == ()
    args = train_namespace(runs["sac"], str(tmp_path))
    assert (args.demo, args.demo_episodes, args.seed) == ("oracle", 7, 3)


@pytest.mark.parametrize("bad", ["sac:--demo-episodes 0", "sac:--no-such-flag"])
def test_bad_train_args_are_one_sweep_error(bad):
    from drrac_gym.sweep.driver import validate

    config = SweepConfig(envs=("drrac_gym/TwoLink-v1",), controllers=("darac",),
                         algos=("sac",), seeds=(0,), timesteps=64, baselines=(),
                         train_args=(bad,))
    with pytest.raises(SweepError, match="--train-args"):
        validate(config)


def test_each_invocation_is_recorded_once_in_order(tmp_path):
    import json

    from drrac_gym.sweep.driver import _record_invocation

    (tmp_path / "sweep.json").write_text(json.dumps({"config": {"seeds": [0]}}))  # before 0.2.0
    for entry in ({"config": {"seeds": [1]}}, {"config": {"seeds": [1]}}, {"config": {}}):
        _record_invocation(str(tmp_path), entry)
    stored = json.loads((tmp_path / "sweep.json").read_text())["invocations"]
    assert [e["config"].get("seeds") for e in stored] == [[0], [1], None]
