"""The sweep of :data:`conftest.CONFIG` on the local backend and on a local Ray instance
(``num_cpus=2``) gives the same aggregate.json, improvement.json and paired.json; runs.csv
records the failed runs with their error and the others finished."""

from __future__ import annotations

import csv
import json

import pytest
from sweep_case import CONFIG, REPS

from drrac_gym.evaluation import EvalConfig, apply_policy_env_kwargs, validate_config
from drrac_gym.evaluation.runner import run_tasks
from drrac_gym.sweep import sweep
from drrac_gym.sweep.stats import AGGREGATE_METRICS

REQUIRED = {"env", "controller", "policy", "metric", "n_seeds", "iqm", "mean", "median",
            "ci_low", "ci_high"}


def test_local_sweep_writes_every_output_and_records_the_failed_runs(local_sweep):
    out, summary = local_sweep
    assert summary["runs"] == 2 * (3 + 2 + 2) and summary["ran"] == summary["runs"]
    assert sorted(summary["failed"]) == [f"TwoLink-v1/{c}/td3/seed_{s}"
                                         for c in ("darac", "drrac") for s in (0, 1)]
    with open(out / "runs.csv") as f:
        runs = list(csv.DictReader(f))
    assert len(runs) == 14
    for row in runs:
        if row["policy"] == "td3":
            assert row["status"] == "failed" and "no_such_kwarg" in row["error"]
            assert "\n" not in row["error"]
        else:
            assert row["status"] == "ok" and row["error"] == "" and row["episodes"] == "3"
            assert float(row["return"]) < 0
    assert {r["timesteps"] for r in runs if r["policy"] == "ppo"} == {"2048"}
    rows = json.loads((out / "aggregate.json").read_text())
    assert all(REQUIRED <= set(r) for r in rows)
    cells = {(r["controller"], r["policy"], r["metric"]): r for r in rows}
    assert {p for _, p, _ in cells} == {"goal", "projected", "detour", "ppo"}  # no td3
    assert {m for _, _, m in cells} == set(AGGREGATE_METRICS)
    ppo = cells["darac", "ppo", "return"]
    assert ppo["n_seeds"] == 2 and ppo["ci_low"] <= ppo["iqm"] <= ppo["ci_high"]
    goal = cells["darac", "goal", "return"]
    assert goal["n_seeds"] == 1 and goal["ci_over"] == "episodes"
    assert goal["iqm"] == goal["mean"] == goal["median"]
    improvements = json.loads((out / "improvement.json").read_text())
    assert len(improvements) == 2 * 3 * len(AGGREGATE_METRICS)  # controllers × baselines × metrics
    assert all(0.0 <= r["probability"] <= 1.0 for r in improvements)
    paired = json.loads((out / "paired.json").read_text())
    assert len(paired) == 2 * len(AGGREGATE_METRICS)  # controllers × metrics, the best baseline
    assert all(r["ci_low"] <= r["mean_difference"] <= r["ci_high"] for r in paired)
    text = (out / "aggregate.md").read_text()
    assert "td3/seed_0" in text and "Probability of improvement" in text
    assert text.index("Learned − best scripted baseline") < text.index("IQM across seeds")
    for name in ("curves_TwoLink-v1.png", "profile_TwoLink-v1.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"
    run = out / "runs" / "TwoLink-v1" / "darac" / "ppo" / "seed_1"
    assert {"model.zip", "model_vecnormalize.pkl", "manifest.json", "evaluations.csv",
            "episodes.csv", "result.json"} <= {p.name for p in run.iterdir()}
    with open(run / "evaluations.csv") as f:
        assert [int(r["timesteps"]) for r in csv.DictReader(f)] == [0, 1024, 2048]
    manifest = json.loads((run / "manifest.json").read_text())
    assert manifest["seed"] == 1 and manifest["kept"]["model"] == "model.zip"


@pytest.fixture(scope="module")
def ray_instance():
    """A local Ray instance of 2 CPUs for the tests of this module, shut down after them."""
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def test_ray_backend_gives_the_same_results(local_sweep, tmp_path, ray_instance):
    local, _ = local_sweep
    summary = sweep(CONFIG, str(tmp_path), backend="ray", workers=2, reps=REPS, quiet=True)
    assert summary["ran"] == 14 and len(summary["failed"]) == 4
    assert ray_instance.is_initialized()  # an instance started by the caller is left running
    for name in ("aggregate.json", "improvement.json", "paired.json"):
        assert json.loads((tmp_path / name).read_text()) == json.loads((local / name).read_text())
    ours = json.loads((tmp_path / "runs/TwoLink-v1/drrac/ppo/seed_0/result.json").read_text())
    theirs = json.loads((local / "runs/TwoLink-v1/drrac/ppo/seed_0/result.json").read_text())
    assert ours["episodes"] == theirs["episodes"]  # bit for bit, every metric


def test_evaluate_on_ray_gives_the_same_episodes(local_sweep, ray_instance):
    model = local_sweep[0] / "runs/TwoLink-v1/darac/ppo/seed_0/model.zip"
    config = EvalConfig(env_id="drrac_gym/TwoLink-v1", policies=("goal", f"ppo:{model}"),
                        episodes=2, seed=5, max_episode_steps=20)
    config = apply_policy_env_kwargs(config)[0]
    validate_config(config)
    assert run_tasks(config, backend="ray") == run_tasks(config)
