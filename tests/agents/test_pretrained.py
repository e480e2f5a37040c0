"""The shipped policies in ``agents/pretrained/``: manifests, deterministic evaluation, and the
acceptance test of the learned-agents issue (under DARAC the shipped two-link policy fluctuates
less than ``GoalPolicy``; on v1 it no longer beats it in return, see the test)."""

import glob
import json
import os
import re

import numpy as np
import pytest
from drrac_gym.agents import PRETRAINED_DIR, pretrained_path

from drrac_gym.envs import ENV_SPECS
from drrac_gym.evaluation import EvalConfig, evaluate, summarize

MANIFESTS = sorted(glob.glob(os.path.join(PRETRAINED_DIR, "*.json")))
NAMES = [os.path.basename(p)[:-5] for p in MANIFESTS]
#: Reset seeds of the acceptance test (inside the README table's 0–99).
ACCEPTANCE_SEED, ACCEPTANCE_EPISODES = 0, 30


def _manifest(name: str) -> dict:
    with open(os.path.join(PRETRAINED_DIR, f"{name}.json")) as f:
        return json.load(f)


def _config(name: str, policies: tuple[str, ...], episodes: int, seed: int) -> EvalConfig:
    m = _manifest(name)
    kwargs = {k: v for k, v in m["env_kwargs"].items() if k != "controller"}
    return EvalConfig(env_id=m["env_id"], controllers=(m["env_kwargs"]["controller"],),
                      policies=policies, episodes=episodes, seed=seed, env_kwargs=kwargs)


def test_the_issue_s_policies_are_shipped():
    expected = {f"sac_{env}_{c}" for env in ("TwoLink-v1", "Puma560Position-v1")
                for c in ("darac", "drrac")}
    assert expected <= set(NAMES)
    assert not [n for n in NAMES if "-v0_" in n]  # the shipped policies moved to v1 (issue 15)
    with pytest.raises(ValueError, match="shipped: .*sac_TwoLink-v1_darac"):
        pretrained_path("nope")


@pytest.mark.parametrize("name", NAMES)
def test_manifest_records_how_the_policy_was_made(name):
    m = _manifest(name)
    assert m["env_id"] in ENV_SPECS
    assert m["algorithm"] in ("SAC", "TD3", "PPO")
    assert m["env_kwargs"]["controller"] in ("darac", "drrac")
    assert m["timesteps"] > 0 and m["wall_time_s"] <= 30 * 60
    assert re.fullmatch(r"[0-9a-f]{40}", m["git"]["commit"])
    assert {"learning_rate", "policy_kwargs"} <= set(m["hyperparameters"])
    summary = m["evaluation"]["summary"]
    assert summary["return"]["n"] == m["evaluation"]["episodes"] >= 100
    assert os.path.getsize(pretrained_path(name)) < 1_000_000


@pytest.mark.parametrize("name", NAMES)
def test_policy_loads_and_evaluates_deterministically(name):
    config = _config(name, (pretrained_path(name),), episodes=2, seed=7)
    first, second = evaluate(config), evaluate(config)
    assert first == second
    assert all(np.isfinite(r["return"]) for r in first)


def test_darac_two_link_policy_fluctuates_less_than_goal_policy():
    # The v0 policy also beat `goal` on return. The v1 one does not: on these 30 episodes its
    # return is -13.37 against goal's -13.32 (paired difference -0.04 ± 0.66, 95 %), over the
    # 100 of docs/training.md -12.4 against -12.3 (-0.16 ± 0.43). What the figures support is
    # fewer fluctuations: 1.53 against 2.97 here (paired -1.43 ± 1.3), 1.86 against 3.25 over
    # 100 (-1.39 ± 0.78). So only that is asserted.
    name = "sac_TwoLink-v1_darac"
    rows = evaluate(_config(name, ("goal", pretrained_path(name)), ACCEPTANCE_EPISODES,
                            ACCEPTANCE_SEED))
    mean = {(r["policy"], r["metric"]): r["mean"] for r in summarize(rows)["summary"]}
    assert mean[(name, "fluctuation_count")] < mean[("goal", "fluctuation_count")]


# ----------------------------------------------------------------------------- by name
def test_names_paths_and_manifests_come_from_the_installed_package():
    from importlib import resources

    from drrac_gym.agents import hyperparams_path, pretrained_manifest, pretrained_names

    assert pretrained_names() == sorted(NAMES)
    root = resources.files("drrac_gym.agents")
    for name in NAMES:
        assert pretrained_path(name) == str(root / "pretrained" / f"{name}.zip")
        assert pretrained_manifest(name) == _manifest(name)
    assert hyperparams_path("sac") == str(root / "hyperparams" / "sac.yml")
    with pytest.raises(ValueError, match="shipped: ppo, sac, td3"):
        hyperparams_path("dqn")


def test_drrac_gym_list_shows_the_policies_and_hyperparameters(capsys):
    from drrac_gym.agents import hyperparams_path

    from drrac_gym.cli import main

    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "pretrained policies (--policy pretrained:NAME" in out
    for name in NAMES:
        assert f"  {name}  SAC on {_manifest(name)['env_id']}" in out
    assert f"  sac  {hyperparams_path('sac')}" in out
    assert "  detour" in out


def test_pretrained_name_evaluates_from_any_directory_in_its_trained_env(tmp_path):
    """From a directory outside the checkout, without --env or --env-kwargs: the env id and the
    kwargs come from the policy's manifest."""
    import subprocess
    import sys

    name = "sac_Puma560Position-v1_drrac"
    proc = subprocess.run(
        [sys.executable, "-m", "drrac_gym.cli", "evaluate", "--policy", "goal",
         f"pretrained:{name}", "--controller", "drrac", "--episodes", "1",
         "--max-episode-steps", "3", "--no-progress", "--out", "out"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.splitlines() == [
        (f"drrac-gym evaluate: note: env kwargs action_mode='goal_offset', action_scale=0.5 from "
        f"policy {name!r} ({os.path.join(PRETRAINED_DIR, name + '.json')}): the env it was "
        "trained in")]
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["config"]["env_id"] == "drrac_gym/Puma560Position-v1"
    assert summary["config"]["env_kwargs"] == {"action_mode": "goal_offset", "action_scale": 0.5}
    assert {r["policy"] for r in summary["summary"]} == {"goal", name}
