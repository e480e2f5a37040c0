"""drrac-gym evaluate: paired design, outputs, statistics, workers, SB3 models and bad input."""

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from drrac_gym.cli import main
from drrac_gym.evaluation import (
    EvalConfig,
    detect_algo,
    evaluate,
    summarize,
    t_quantile_975,
    validate_config,
)
from drrac_gym.evaluation.episode import make_env
from drrac_gym.evaluation.oracle import OraclePolicy, Plan
from drrac_gym.evaluation.policies import POLICY_FORMS, make_policy, resolve_policy
from drrac_gym.evaluation.stats import best_scripted

SHORT = ["--episodes", "3", "--max-episode-steps", "6", "--no-progress"]


def run_cli(out, *extra):
    return main(["evaluate", "--out", str(out), *SHORT, *extra])


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_outputs_and_paired_design(tmp_path, capsys):
    assert run_cli(tmp_path, "--policy", "goal", "projected", "detour", "--seed", "5",
                   "--reference", "goal") == 0
    printed = capsys.readouterr().out
    assert "fluctuation_count" in printed and "projected − goal" in printed
    rows = read_csv(tmp_path / "episodes.csv")
    assert len(rows) == 2 * 3 * 3
    for key in ("env", "controller", "policy", "episode", "seed", "goal_0", "goal_1", "reachable",
                "fluctuation_count", "self_motion", "return", "success", "success_time", "cost"):
        assert key in rows[0]
    # Paired: episode i has seed 5 + i and the same goal in every (controller, policy).
    by_episode = {}
    for r in rows:
        assert int(r["seed"]) == 5 + int(r["episode"])
        by_episode.setdefault(r["episode"], set()).add((r["goal_0"], r["goal_1"]))
    assert all(len(goals) == 1 for goals in by_episode.values())
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["reference"] == {"darac": "goal", "drrac": "goal"}
    assert summary["confidence"] == 0.95
    rec = next(s for s in summary["summary"] if s["controller"] == "darac"
               and s["policy"] == "goal" and s["metric"] == "return")
    values = [float(r["return"]) for r in rows if r["controller"] == "darac"
              and r["policy"] == "goal"]
    assert rec["n"] == 3 and rec["mean"] == pytest.approx(np.mean(values))
    kinds = {r["kind"] for r in read_csv(tmp_path / "summary.csv")}
    assert kinds == {"mean", "paired_difference"}
    md = (tmp_path / "summary.md").read_text()
    assert "| controller" in md and "Paired differences" in md


def test_workers_give_bitwise_identical_results(tmp_path):
    a, b = tmp_path / "w1", tmp_path / "w2"
    assert run_cli(a, "--workers", "1", "--policy", "goal", "detour") == 0
    assert run_cli(b, "--workers", "2", "--policy", "goal", "detour") == 0
    for name in ("episodes.csv", "summary.csv", "summary.md"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    ja, jb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    ja.pop("config"), jb.pop("config")
    assert ja == jb


def test_sb3_zip_policy(tmp_path):
    import gymnasium as gym
    from stable_baselines3 import PPO

    env = gym.make("drrac_gym/TwoLink-v0")
    PPO("MlpPolicy", env, n_steps=32, batch_size=32, seed=0, device="cpu").save(tmp_path / "ppo")
    env.close()
    path = str(tmp_path / "ppo.zip")
    assert detect_algo(path) == "PPO"
    rows = evaluate(EvalConfig(controllers=("drrac",), policies=("goal", path), episodes=1,
                               max_episode_steps=3))
    assert [r["policy"] for r in rows] == ["goal", "ppo"]
    assert all(r["steps"] == 3 for r in rows)


def test_summary_statistics_known_values():
    rows = [{"controller": "c", "policy": p, "episode": i, "return": v, "settling_time": s}
            for p, vals in (("a", [1.0, 2.0, 3.0]), ("b", [2.0, 4.0, 9.0]))
            for i, (v, s) in enumerate(zip(vals, [None, 1.0, 2.0]))]
    stats = summarize(rows)
    rec = next(r for r in stats["summary"] if r["policy"] == "a" and r["metric"] == "return")
    assert rec["mean"] == 2.0 and rec["std"] == 1.0
    assert rec["ci_high"] - 2.0 == pytest.approx(4.302652730 / math.sqrt(3))
    st = next(r for r in stats["summary"] if r["policy"] == "a" and r["metric"] == "settling_time")
    assert st["n"] == 2  # the None is left out
    diff = next(r for r in stats["paired"] if r["metric"] == "return")
    assert diff["reference"] == "a" and diff["mean"] == pytest.approx(3.0)  # diffs 1, 2, 6


def test_t_quantile():
    assert t_quantile_975(1) == pytest.approx(12.7062, abs=1e-4)
    assert t_quantile_975(30) == pytest.approx(2.0423, abs=1e-4)
    assert t_quantile_975(31) == pytest.approx(2.0395, abs=1e-4)
    assert t_quantile_975(60) == pytest.approx(2.0003, abs=1e-4)
    assert t_quantile_975(100000) == pytest.approx(1.95999, abs=1e-4)


@pytest.mark.parametrize("args, needle", [
    (["--env", "Nope-v0"], "unknown env id 'Nope-v0'; allowed: drrac_gym/TwoLink-v0"),
    (["--policy", "goal", "bogus"], "unknown policy 'bogus'; allowed: goal, projected, detour"),
    (["--policy", "/nonexistent/model.zip"], "policy file not found"),
    (["--controller", "foo"], "unknown controller 'foo'; allowed: rac, darac, drrac"),
    (["--env-kwargs", "foo=1"], "unknown env kwarg(s) 'foo' for drrac_gym/TwoLink-v0; allowed:"),
    (["--env-kwargs", "kp=-1"], "kp"),
    (["--algo", "XYZ"], "unknown algorithm 'XYZ'; allowed: A2C"),
    (["--workers", "0"], "argument --workers: must be an integer >= 1, got 0"),
    (["--bogus"], "unrecognized arguments: --bogus"),
    (["--episodes", "x"], "argument --episodes: must be an integer >= 1, got 'x'"),
    (["--video", "-1"], "argument --video: must be an integer >= 0, got -1"),
])
def test_bad_input_one_line_exit_2(tmp_path, capsys, args, needle):
    try:
        code = main(["evaluate", "--out", str(tmp_path), "--no-progress", *args])
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_video_records_the_first_episodes_of_every_pair(tmp_path):
    iio = pytest.importorskip("imageio.v3", reason="needs the 'video' extra")
    assert run_cli(tmp_path, "--controller", "drrac", "--policy", "goal", "detour", "--video",
                   "2", "--env-kwargs", "width=64", "height=48") == 0
    videos = tmp_path / "videos"
    assert sorted(p.name for p in videos.iterdir()) == [
        "drrac-detour-ep000.mp4", "drrac-detour-ep001.mp4",
        "drrac-goal-ep000.mp4", "drrac-goal-ep001.mp4"]
    steps = {int(r["steps"]) for r in read_csv(tmp_path / "episodes.csv")
             if r["policy"] == "goal" and r["episode"] == "0"}
    frames = iio.imread(videos / "drrac-goal-ep000.mp4", index=None)
    assert frames.shape == (1 + steps.pop(), 48, 64, 3)  # the reset and every step


def test_bad_input_subprocess_has_no_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "drrac_gym.cli", "evaluate", "--policy", "nope", "--out",
         str(tmp_path)], capture_output=True, text=True, timeout=120, check=False,
    )
    assert proc.returncode == 2
    expected = ("drrac-gym evaluate: error: unknown policy 'nope'; allowed: goal, projected, "
                f"detour, oracle, or {POLICY_FORMS}")
    assert proc.stderr.strip().splitlines() == [expected]


def test_pose_env_accepts_the_base_class_kwargs():
    """Puma560PoseEnv takes the base env's kwargs through **kwargs; --env-kwargs must too."""
    validate_config(EvalConfig(env_id="drrac_gym/Puma560Pose-v0", controllers=("drrac",),
                               policies=("goal",), env_kwargs={"max_speed": 0.1}))


# ----------------------------------------------------------------------------- rl-zoo3 run folders
def zoo_run(root, normalize=True, stats=True):
    """An rl-zoo3 run folder as ``python -m rl_zoo3.train`` leaves it (``logs/sac/<env>_1`` with
    ``<env>.zip`` and ``<env>/{args,config}.yml``, dumped ``OrderedDict`` s, and
    ``vecnormalize.pkl``), holding the shipped two-link DARAC policy."""
    import shutil
    from collections import OrderedDict

    import yaml
    from drrac_gym.agents import pretrained_path

    name = "sac_TwoLink-v1_darac"
    run = root / "logs" / "sac" / "drrac_gym-TwoLink-v1_1"
    params = run / "drrac_gym-TwoLink-v1"
    params.mkdir(parents=True)
    shutil.copy(pretrained_path(name), run / "drrac_gym-TwoLink-v1.zip")
    if stats:
        shutil.copy(pretrained_path(name)[:-4] + "_vecnormalize.pkl", params / "vecnormalize.pkl")
    args = OrderedDict([("algo", "sac"), ("env", "drrac_gym/TwoLink-v1"), ("env_kwargs", {
        "controller": "darac", "action_mode": "projected_offset", "action_scale": 0.004}),
        ("seed", 0)])
    config = OrderedDict([("normalize", "dict(norm_obs=True, norm_reward=True)" if normalize
                           else False), ("policy", "MlpPolicy")])
    (params / "args.yml").write_text(yaml.dump(args))
    (params / "config.yml").write_text(yaml.dump(config))
    assert (params / "args.yml").read_text().startswith("!!python/object/apply:collections.OrderedDict")
    return run


def zoo_rows(policy, **kwargs):
    config = EvalConfig(env_id="drrac_gym/TwoLink-v1", controllers=("darac",), policies=(policy,),
                        episodes=2, seed=3, max_episode_steps=20, **kwargs)
    return [{k: v for k, v in r.items() if k != "policy"} for r in evaluate(config)]


def test_a_zoo_run_folder_is_its_model_env_kwargs_and_vecnormalize(tmp_path):
    """The run folder evaluates bit for bit as the shipped policy it holds (same model,
    statistics and env kwargs); without its vecnormalize.pkl it does not."""
    from drrac_gym.evaluation import resolve_policy

    run = zoo_run(tmp_path)
    source = resolve_policy(str(run))
    assert source.label == "drrac_gym-TwoLink-v1_1" and source.algo == "SAC"
    assert source.vecnormalize == str(run / "drrac_gym-TwoLink-v1" / "vecnormalize.pkl")
    assert source.env_id == "drrac_gym/TwoLink-v1"
    assert source.env_kwargs["action_mode"] == "projected_offset"
    inside = resolve_policy(str(run / "drrac_gym-TwoLink-v1.zip"))  # the zip itself: the same
    assert (inside.vecnormalize, inside.env_kwargs) == (source.vecnormalize, source.env_kwargs)
    shipped = zoo_rows("pretrained:sac_TwoLink-v1_darac")
    assert zoo_rows(str(run)) == shipped
    assert zoo_rows(str(zoo_run(tmp_path / "bare", stats=False))) != shipped


def test_a_zoo_run_that_does_not_normalise_ignores_stray_statistics(tmp_path):
    from drrac_gym.evaluation import resolve_policy

    assert resolve_policy(str(zoo_run(tmp_path, normalize=False))).vecnormalize is None


def test_bad_run_folders_are_one_line(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    run = zoo_run(tmp_path / "nomodel")
    (run / "drrac_gym-TwoLink-v1.zip").unlink()
    for folder, needle in ((tmp_path / "empty", "is no rl-zoo3 run folder"),
                           (run, "has no model (drrac_gym-TwoLink-v1.zip or best_model.zip)")):
        code = main(["evaluate", "--out", str(tmp_path / "out"), "--no-progress", "--policy",
                     str(folder)])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and needle in err[0]


# ----------------------------------------------------------------------------- issue 29


def test_a_baseline_takes_its_margin_as_an_argument():
    source = resolve_policy("detour:margin=0.01")
    assert (source.baseline, source.label, dict(source.options)) == (
        "detour", "detour:margin=0.01", {"margin": 0.01})
    env = make_env("drrac_gym/TwoLink-v1", {}, "darac", None)
    assert make_policy(source, env, None, 0.002).margin == 0.01  # its own over --margin
    assert make_policy("projected", env, None, 0.002).margin == 0.002
    assert make_policy("projected", env, None, None).margin == 0.003


@pytest.mark.parametrize("spec, words", [
    ("goal:margin=0.01", "goal takes no arguments"),
    ("detour:width=0.01", "unknown argument 'width=0.01'; detour takes margin"),
    ("detour:margin=abc", "margin must be a number"),
    ("projected:margin=-0.1", "margin (m) must be a finite number >= 0"),
    ("detour:margin=0.9", "margin must be in"),
])
def test_a_bad_policy_argument_is_one_line_and_exit_2(spec, words, capsys):
    code = main(["evaluate", "--env", "drrac_gym/TwoLink-v1", "--policy", spec,
                 "--episodes", "1", "--no-progress", "--out", "/tmp/never-written"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and words in err, err


def test_the_oracle_is_never_below_a_scripted_baseline():
    config = EvalConfig(env_id="drrac_gym/TwoLink-v1", controllers=("darac",),
                        policies=("oracle", "goal", "projected", "detour:margin=0.01"),
                        episodes=3, seed=5000)
    rows = evaluate(config)
    by_episode: dict[int, dict[str, float]] = {}
    for row in rows:
        by_episode.setdefault(row["episode"], {})[row["policy"]] = row["return"]
        assert "success" in row and "success_time" in row and "cost" in row
    for returns in by_episode.values():
        assert returns["oracle"] >= max(v for k, v in returns.items() if k != "oracle")
    # Its search holds each baseline's own episode, bit for bit (the twin env is the env).
    env = make_env("drrac_gym/TwoLink-v1", {}, "darac", None)
    oracle = OraclePolicy(env, (("detour", 0.01),))
    obs, _ = env.reset(seed=5000)
    oracle.predict(obs, episode_start=np.array([True]))
    searched = dict(zip(oracle.plans, oracle.returns))
    assert len(oracle.plans) < 20  # affordable: under 20 baseline episodes per episode
    assert searched[Plan("goal")] == by_episode[0]["goal"]
    assert searched[Plan("detour", 0.01)] == by_episode[0]["detour:margin=0.01"]


def test_the_success_oracle_plays_the_best_return_among_its_successful_plans():
    env = make_env("drrac_gym/TwoLink-v1", {}, "darac", None)
    by_return, by_success = OraclePolicy(env), OraclePolicy(env, objective="success")
    for seed in range(5000, 5004):
        obs, _ = env.reset(seed=seed)
        for oracle in (by_return, by_success):
            oracle.predict(obs, episode_start=np.array([True]))
        assert by_success.returns == by_return.returns  # the same search
        assert by_return.plan == by_return.plans[int(np.argmax(by_return.returns))]
        won = [r for r, ok in zip(by_success.returns, by_success.successes) if ok] or \
            by_success.returns
        chosen = by_success.plans.index(by_success.plan)
        assert by_success.returns[chosen] == max(won)
        assert by_success.successes[chosen] == any(by_success.successes)
    for oracle in (by_return, by_success):
        oracle.close()
    with pytest.raises(ValueError, match="objective"):
        OraclePolicy(env, objective="speed")
    env.close()


def test_paired_differences_are_against_the_best_scripted_baseline():
    rows = [{"controller": c, "policy": p, "episode": i, "return": r}
            for c, best in (("darac", "detour"), ("drrac", "goal"))
            for i in range(3)
            for p, r in (("oracle", 0.0), ("goal", -1.0 if best == "goal" else -5.0),
                         ("detour", -1.0 if best == "detour" else -5.0))]
    stats = summarize(rows, scripted=("goal", "detour"))
    assert stats["reference"] == {"darac": "detour", "drrac": "goal"}
    oracle = [r for r in stats["paired"] if r["policy"] == "oracle" and r["metric"] == "return"]
    assert [r["mean"] for r in oracle] == [1.0, 1.0]
    assert summarize(rows, "oracle", ("goal",))["reference"] == {"darac": "oracle",
                                                                 "drrac": "oracle"}


def test_the_best_scripted_baseline_is_the_highest_success_rate_then_the_highest_return():
    def rows(policy, successes, returns):
        return [{"controller": "darac", "policy": policy, "episode": i, "success": s, "return": r}
                for i, (s, r) in enumerate(zip(successes, returns, strict=True))]

    high_return = rows("goal", [False, True], [-1.0, -1.0])
    more_success = rows("detour", [True, True], [-5.0, -5.0])
    tie = rows("projected", [True, True], [-4.0, -4.0])
    assert best_scripted(high_return + more_success, "darac", ("goal", "detour")) == "detour"
    assert best_scripted(high_return + more_success + tie, "darac",
                         ("goal", "detour", "projected")) == "projected"
    no_success = [{k: v for k, v in r.items() if k != "success"} for r in high_return]
    assert best_scripted(no_success + more_success, "darac", ("goal", "detour")) == "detour"
    assert best_scripted(no_success, "darac", ("goal", "detour")) == "goal"
    assert best_scripted(no_success, "drrac", ("goal",)) is None


def test_scripted_policies_command_their_targets_whatever_the_learned_action_mode():
    """A baseline's episodes are the same in a residual action mode whose actions reach only
    4 mm from the projected goal: it runs in the default mode, where its targets are exact."""
    rows = {}
    for kwargs in ({}, {"action_mode": "projected_offset", "action_scale": 0.004}):
        config = EvalConfig(env_id="drrac_gym/TwoLink-v1", controllers=("darac",),
                            policies=("goal", "detour"), episodes=2, seed=100_000,
                            env_kwargs=kwargs)
        rows[bool(kwargs)] = [(r["policy"], r["return"], r["success"]) for r in evaluate(config)]
    assert rows[True] == rows[False]
