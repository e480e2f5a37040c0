"""``agents/train.py`` (``drrac-gym train``): short PPO / SAC / SAC+HER runs, rl-zoo3 with the
shipped yml, hyperparameter parsing and bad input. Tiny networks and a few hundred steps: these
check the plumbing, not the learning (the shipped policies' tests do that)."""

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml
from drrac_gym.agents import HYPERPARAMS_DIR
from drrac_gym.agents.arguments import TRAINABLE_ALGOS
from drrac_gym.agents.train import TrainingError, algorithm_kwargs, load_hyperparams, main

from drrac_gym.envs import ENV_SPECS
from drrac_gym.evaluation import ALGOS as EVALUATED_ALGOS

TINY = "policy_kwargs=dict(net_arch=[16, 16])"


def _train(tmp_path, *args):
    out = tmp_path / "run"
    argv = ["--out", str(out), "--no-progress", "--eval-episodes", "1", "--final-eval-episodes",
            "2", *args]
    assert main(argv) == 0
    return out


def test_sac_run_saves_checkpoints_evaluations_manifest_and_reloads(tmp_path):
    from stable_baselines3 import SAC

    shipped = tmp_path / "shipped" / "policy.zip"
    out = _train(tmp_path, "--algo", "sac", "--controller", "darac", "--timesteps", "400",
                 "--hyperparams", "learning_starts=100", TINY, "--eval-freq", "200",
                 "--checkpoint-freq", "200", "--save-as", str(shipped))
    assert sorted(os.listdir(out / "checkpoints")) == [
        "sac_200_steps.zip", "sac_400_steps.zip",  # with the yml's VecNormalize statistics:
        "sac_vecnormalize_200_steps.pkl", "sac_vecnormalize_400_steps.pkl"]
    assert os.path.isfile(tmp_path / "shipped" / "policy_vecnormalize.pkl")
    assert os.listdir(out / "tb"), "TensorBoard logs"
    with open(out / "evaluations.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["timesteps"]) for r in rows] == [0, 200, 400]  # 0: the untrained policy
    assert {"return", "fluctuation_count", "degenerate_joint_travel", "self_motion"} <= set(rows[0])
    manifest = json.loads((tmp_path / "shipped" / "policy.json").read_text())
    assert manifest["env_id"] == "drrac_gym/TwoLink-v0"
    assert manifest["env_kwargs"] == {"controller": "darac"}
    assert manifest["algorithm"] == "SAC" and manifest["timesteps"] == 400
    assert manifest["hyperparameters"]["learning_starts"] == 100
    assert manifest["evaluation"]["summary"]["return"]["n"] == 2
    assert "--controller darac" in manifest["command"]
    model = SAC.load(shipped, device="cpu")
    obs = np.zeros(model.observation_space.shape, dtype=np.float32)
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (2,)
    np.testing.assert_array_equal(model.predict(obs, deterministic=True)[0], action)


def test_ppo_run_with_subprocess_envs_and_vecnormalize(tmp_path):
    import gymnasium as gym
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    out = _train(tmp_path, "--algo", "ppo", "--env", "drrac_gym/Puma560Position-v0",
                 "--n-envs", "2", "--timesteps", "128", "--eval-freq", "10000",
                 "--checkpoint-freq", "0",
                 "--hyperparams", "n_steps=64", "batch_size=64", "n_epochs=1", TINY)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["n_envs"] == 2 and manifest["timesteps"] == 128
    assert os.path.isfile(out / "model_vecnormalize.pkl")
    model = PPO.load(out / "model.zip", device="cpu")
    assert model.observation_space.shape == (28,)
    venv = DummyVecEnv([lambda: gym.make("drrac_gym/Puma560Position-v0")])
    stats = VecNormalize.load(str(out / "model_vecnormalize.pkl"), venv)
    assert stats.obs_rms.count > 128
    venv.close()
    assert np.isfinite(manifest["evaluation"]["summary"]["return"]["mean"])


def test_sac_with_her_on_the_goal_env(tmp_path):
    import gymnasium as gym
    from stable_baselines3 import SAC, HerReplayBuffer
    from stable_baselines3.common.vec_env import DummyVecEnv

    out = _train(tmp_path, "--algo", "sac", "--env-kwargs", '{"obs_mode": "dict"}',
                 "--timesteps", "1500", "--eval-freq", "1000", "--checkpoint-freq", "0",
                 "--hyperparams", "policy=MultiInputPolicy", "replay_buffer_class=HerReplayBuffer",
                 "replay_buffer_kwargs=dict(n_sampled_goal=4, copy_info_dict=True)",
                 "learning_starts=200", "gradient_steps=1", TINY)
    env = DummyVecEnv([lambda: gym.make("drrac_gym/TwoLink-v0", obs_mode="dict")])
    model = SAC.load(out / "model.zip", env=env, device="cpu")
    assert model.replay_buffer_class is HerReplayBuffer
    assert model.predict(model.observation_space.sample(), deterministic=True)[0].shape == (2,)


def test_rl_zoo3_trains_with_the_shipped_yml(tmp_path):
    pytest.importorskip("rl_zoo3")
    """As a pip user runs it, from any directory: the yml through its module in the package."""
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env",
           "drrac_gym/TwoLink-v0", "--gym-packages", "drrac_gym", "--conf-file",
           "drrac_gym.agents.hyperparams.sac", "-n", "1500", "--seed", "0",
           "--eval-freq", "-1", "-f", str(tmp_path), "--hyperparams", "learning_starts:200",
           "policy_kwargs:dict(net_arch=[16,16])", "gradient_steps:1", "--env-kwargs", "controller:'darac'"]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300, check=False,
                          cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    saved = [os.path.join(d, f) for d, _, fs in os.walk(tmp_path) for f in fs]
    assert any(p.endswith("TwoLink-v0.zip") for p in saved), saved
    # drrac-gym evaluate reads the run folder: model, algorithm, env kwargs, VecNormalize.
    from drrac_gym.cli import main as cli
    from drrac_gym.evaluation import resolve_policy

    run = tmp_path / "sac" / "drrac_gym-TwoLink-v0_1"
    source = resolve_policy(str(run))
    assert source.algo == "SAC" and source.env_kwargs == {"controller": "darac"}
    assert source.vecnormalize == str(run / "drrac_gym-TwoLink-v0" / "vecnormalize.pkl")
    assert cli(["evaluate", "--policy", str(run), "--episodes", "1", "--max-episode-steps", "3",
                "--no-progress", "--out", str(tmp_path / "eval")]) == 0


def test_trained_algorithms_are_ones_evaluate_loads():
    assert {algo.upper() for algo in TRAINABLE_ALGOS} <= set(EVALUATED_ALGOS)


@pytest.mark.parametrize("algo", TRAINABLE_ALGOS)
def test_every_env_has_hyperparameters_that_build_the_algorithm(algo):
    with open(os.path.join(HYPERPARAMS_DIR, f"{algo}.yml")) as f:
        assert set(yaml.safe_load(f)) == set(ENV_SPECS)
    for env_id in ENV_SPECS:
        params = load_hyperparams(algo, env_id)
        assert int(params["n_timesteps"]) > 0
        kwargs = algorithm_kwargs(algo, params, action_dim=3)
        assert "net_arch" in kwargs["policy_kwargs"]
        assert all(k not in kwargs for k in ("n_timesteps", "normalize", "noise_type", "n_envs"))
    if algo == "td3":
        assert kwargs["action_noise"]._sigma.shape == (3,)
    if algo == "ppo":
        assert kwargs["learning_rate"](0.5) == pytest.approx(1.5e-4)


@pytest.mark.parametrize("argv, match", [
    (["--algo", "dqn"], "unknown algorithm 'dqn'; allowed: ppo, sac, td3"),
    (["--env", "drrac_gym/Nope-v0"], "unknown env id 'drrac_gym/Nope-v0'"),
    (["--env-kwargs", '{"bad_kwarg": 1}'], "bad_kwarg"),
    (["--env-kwargs", '{"max_speed": -1}'], "max_speed"),
    (["--env-kwargs", "{oops"], "invalid JSON"),
    (["--env-kwargs", "controller='rac'"], "give the controller with --controller"),
    (["--hyperparams", "frame_stack=4"], "frame_stack"),
    (["--hyperparams", "policy_kwargs=dict(net_arch=[16"], "cannot evaluate"),
    (["--hyperparams", "learning_rate=exp_1e-3"], "learning_rate"),
    (["--algo", "ppo", "--demo", "detour"], "--demo needs a replay buffer"),
    (["--demo", "detour", "--n-envs", "2"], "--demo fills the replay buffer of one env"),
    (["--demo", "teacher"], "--demo: unknown demonstrator 'teacher'; allowed: goal, projected, detour, oracle"),
    (["--demo", "detour", "--bc-steps", "-1"], "argument --bc-steps: must be an integer >= 0, got -1"),
    (["--demo", "detour", "--demo-episodes", "0"], "argument --demo-episodes: must be an integer >= 1, got 0"),
    (["--demo", "detour", "--demo-noise", "nan"], "argument --demo-noise: must be a finite number >= 0, got nan"),
    (["--demo", "detour", "--demo-margin", "-0.1"], "argument --demo-margin: must be a finite number >= 0, got -0.1"),
])
def test_bad_input_is_one_line_naming_it(tmp_path, capsys, argv, match):
    try:
        code = main([*argv, "--out", str(tmp_path)])
    except SystemExit as exc:  # a value the parser refuses
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1


def test_missing_env_in_the_conf_file(tmp_path):
    conf = tmp_path / "sac.yml"
    conf.write_text("drrac_gym/Puma560Pose-v0: {n_timesteps: 10}\n")
    with pytest.raises(TrainingError, match="no sac hyperparameters for 'drrac_gym/TwoLink-v0'"):
        load_hyperparams("sac", "drrac_gym/TwoLink-v0", str(conf))


def test_the_cli_train_command_is_this_code(tmp_path, capsys):
    from drrac_gym.cli import main as cli

    assert cli(["train", "--algo", "ppo", "--demo", "detour", "--out", str(tmp_path)]) == 2
    assert "--demo needs a replay buffer" in capsys.readouterr().err
