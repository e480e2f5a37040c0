"""``python -m drrac_gym.agents.tune``: a two-trial Optuna study of a few hundred steps writes
its table and an rl-zoo3 yml that ``drrac-gym train`` accepts (the plumbing, not the tuning)."""

import csv

import yaml

from drrac_gym.agents.train import load_hyperparams
from drrac_gym.agents.tune import main

ENV = "drrac_gym/TwoLink-v1"


def test_a_small_study_writes_its_trials_and_the_best_as_yml(tmp_path):
    out = tmp_path / "tune"
    assert main(["--algo", "ppo", "--env", ENV, "--controller", "drrac", "--trials", "2",
                 "--timesteps", "256", "--eval-episodes", "1", "--n-envs", "1",
                 "--env-kwargs", "action_mode='projected_offset'", "max_episode_steps=20",
                 "--hyperparams", "zero_init=True", "--out", str(out)]) == 0
    with open(out / "study.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["trial"] for r in rows] == ["0", "1"]
    for r in rows:
        # zero_init: timestep 0 is the projected baseline, the value the change from it
        assert float(r["value"]) == float(r["last_return"]) - float(r["first_return"])
    best = yaml.safe_load((out / "best.yml").read_text())[ENV]
    assert best["n_timesteps"] == 256 and best["zero_init"] is True
    overrides = {k: v for k, v in best.items() if k not in ("n_timesteps", "zero_init")}
    assert load_hyperparams("ppo", ENV, None, overrides)["policy_kwargs"].startswith("dict(log_std")
    assert not list(out.glob("trials/*/*.zip")) + list(out.glob("trials/*/*.pkl"))
