"""The shipped policies in ``agents/pretrained/``: manifests, deterministic evaluation, and the
acceptance test of the learned-agents issue (under DARAC the shipped two-link policy beats
``GoalPolicy`` in return and fluctuates less)."""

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
    expected = {f"sac_{env}_{c}" for env in ("TwoLink-v0", "Puma560Position-v0")
                for c in ("darac", "drrac")}
    assert expected <= set(NAMES)
    with pytest.raises(ValueError, match="shipped: .*sac_TwoLink-v0_darac"):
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


def test_darac_two_link_policy_beats_goal_policy():
    name = "sac_TwoLink-v0_darac"
    rows = evaluate(_config(name, ("goal", pretrained_path(name)), ACCEPTANCE_EPISODES,
                            ACCEPTANCE_SEED))
    mean = {(r["policy"], r["metric"]): r["mean"] for r in summarize(rows)["summary"]}
    assert mean[(name, "fluctuation_count")] < mean[("goal", "fluctuation_count")]
    assert mean[(name, "return")] > mean[("goal", "return")]
