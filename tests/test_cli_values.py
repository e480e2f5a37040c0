"""Issue 32: every value of the drrac-gym command is checked before any work (one line naming the
flag, exit code 2, no traceback, nothing written), evaluate keeps what ran, 0 means none for the
frequencies, runs that cannot learn say so, messages point to the right flag; and the library's
edges (ArmController, compute_reward), the docs and the packaging items."""

from __future__ import annotations

import ast
import csv
import json
import re
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from drrac_gym.cli import main
from drrac_gym.envs import ENV_SPECS

try:
    import tomllib
except ImportError:  # Python 3.10: the dev extra's tomli
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
TINY = "policy_kwargs=dict(net_arch=[8])"


def run(*argv: str) -> int:
    try:
        return main(list(argv))
    except SystemExit as exc:
        return exc.code


def one_line(capsys, command: str) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"drrac-gym {command}: error: "), err
    return lines[0]


def nothing_in(folder: Path) -> bool:
    return not folder.exists() or not any(folder.iterdir())


# --------------------------------------------------------------------------- bad values, corpus
EVALUATE = [
    # the issue's
    (("--episodes", "0"), "argument --episodes: must be an integer >= 1, got 0"),
    (("--env", "CartPole-v1"), "argument --env: 'CartPole-v1' is not a drrac_gym env"),
    (("--env-kwargs", "controler=darac"), "did you mean the flag --controller?"),
    (("--env-kwargs", "obs_mode='dict'", "--policy", "goal"),
     "policy 'goal': the scripted baselines read the flat observation"),
    # more
    (("--episodes", "-3"), "argument --episodes: must be an integer >= 1, got -3"),
    (("--episodes", "2.5"), "argument --episodes: must be an integer >= 1, got '2.5'"),
    (("--episodes", "1e400"), "argument --episodes: must be an integer >= 1"),
    (("--seed", "-1"), "argument --seed: must be an integer >= 0, got -1"),
    (("--seed", "nan"), "argument --seed: must be an integer >= 0, got 'nan'"),
    (("--workers", "0"), "argument --workers: must be an integer >= 1, got 0"),
    (("--max-episode-steps", "0"), "argument --max-episode-steps: must be an integer >= 1"),
    (("--margin", "-0.01"), "argument --margin: must be a finite number >= 0, got -0.01"),
    (("--margin", "inf"), "argument --margin: must be a finite number >= 0, got inf"),
    (("--margin", "abc"), "argument --margin: must be a finite number >= 0, got 'abc'"),
    (("--video", "-2"), "argument --video: must be an integer >= 0, got -2"),
    (("--env", ""), "argument --env: unknown env id ''"),
    (("--env-kwargs", "max_episode_steps=5"), "give max_episode_steps with --max-episode-steps"),
    (("--env-kwargs", "=3"), "--env-kwargs: expected key=value, got '=3'"),
    (("--env-kwargs", "kp='high'"), "kp"),
    (("--env-kwargs", "max_speed=nan"), "max_speed"),
    (("--env-kwargs", "control_period=0.0051"), "control_period"),
    (("--policy", "detour:margin=x"), "policy 'detour:margin=x': margin must be a number (m), got 'x'"),
    (("--reference", "nope"), "unknown reference policy 'nope'"),
    (("--controller", "drrac", "drrac"), "controllers given twice"),
]


@pytest.mark.parametrize("argv, needle", EVALUATE)
def test_evaluate_refuses_bad_values_in_one_line(tmp_path, capsys, argv, needle):
    out = tmp_path / "out"
    assert run("evaluate", "--out", str(out), "--no-progress", "--episodes", "1",
               "--max-episode-steps", "2", *argv) == 2
    assert needle in one_line(capsys, "evaluate")
    assert nothing_in(out)


TRAIN = [
    # the issue's
    (("--n-envs", "0"), "argument --n-envs: must be an integer >= 1, got 0"),
    (("--eval-episodes", "0"), "argument --eval-episodes: must be an integer >= 1, got 0"),
    (("--threads", "0"), "argument --threads: must be an integer >= 1, got 0"),
    (("--seed", "-1"), "argument --seed: must be an integer >= 0, got -1"),
    (("--timesteps", "-5"), "argument --timesteps: must be an integer >= 1, got -5"),
    (("--timesteps", "0"), "argument --timesteps: must be an integer >= 1, got 0"),
    (("--max-minutes", "-1"), "argument --max-minutes: must be a finite number > 0, got -1.0"),
    (("--final-eval-episodes", "-1"), "argument --final-eval-episodes: must be an integer >= 0"),
    (("--checkpoint-freq", "-1"),
     "argument --checkpoint-freq: must be an integer >= 0 (0: none), got -1"),
    (("--eval-freq", "-1"), "argument --eval-freq: must be an integer >= 0 (0: none), got -1"),
    (("--hyperparams", "learning_rat=0.001"),
     "unknown sac hyperparameter(s) 'learning_rat' (did you mean 'learning_rate'?)"),
    (("--hyperparams", "learning_rate=-1"), "SAC refuses them (Invalid learning rate: -1.0)"),
    (("--hyperparams", "batch_size=abc"),
     "--hyperparams batch_size='abc': SAC takes batch_size of type int"),
    # more
    (("--timesteps", "1.5"), "argument --timesteps: must be an integer >= 1, got '1.5'"),
    (("--n-envs", "two"), "argument --n-envs: must be an integer >= 1, got 'two'"),
    (("--vec-threads", "0"), "argument --vec-threads: must be an integer >= 1, got 0"),
    (("--verbose", "3"), "argument --verbose: must be an integer in [0, 2], got 3"),
    (("--max-minutes", "nan"), "argument --max-minutes: must be a finite number > 0, got nan"),
    (("--eval-seed", "-7"), "argument --eval-seed: must be an integer >= 0, got -7"),
    (("--demo-seed", "x"), "argument --demo-seed: must be an integer >= 0, got 'x'"),
    (("--algo", "a2c"), "argument --algo: unknown algorithm 'a2c'; allowed: ppo, sac, td3"),
    (("--env", "CartPole-v1"), "argument --env: 'CartPole-v1' is not a drrac_gym env"),
    (("--hyperparams", "gamma=True"), "SAC takes gamma of type float"),
    (("--hyperparams", "n_steps=8", "--algo", "ppo", "--hyperparams", "n_step=8"),
     "'n_step' (did you mean 'n_steps'?)"),
    (("--hyperparams", "batch_size"), "--hyperparams: expected key=value, got 'batch_size'"),
    (("--keep", "best", "--eval-freq", "0"), "--keep best needs evaluations: give --eval-freq > 0"),
]


@pytest.mark.parametrize("argv, needle", TRAIN)
def test_train_refuses_bad_values_in_one_line(tmp_path, capsys, argv, needle):
    out = tmp_path / "out"
    assert run("train", "--out", str(out), "--no-progress", *argv) == 2
    assert needle in one_line(capsys, "train")
    assert nothing_in(out)


SWEEP = [
    (("--eval-freq", "-1"), "argument --eval-freq: must be an integer >= 0 (0: none), got -1"),
    (("--reps", "0"), "argument --reps: must be an integer >= 1, got 0"),
    (("--n-envs", "0"), "argument --n-envs: must be an integer >= 1, got 0"),
    (("--eval-seed", "-1"), "argument --eval-seed: must be an integer >= 0, got -1"),
    (("--curve-episodes", "0"), "argument --curve-episodes: must be an integer >= 1, got 0"),
]


@pytest.mark.parametrize("argv, needle", SWEEP)
def test_sweep_refuses_bad_values_in_one_line(tmp_path, capsys, argv, needle):
    out = tmp_path / "out"
    assert run("sweep", "--out", str(out), "--env", "TwoLink-v1", *argv) == 2
    assert needle in one_line(capsys, "sweep")
    assert not out.exists()


def test_a_corrupt_conf_file_is_named_not_spelt_out(tmp_path, capsys):
    conf = tmp_path / "corrupt.zip"
    conf.write_bytes(b"this is no yaml mapping\x00\xff" * 10)
    assert run("train", "--out", str(tmp_path / "out"), "--conf-file", str(conf)) == 2
    line = one_line(capsys, "train")
    assert "is no rl-zoo3 hyperparameter file" in line and "t, h, i, s" not in line


# --------------------------------------------------------------------------- --out and --save-as
@pytest.mark.parametrize("command", [("evaluate", "--no-progress"), ("reproduce", "--quick"),
                                     ("train",), ("sweep",)])
@pytest.mark.parametrize("where", ["file", "inside a file", "impossible"])
def test_an_output_folder_that_cannot_be_is_refused_before_work(tmp_path, capsys, command, where):
    (tmp_path / "f").write_text("keep me")
    out = {"file": tmp_path / "f", "inside a file": tmp_path / "f" / "sub",
           "impossible": Path("/proc/nope/out")}[where]
    assert run(*command, "--out", str(out)) == 2
    line = one_line(capsys, command[0])
    assert "argument --out: " in line
    assert (tmp_path / "f").read_text() == "keep me"


def test_a_save_as_that_cannot_be_is_refused_and_a_good_out_stays_unmade(tmp_path, capsys):
    out = tmp_path / "deep" / "out"
    for bad, needle in ((tmp_path, "is a folder, not a file"),
                        (Path("/proc/nope/x.zip"), "cannot create '/proc/nope'")):
        assert run("train", "--out", str(out), "--save-as", str(bad)) == 2
        assert needle in one_line(capsys, "train")
    assert not (tmp_path / "deep").exists()  # checking --out made nothing


# --------------------------------------------------------------------------- evaluate keeps what ran
ARGS = ("--controller", "darac", "drrac", "--policy", "goal", "detour", "--max-episode-steps", "3",
        "--no-progress")


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_an_interrupted_evaluation_keeps_its_episodes_and_resume_finishes_it(
        tmp_path, capsys, monkeypatch):
    """Ctrl-C after 3 of 8 episodes: those 3 are in episodes.csv; --resume runs the 5 others, and
    every output is the one of an uninterrupted run, bit for bit."""
    from drrac_gym.evaluation import runner

    whole, part = tmp_path / "whole", tmp_path / "part"
    assert run("evaluate", "--out", str(whole), "--episodes", "2", *ARGS) == 0
    real, calls = runner.run_episode, []

    def interrupted(*args, **kwargs):
        if len(calls) == 3:
            raise KeyboardInterrupt
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(runner, "run_episode", interrupted)
    assert run("evaluate", "--out", str(part), "--episodes", "2", *ARGS) == 130
    assert "--resume" in capsys.readouterr().err
    assert len(_rows(part / "episodes.csv")) == 3
    monkeypatch.setattr(runner, "run_episode", real)
    assert run("evaluate", "--out", str(part), "--episodes", "2", "--resume", *ARGS) == 0
    assert "3 of 8 episodes are in" in capsys.readouterr().err
    for name in ("episodes.csv", "summary.csv", "summary.json", "summary.md"):
        assert (part / name).read_text() == (whole / name).read_text(), name


def test_resume_adds_episodes_and_refuses_another_evaluation(tmp_path, capsys, monkeypatch):
    from drrac_gym.evaluation import runner

    out = tmp_path / "out"
    assert run("evaluate", "--out", str(out), "--episodes", "1", *ARGS) == 0
    ran = []
    real = runner.run_episode
    monkeypatch.setattr(runner, "run_episode", lambda *a, **k: ran.append(1) or real(*a, **k))
    assert run("evaluate", "--out", str(out), "--episodes", "2", "--resume", *ARGS) == 0
    assert len(ran) == 4 and len(_rows(out / "episodes.csv")) == 8
    capsys.readouterr()
    assert run("evaluate", "--out", str(out), "--episodes", "2", "--resume", "--seed", "9",
               *ARGS) == 2
    assert "holds episodes of another evaluation (its seed differ)" in one_line(capsys, "evaluate")


def test_each_policy_is_resolved_once(tmp_path, monkeypatch):
    """The --policy values are resolved into PolicySource values once, which the evaluation
    carries down to the episodes (no second resolution on the way)."""
    from drrac_gym.evaluation import command, config, policies

    calls = []
    real = policies.resolve_policy

    def counted(spec):
        calls.append(spec)
        return real(spec)

    for module in (command, config, policies):
        monkeypatch.setattr(module, "resolve_policy", counted)
    assert run("evaluate", "--out", str(tmp_path), "--episodes", "2", *ARGS) == 0
    assert calls == ["goal", "detour"]


# --------------------------------------------------------------------------- train
def test_eval_freq_0_means_no_evaluation_and_a_run_that_cannot_learn_says_so(tmp_path, capsys):
    out = tmp_path / "run"
    assert run("train", "--algo", "sac", "--timesteps", "20", "--eval-freq", "0",
               "--checkpoint-freq", "0", "--final-eval-episodes", "0", "--no-progress",
               "--hyperparams", TINY, "--out", str(out)) == 0
    err = capsys.readouterr().err
    assert ("drrac-gym train: warning: --timesteps 20 <= learning_starts 2000: this run takes no "
            "gradient step") in err
    assert (out / "model.zip").is_file()
    assert not (out / "evaluations.csv").exists() and not (out / "best_model.zip").exists()


# --------------------------------------------------------------------------- library edges
@pytest.mark.parametrize("target, needle", [
    (np.zeros(3), "target must have shape (2,), got shape (3,)"),
    (np.array([np.nan, 0.5]), "target must be finite"),
    ("0.5", "target must be numeric"),
])
def test_arm_controller_names_a_bad_target(target, needle):
    env = gym.make("drrac_gym/TwoLink-v0")
    env.reset(seed=0)
    controller = env.unwrapped.controller
    with pytest.raises(ValueError) as err:
        controller.tick(target)
    assert needle in str(err.value)
    env.close()


@pytest.mark.parametrize("achieved, desired, needle", [
    (np.zeros(3), np.zeros(2), "achieved_goal must have shape (2,) or (batch, 2), got shape (3,)"),
    (np.zeros(2), np.zeros((4, 3)), "desired_goal must have shape (2,) or (batch, 2)"),
    (np.zeros((1, 1, 2)), np.zeros(2), "achieved_goal must have shape"),
    (np.array([np.inf, 0.0]), np.zeros(2), "achieved_goal must be finite"),
])
def test_compute_reward_names_a_wrongly_shaped_goal(achieved, desired, needle):
    env = gym.make("drrac_gym/TwoLink-v1", obs_mode="dict")
    _, info = env.reset(seed=0)
    with pytest.raises(ValueError) as err:
        env.unwrapped.compute_reward(achieved, desired, info)
    assert needle in str(err.value)
    env.close()


def test_a_type_error_of_the_env_has_no_gymnasium_suffix():
    with pytest.raises(TypeError) as err:
        gym.make("drrac_gym/TwoLink-v0", max_sped=0.5)
    assert "did you mean 'max_speed'" in str(err.value)
    assert "was raised from the environment creator" not in str(err.value)


def test_the_lab_makes_v0_without_gymnasium_s_out_of_date_note():
    from drrac_gym.evaluation.episode import make_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        make_env("drrac_gym/TwoLink-v0", {}, "drrac", None).close()
        gym.make("drrac_gym/TwoLink-v0").close()  # the user's own: Gymnasium's note stays
    notes = [w for w in caught if "is out of date" in str(w.message)]
    assert len(notes) == 1


# --------------------------------------------------------------------------- import structure
def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
    return names


def test_the_evaluation_finds_shipped_policies_as_data_not_by_importing_agents():
    from drrac_gym.agents import pretrained_names, pretrained_path

    from drrac_gym.evaluation import shipped_policies

    for path in (ROOT / "drrac_gym" / "evaluation").glob("*.py"):
        assert not any(n.startswith("drrac_gym.agents") for n in _imports(path)), path
    index = shipped_policies()
    assert list(index) == pretrained_names() and len(index) == 10
    assert all(p.model == pretrained_path(n) and p.manifest["env_id"] in ENV_SPECS
               for n, p in index.items())


def test_the_benchmarks_import_no_cycle():
    bench, batched = (_imports(ROOT / "benchmarks" / f"{n}.py") for n in ("bench", "batched"))
    assert "batched" in bench and "bench" not in batched


def test_lab_function_level_imports_are_for_an_extra_and_say_which():
    """In the lab's modules, an import inside a function is of an optional extra, with a comment
    naming it (on its line, or on its block of imports, or on the line just above that block)."""
    lab = [p for d in ("evaluation", "sweep") for p in (ROOT / "drrac_gym" / d).glob("*.py")]
    lab += [ROOT / "drrac_gym" / f"{n}.py" for n in
            ("cli", "cli_types", "reproduce", "scenarios", "figures", "video")]
    lab += sorted((ROOT / "agents").glob("*.py"))
    for path in lab:
        lines = path.read_text().splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for inner in ast.walk(node):
                    if isinstance(inner, (ast.Import, ast.ImportFrom)):
                        first = inner.lineno - 1
                        while lines[first - 1].strip().startswith(("import ", "from ")):
                            first -= 1
                        block = "\n".join(lines[first - 1:inner.lineno])  # and the line above
                        assert re.search(r"the '\w+' extra", block), (
                            f"{path.name}:{inner.lineno}: {lines[inner.lineno - 1].strip()}")


def test_the_command_imports_without_the_train_extra():
    code = ("import sys; sys.modules.update(dict.fromkeys(['torch', 'stable_baselines3', 'ray', "
            "'rliable'])); import drrac_gym.cli; print('ok')")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=False)
    assert proc.stdout.strip() == "ok", proc.stderr


# --------------------------------------------------------------------------- docs and packaging
def test_version_and_a_help_without_raw_markup(capsys):
    from drrac_gym import __version__

    assert run("--version") == 0
    assert capsys.readouterr().out.strip() == f"drrac-gym {__version__}"
    assert run("--help") == 0
    assert "``" not in capsys.readouterr().out


def test_every_env_page_is_committed_current_and_in_the_nav():
    from drrac_gym.envs.docstrings import env_page

    nav = (ROOT / "mkdocs.yml").read_text()
    for env_id in ENV_SPECS:
        name = env_id.split("/")[1]
        page = ROOT / "docs" / "envs" / f"{name}.md"
        assert page.read_text() == env_page(env_id), f"run python docs/hooks/env_pages.py ({name})"
        assert f"envs/{name}.md" in nav


def test_the_docs_say_what_the_code_does():
    training = (ROOT / "docs" / "training.md").read_text()
    assert "SubprocVecEnv" not in training and "batched vector env" in training
    for page in ("training.md", "sweeps.md"):
        assert "](learned/)" not in (ROOT / "docs" / page).read_text()
    readme = (ROOT / "README.md").read_text()
    assert "./drrac-gym" not in readme and "7–8 minutes" in readme


def test_every_folder_with_package_data_is_a_listed_package():
    """setuptools warns of package data in a folder that is not in ``packages``."""
    setuptools = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    packages = set(setuptools["packages"])
    for package, patterns in setuptools["package-data"].items():
        assert package in packages
        for pattern in patterns:
            if "/" in pattern:
                assert f"{package}.{pattern.rsplit('/', 1)[0].replace('/', '.')}" in packages


def test_summary_json_records_the_policies_as_given(tmp_path):
    assert run("evaluate", "--out", str(tmp_path), "--episodes", "1", *ARGS) == 0
    config = json.loads((tmp_path / "summary.json").read_text())["config"]
    assert config["policies"] == ["goal", "detour"]
