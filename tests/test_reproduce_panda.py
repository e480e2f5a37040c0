"""``drrac-gym reproduce --only panda`` (issue 31, beyond the paper): DARAC's fluctuation against
DRRAC's rest at a pose boundary of the Franka Emika Panda, and null-space drift with and without
the posture task; the criteria, the figures, and that they do not decide the exit code."""

import json

import numpy as np
import pytest

from drrac_gym import reproduce
from drrac_gym.cli import main
from drrac_gym.reproduce import PANDA_SPECS, panda_checks, panda_summaries, simulate
from drrac_gym.robots.panda.kinematics import jacobian
from drrac_gym.scenarios import PANDA_NULLSPACE_DRIFT, PANDA_POSE_BOUNDARY

FIGURES = ("panda_pose_boundary", "panda_nullspace_drift")


@pytest.fixture(scope="module")
def runs():
    """Every run of the group (``--quick`` leaves them at full length: 5 s and 1.5 s)."""
    return {spec.key: simulate(spec, quick=True) for spec in PANDA_SPECS}


def test_the_issue_criteria_hold(runs):
    """Issue 31's acceptance (posture off): DRRAC's self_motion < 0.02 rad, DARAC's > 0.3 rad;
    and the group's other criteria."""
    boundary, drift = panda_summaries(runs)
    assert drift["drrac"]["self_motion_rad"] < 0.02
    assert drift["darac"]["self_motion_rad"] > 0.3
    failed = [c for c in panda_checks(boundary, drift) if not c.passed]
    assert not failed, failed


def test_drrac_ends_stretched_at_a_singular_configuration_off_the_joint_limits(runs):
    """The boundary is the elbow singularity (σ_min of the 6 × 7 Jacobian → 0, in the trace and
    from the modified-DH Jacobian of the final configuration), not a joint limit."""
    s = panda_summaries(runs)[0]["drrac"]
    assert s["final_sigma_min"] < 1e-3 and s["final_limit_margin_rad"] > 0.1
    assert s["joint_limit_hits"] == 0
    q = runs[PANDA_POSE_BOUNDARY.name, "drrac"].trace["qpos"][-1]
    assert np.linalg.svd(jacobian(q), compute_uv=False)[-1] < 1e-3


def test_nullspace_speed_is_the_projection_onto_the_kinematic_null_space(runs):
    """ScenarioRun.nullspace_speed against ‖(I − J⁺J) q̇‖ with J the modified-DH position
    Jacobian (an independent computation) along DARAC's drift."""
    run = runs[PANDA_NULLSPACE_DRIFT.name, "darac"]
    for k in (0, 100, 499):
        J = jacobian(run.trace["qpos"][k])[:3]
        null = (np.eye(7) - np.linalg.pinv(J) @ J) @ run.trace["qvel"][k]
        assert run.nullspace_speed[k] == pytest.approx(np.linalg.norm(null), abs=1e-6)


@pytest.mark.parametrize("filed", ["darac", "drrac"])
def test_the_criteria_fail_when_one_law_is_filed_under_both(runs, filed):
    """Each law's run in the other's place: the comparative criteria must not hold."""
    swapped = {(name, label): runs[name, label.replace("darac", filed).replace("drrac", filed)]
               for name, label in runs}
    failed = {c.claim for c in panda_checks(*panda_summaries(swapped)) if not c.passed}
    assert "DARAC fluctuates at the pose boundary; DRRAC does not" in failed
    assert any(claim.startswith("posture off: DARAC keeps") for claim in failed)


def test_reproduce_only_panda_prints_the_rows_and_exits_0(tmp_path, capsys):
    assert main(["reproduce", "--only", "panda", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "does not hold" not in out and out.count(" holds\n") == 9
    assert json.loads((tmp_path / "claims.json").read_text()) == []
    for figure in FIGURES:
        assert (tmp_path / f"{figure}.png").stat().st_size > 10_000


def test_a_criterion_that_does_not_hold_leaves_the_exit_code_0(runs, tmp_path, capsys,
                                                                 monkeypatch):
    """Beyond the paper, like torque_limits: DRRAC's runs filed under both laws."""
    monkeypatch.setattr(reproduce, "simulate", lambda spec, quick=False: runs[
        spec.key[0], spec.key[1].replace("darac", "drrac")])
    assert main(["reproduce", "--only", "panda", "--out", str(tmp_path)]) == 0
    assert "does not hold" in capsys.readouterr().out
