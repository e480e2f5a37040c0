"""Bad input to ``drrac-gym sweep`` is one line on stderr with exit code 2, before any run."""

from __future__ import annotations

import pytest

from drrac_gym.cli import main

SMALL = ["--env", "TwoLink-v1", "--seeds", "1", "--timesteps", "64", "--eval-episodes", "1"]


def run(*argv):
    try:
        return main(["sweep", *argv])
    except SystemExit as exc:
        return exc.code


@pytest.mark.parametrize("argv, message", [
    (["--env", "NoSuchEnv-v0"], "unknown env id 'NoSuchEnv-v0'"),
    (["--controller", "pid"], "--controller: unknown 'pid'"),
    (["--algo", "dqn"], "--algo: unknown 'dqn'; allowed: ppo, sac, td3"),
    (["--baselines", "random"], "--baselines: unknown 'random'"),
    (["--seeds", "x"], "--seeds: expected integers"),
    (["--seeds", "0"], "--seeds K must be >= 1"),
    (["--timesteps", "0"], "--timesteps"),
    (["--eval-episodes", "abc"], "argument --eval-episodes: must be an integer >= 1, got 'abc'"),
    (["--curve-episodes", "5"], "--curve-episodes 5 is more than --eval-episodes 1"),
    (["--backend", "slurm"], "--backend: unknown 'slurm'"),
    (["--address", "localhost:6379"], "--address joins a Ray cluster: give --backend ray"),
    (["--workers", "0"], "--workers"),
    (["--hyperparams", "a2c:n_steps=5"], "unknown algorithm 'a2c'"),
    (["--hyperparams", "n_steps"], "expected key=value"),
    (["--env-kwargs", "no_such=1"], "--env-kwargs"),
    (["--no-such-flag"], "unrecognized arguments"),
])
def test_bad_input_is_one_line_with_exit_code_2(tmp_path, capsys, argv, message):
    assert run(*SMALL, "--out", str(tmp_path / "out"), *argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("drrac-gym sweep: error: "), err
    assert message in err
    assert "Traceback" not in err and not (tmp_path / "out").exists()


def test_aggregate_only_without_runs_and_an_out_that_is_a_file(tmp_path, capsys):
    assert run("--aggregate-only", "--out", str(tmp_path)) == 2
    assert "no runs folder" in capsys.readouterr().err
    (tmp_path / "file").write_text("")
    assert run(*SMALL, "--out", str(tmp_path / "file")) == 2
    assert "is a file" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["--backend", "slurm"], "--backend: unknown 'slurm'; allowed: local, ray"),
    (["--address", "localhost:6379"], "--address joins a Ray cluster: give --backend ray"),
])
def test_evaluate_backend_options_are_checked(tmp_path, capsys, argv, message):
    try:
        code = main(["evaluate", "--out", str(tmp_path / "out"), "--no-progress", *argv])
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
