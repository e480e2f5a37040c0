"""The shipped policies in ``agents/pretrained/``: each learned cell's best seed of the sweep in
``docs/learned/`` (issue 17), with manifests; deterministic evaluation that gives the sweep's own
rows again."""

import glob
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from drrac_gym.agents import PRETRAINED_DIR, pretrained_path

from drrac_gym.envs import ENV_SPECS
from drrac_gym.evaluation import EvalConfig, evaluate
from tests.agents import first_actions

MANIFESTS = sorted(glob.glob(os.path.join(PRETRAINED_DIR, "*.json")))
NAMES = [os.path.basename(p)[:-5] for p in MANIFESTS]
#: The committed sweep the policies come from.
LEARNED = Path(PRETRAINED_DIR).resolve().parents[1] / "docs" / "learned"
#: Seeds per cell issue 30 asks for (the pose env's PPO: 3).
MIN_SEEDS = {"PPO": 10, "SAC": 10}
POSE_SEEDS = 3


def _manifest(name: str) -> dict:
    with open(os.path.join(PRETRAINED_DIR, f"{name}.json")) as f:
        return json.load(f)


def _config(name: str, policies: tuple[str, ...], episodes: int, seed: int) -> EvalConfig:
    m = _manifest(name)
    kwargs = {k: v for k, v in m["env_kwargs"].items() if k != "controller"}
    return EvalConfig(env_id=m["env_id"], controllers=(m["env_kwargs"]["controller"],),
                      policies=policies, episodes=episodes, seed=seed, env_kwargs=kwargs)


def test_the_issue_s_policies_are_shipped():
    expected = {f"{algo}_{env}_{c}" for algo in ("ppo", "sac")
                for env in ("TwoLink-v1", "Puma560Position-v1") for c in ("darac", "drrac")}
    expected |= {f"ppo_Puma560Pose-v1_{c}" for c in ("darac", "drrac")}
    assert expected == set(NAMES)
    with pytest.raises(ValueError, match="shipped: .*sac_TwoLink-v1_darac"):
        pretrained_path("nope")


@pytest.mark.parametrize("name", NAMES)
def test_manifest_records_how_the_policy_was_made(name):
    m = _manifest(name)
    assert m["env_id"] in ENV_SPECS
    assert m["algorithm"] in MIN_SEEDS
    assert m["env_kwargs"]["controller"] in ("darac", "drrac")
    assert m["timesteps"] > 0 and m["wall_time_s"] <= 30 * 60
    assert re.fullmatch(r"[0-9a-f]{40}", m["git"]["commit"])
    assert {"learning_rate", "policy_kwargs"} <= set(m["hyperparameters"])
    summary = m["evaluation"]["summary"]
    assert summary["return"]["n"] == m["evaluation"]["episodes"] >= 100
    # SAC with [256, 256] networks, its critics and optimiser states: 3.3 MB; the wheel stays small
    assert os.path.getsize(pretrained_path(name)) < 4_000_000
    sweep = m["sweep"]
    seeds = POSE_SEEDS if "Pose" in m["env_id"] else MIN_SEEDS[m["algorithm"]]
    assert len(sweep["seeds"]) >= seeds and m["seed"] == sweep["shipped_seed"]
    assert sweep["mean_return"] == pytest.approx(summary["return"]["mean"])


def test_each_shipped_policy_is_its_cell_s_best_seed():
    from drrac_gym.sweep.report import best_seeds
    from drrac_gym.sweep.spec import env_name
    from drrac_gym.sweep.store import collect

    medians = {f"{m['policy']}_{env_name(m['env'])}_{m['controller']}": m
               for m in best_seeds(collect(str(LEARNED)))}
    assert set(medians) == set(NAMES)
    for name, m in medians.items():
        assert _manifest(name)["seed"] == m["seed"]
        assert _manifest(name)["sweep"]["folder"] == os.path.relpath(m["folder"], LEARNED)


#: Cross-machine tolerance of a re-evaluated return against the sweep's stored one, relative.
#: Measured: on an AMD EPYC the two-link DARAC policies' first two returns differ from the
#: sweep's (run on an Intel machine) by up to 0.35 % (PPO 0.351 %, SAC 0.350 %; the DRRAC ones
#: 0.027 %, the PUMA ones 0), the same under OpenBLAS's SkylakeX, Haswell and Sandybridge kernels
#: and torch's avx2 and avx512 paths: torch/MKL's vendor-specific kernels move an action by an
#: ulp, which DARAC's swing about the boundary grows over an episode. 2 % is six times that.
RETURN_RTOL = 0.02


@pytest.mark.parametrize("name", NAMES)
def test_shipped_policy_acts_as_recorded_before_the_dynamics_amplify(name):
    recorded = np.array(json.loads(first_actions.DATA.read_text())[name])
    np.testing.assert_allclose(first_actions.first_actions(name), recorded, rtol=0,
                               atol=first_actions.ACTION_ATOL)


@pytest.mark.parametrize("name", NAMES)
def test_shipped_policy_gives_the_sweep_s_returns_again(name):
    """The shipped file, evaluated on the first held-out episodes, returns what the sweep stored
    for them, within :data:`RETURN_RTOL` (bit for bit only on the sweep's machine and build)."""
    m = _manifest(name)
    stored = json.loads((LEARNED / m["sweep"]["folder"] / "result.json").read_text())["episodes"]
    rows = evaluate(_config(name, (pretrained_path(name),), episodes=2,
                            seed=m["evaluation"]["seed"]))
    assert [r["return"] for r in rows] == pytest.approx([e["return"] for e in stored[:2]],
                                                        rel=RETURN_RTOL)


@pytest.mark.parametrize("name", NAMES)
def test_policy_loads_and_evaluates_deterministically(name):
    config = _config(name, (pretrained_path(name),), episodes=2, seed=7)
    first, second = evaluate(config), evaluate(config)
    assert first == second
    assert all(np.isfinite(r["return"]) for r in first)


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
        assert f"  {name}  {_manifest(name)['algorithm']} on {_manifest(name)['env_id']}" in out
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
        (f"drrac-gym evaluate: note: env kwargs action_mode='projected_offset', "
        f"action_scale=0.004 from "
        f"policy {name!r} ({os.path.join(PRETRAINED_DIR, name + '.json')}): the env it was "
        "trained in")]
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["config"]["env_id"] == "drrac_gym/Puma560Position-v1"
    assert summary["config"]["env_kwargs"] == {"action_mode": "projected_offset",
                                               "action_scale": 0.004}
    assert {r["policy"] for r in summary["summary"]} == {"goal", name}
