"""A small sweep shared by the tests of this folder: TwoLink-v1 × {darac, drrac} × PPO (2 seeds,
2048 steps, 4 batched envs, a tiny network) and TD3 with a hyperparameter TD3 does not take (so
its runs fail), 3 held-out episodes, with the three scripted baselines; run once in this process
(the local backend) per test session."""

from __future__ import annotations

import pytest
from sweep_case import CONFIG, REPS

from drrac_gym.sweep import sweep


@pytest.fixture(scope="session")
def local_sweep(tmp_path_factory):
    """(output folder, summary) of :data:`CONFIG` on the local backend, in this process."""
    out = tmp_path_factory.mktemp("sweep") / "local"
    summary = sweep(CONFIG, str(out), backend="local", workers=1, reps=REPS, quiet=True)
    return out, summary
