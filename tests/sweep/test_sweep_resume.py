"""A sweep run again skips its finished runs, re-runs a run whose result was deleted (here in a
spawned worker process: the same result) and the failed runs, refuses a folder made with other
settings, and its outputs are regenerated from the runs folder alone."""

from __future__ import annotations

import dataclasses
import json
import shutil

import pytest
from sweep_case import CONFIG, REPS

from drrac_gym.cli import main
from drrac_gym.sweep import SweepError, sweep


@pytest.fixture
def copy(local_sweep, tmp_path):
    out = tmp_path / "sweep"
    shutil.copytree(local_sweep[0], out)
    return out


def test_finished_runs_are_skipped_and_a_deleted_one_reruns_alone(copy):
    before = (copy / "aggregate.json").read_text()
    ppo_only = dataclasses.replace(CONFIG, algos=("ppo",))
    summary = sweep(ppo_only, str(copy), reps=REPS, quiet=True)
    assert (summary["ran"], summary["skipped"]) == (0, 10)
    (copy / "runs/TwoLink-v1/darac/ppo/seed_1/result.json").unlink()
    summary = sweep(ppo_only, str(copy), workers=2, reps=REPS, quiet=True)  # spawned process
    assert (summary["ran"], summary["skipped"], summary["failed"]) == (1, 9, [])
    assert (copy / "aggregate.json").read_text() == before


def test_failed_runs_are_run_again(copy):
    summary = sweep(CONFIG, str(copy), reps=REPS, quiet=True)
    assert (summary["ran"], summary["skipped"], len(summary["failed"])) == (4, 10, 4)


def test_a_folder_of_other_settings_is_refused(copy):
    with pytest.raises(SweepError, match="timesteps=2048, not 4096"):
        sweep(dataclasses.replace(CONFIG, timesteps=4096), str(copy), reps=REPS, quiet=True)


def test_aggregate_only_regenerates_the_outputs_from_the_runs_folder(copy, capsys):
    before = {name: (copy / name).read_text() for name in ("aggregate.json", "improvement.json")}
    for name in ("aggregate.json", "improvement.json", "aggregate.md", "runs.csv"):
        (copy / name).unlink()
    assert main(["sweep", "--aggregate-only", "--out", str(copy), "--reps", str(REPS)]) == 0
    for name, text in before.items():
        assert json.loads((copy / name).read_text()) == json.loads(text)
    assert (copy / "runs.csv").is_file() and (copy / "aggregate.md").is_file()
