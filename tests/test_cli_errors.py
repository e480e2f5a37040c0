"""Every bad input to the drrac-gym command is one line on stderr with exit code 2 (no
traceback): model files that are no model, a wrong algorithm, a missing extra, typos, names that
cannot be told apart; and ``--workers`` above the cores is capped with a notice."""

import shutil
import sys

import gymnasium as gym
import pytest
from drrac_gym.agents import pretrained_path

from drrac_gym.cli import main
from drrac_gym.evaluation import available_cores

SHIPPED = pretrained_path("sac_TwoLink-v1_darac")
#: The install line of the missing-extra message: PyTorch's CPU build first, not PyPI's CUDA one.
CPU_FIRST = ("pip install 'drrac-gym[train]' (without a GPU, first: pip install torch "
             "--index-url https://download.pytorch.org/whl/cpu)")


def run(*argv):
    """``drrac-gym ARGV``: its exit code (SystemExit included)."""
    try:
        return main(list(argv))
    except SystemExit as exc:
        return exc.code


def evaluate(tmp_path, *argv):
    return run("evaluate", "--out", str(tmp_path / "out"), "--no-progress", "--episodes", "1",
               "--max-episode-steps", "2", *argv)


def one_line_error(capsys, command="evaluate"):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"drrac-gym {command}: error: ")
    return lines[0]


@pytest.fixture(scope="module")
def ppo_zip(tmp_path_factory):
    from stable_baselines3 import PPO

    path = tmp_path_factory.mktemp("ppo") / "ppo.zip"
    env = gym.make("drrac_gym/TwoLink-v0")
    PPO("MlpPolicy", env, n_steps=32, batch_size=32, seed=0, device="cpu").save(path)
    env.close()
    return path


def test_random_bytes_are_not_a_zip(tmp_path, capsys):
    path = tmp_path / "model.zip"
    path.write_bytes(bytes(range(256)) * 20)
    assert evaluate(tmp_path, "--policy", str(path)) == 2
    assert "is not a zip file" in one_line_error(capsys)


@pytest.mark.parametrize("keep", [0.5, -100])
def test_a_truncated_zip_is_called_truncated(tmp_path, capsys, keep):
    """Cut in the middle (no central directory) or by its last 100 bytes (zipfile then finds the
    last torch archive's directory, without SB3's 'data')."""
    with open(SHIPPED, "rb") as f:
        data = f.read()
    path = tmp_path / "model.zip"
    path.write_bytes(data[: int(len(data) * keep)] if keep > 0 else data[:keep])
    assert evaluate(tmp_path, "--policy", str(path), "--algo", "sac") == 2
    assert "is a truncated or damaged zip file" in one_line_error(capsys)


@pytest.mark.parametrize("how", [("--algo", "sac"), ("prefix",)])
def test_a_wrong_algorithm_for_a_zip(tmp_path, capsys, ppo_zip, how):
    policy = f"sac:{ppo_zip}" if how == ("prefix",) else str(ppo_zip)
    extra = () if how == ("prefix",) else how
    assert evaluate(tmp_path, "--policy", policy, *extra) == 2
    line = one_line_error(capsys)
    assert "policy 'ppo' is a PPO model, not SAC" in line and "leave out" in line


def test_a_zip_without_the_train_extra_names_the_pip_install(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # import fails as if absent
    assert evaluate(tmp_path, "--policy", SHIPPED) == 2
    line = one_line_error(capsys)
    assert "needs the 'train' extra (stable_baselines3 is not installed)" in line
    assert line.endswith(CPU_FIRST)


def test_train_without_the_train_extra_names_the_pip_install(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)
    assert run("train", "--out", str(tmp_path), "--timesteps", "10") == 2
    line = one_line_error(capsys, "train")
    assert line == ("drrac-gym train: error: drrac-gym train needs the 'train' extra "
                    "(stable_baselines3 is not installed): " + CPU_FIRST)


def test_workers_above_the_cores_are_capped_with_a_notice(tmp_path, capsys):
    cores = available_cores()
    assert evaluate(tmp_path, "--policy", "goal", "--workers", str(cores + 98)) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [(f"drrac-gym evaluate: note: --workers {cores + 98} is more than the {cores} "
                    f"CPU core(s) here; running {cores}")]


def test_an_env_kwarg_typo_gets_a_did_you_mean(tmp_path, capsys):
    assert evaluate(tmp_path, "--env-kwargs", "max_sped=0.5") == 2
    assert "unknown env kwarg(s) 'max_sped' (did you mean 'max_speed'?)" in one_line_error(capsys)


def test_a_reset_option_typo_reads_as_a_name_not_a_list():
    env = gym.make("drrac_gym/TwoLink-v0")
    with pytest.raises(ValueError) as err:
        env.reset(options={"gaol": [0.0, 1.0]})
    assert str(err.value) == ("unknown reset option(s) 'gaol' (did you mean 'goal'?); allowed: "
                              "q0, qd0, ee0, branch, goal")


def test_two_models_of_one_name_need_labels_and_labels_name_them(tmp_path, capsys):
    for run_dir in ("a", "b"):
        (tmp_path / run_dir).mkdir()
        shutil.copy(SHIPPED, tmp_path / run_dir / "model.zip")
    first, second = str(tmp_path / "a" / "model.zip"), str(tmp_path / "b" / "model.zip")
    assert evaluate(tmp_path, "--policy", first, second) == 2
    line = one_line_error(capsys)
    assert "policies must have distinct names, got model, model: name them with LABEL=" in line
    kwargs = ("--env-kwargs", "action_mode=goal_offset", "action_scale=0.5")
    assert evaluate(tmp_path, "--policy", f"run_a={first}", f"run_b={second}", "g=goal",
                    *kwargs) == 0
    table = (tmp_path / "out" / "summary.md").read_text()
    assert all(f"| {label} " in table for label in ("run_a", "run_b", "g"))


def test_an_unknown_pretrained_name_lists_the_shipped_ones(tmp_path, capsys):
    assert evaluate(tmp_path, "--policy", "pretrained:sac_nope") == 2
    line = one_line_error(capsys)
    assert "no pretrained policy 'sac_nope'; shipped: ppo_Puma560Pose-v1_darac" in line
    assert line.endswith("(drrac-gym list shows them)")


@pytest.mark.parametrize("argv, needle", [
    (("--env-kwargs", "action_mode=delta"),
     "--env-kwargs action_mode='delta', but policy 'sac_TwoLink-v1_darac' ("),
    (("--env", "drrac_gym/TwoLink-v0"),
     ("was trained on drrac_gym/TwoLink-v1, not drrac_gym/TwoLink-v0: give --env "
     "drrac_gym/TwoLink-v1")),
    (("--env", "drrac_gym/Puma560Position-v1"),
     ("was trained on drrac_gym/TwoLink-v1, not drrac_gym/Puma560Position-v1: give --env "
     "drrac_gym/TwoLink-v1")),
])
def test_a_learned_policy_outside_its_trained_env_is_refused(tmp_path, capsys, argv, needle):
    assert evaluate(tmp_path, "--policy", "pretrained:sac_TwoLink-v1_darac", *argv) == 2
    assert needle in one_line_error(capsys)


def test_policies_trained_in_different_envs_are_refused_together(tmp_path, capsys):
    import json

    other = tmp_path / "other.zip"
    shutil.copy(SHIPPED, other)
    with open(SHIPPED[:-4] + ".json") as f:
        manifest = json.load(f)
    manifest["env_kwargs"]["action_scale"] = 0.3
    (tmp_path / "other.json").write_text(json.dumps(manifest))
    assert evaluate(tmp_path, "--policy", "pretrained:sac_TwoLink-v1_darac", str(other)) == 2
    line = one_line_error(capsys)
    assert "policy 'other' (" in line and "was trained with action_scale=0.3, policy " \
        "'sac_TwoLink-v1_darac' with action_scale=0.004: evaluate them apart" in line


def test_a_model_without_manifest_in_an_env_of_other_spaces_is_refused(tmp_path, capsys):
    """No manifest to say where it was trained: the spaces decide (a two-link policy has a
    13-number observation and a 2-number action; the PUMA position env 28 and 3)."""
    bare = tmp_path / "bare.zip"
    shutil.copy(SHIPPED, bare)
    assert evaluate(tmp_path, "--env", "drrac_gym/Puma560Position-v1", "--policy", str(bare)) == 2
    assert "observation space" in one_line_error(capsys)
