"""The paper's two-link claims (section 3.3, Figs. 3–5), measured on the MuJoCo model, and
``drrac-gym reproduce`` (every group, its figures and claims; exit codes)."""

import json

import numpy as np
import pytest

from drrac_gym import reproduce as reproduce_module
from drrac_gym.cli import main
from drrac_gym.reproduce import (
    COMPARED,
    EXP3_FORMS,
    SCENARIO_GROUPS,
    SETTLED_AFTER,
    Group,
    RunSpec,
    wrist_claims,
)
from drrac_gym.scenarios import (
    PUMA_EXP2,
    PUMA_EXP3,
    PUMA_EXP3_THETA,
    TWO_LINK_OUTSIDE,
    TWO_LINK_SINGULAR,
    run_scenario,
)

FIGURES = ("two_link_outside", "two_link_singular", "two_link_beyond_paper", "puma_exp1",
           "puma_exp1_right_arm", "puma_exp2", "puma_exp3", "puma_exp3_theta")


@pytest.fixture(scope="module")
def outside():
    return {c: run_scenario(TWO_LINK_OUTSIDE, c) for c in ("darac", "drrac")}


def test_both_laws_first_touch_the_singular_point_at_about_a_quarter_second(outside):
    for run in outside.values():
        contact = run.trace["time"][np.argmax(run.trace["sigma_min"] < 0.02)]
        assert 0.2 < contact < 0.35
        assert np.linalg.norm(run.trace["ee"][-1] - [0.0, 1.0]) < 2e-3


def test_darac_keeps_fluctuating_with_undamped_degenerate_joint_rate(outside):
    run = outside["darac"]
    late = run.trace["time"] > SETTLED_AFTER
    assert np.sqrt(np.mean(run.trace["degenerate_speed"][late] ** 2)) > 1.0
    last_half = run.trace["time"] > 1.5
    assert np.ptp(run.error[last_half]) > 2e-4
    assert run.trace["degenerate_speed"][last_half].max() > 1.0


def test_drrac_comes_to_rest_at_the_singular_point(outside):
    run = outside["drrac"]
    late = run.trace["time"] > SETTLED_AFTER
    assert run.trace["degenerate_speed"][late].max() < 0.05
    assert np.ptp(run.error[late]) < 1e-5
    assert np.linalg.norm(run.trace["qvel"][-1]) < 1e-3
    np.testing.assert_allclose(run.final_info["ee"], [0.0, 1.0], atol=1e-6)


def test_drrac_approaches_a_singular_target_more_slowly_than_darac():
    final = {c: run_scenario(TWO_LINK_SINGULAR, c).final_info["distance"] for c in ("darac", "drrac")}
    assert final["darac"] < 1e-5
    assert 1e-4 < final["drrac"] < 1e-2


def test_reproduce_quick_passes_every_claim_and_writes_every_figure(tmp_path, capsys):
    assert main(["reproduce", "--quick", "--out", str(tmp_path)]) == 0
    claims = json.loads((tmp_path / "claims.json").read_text())
    assert all(c["passed"] for c in claims), [c for c in claims if not c["passed"]]
    scenarios = {c["scenario"] for c in claims}
    assert {"two_link_outside", "two_link_singular", "puma_exp1", "puma_exp2", "puma_exp3",
            "puma_exp3_theta", "puma_one_sample"} <= scenarios
    for table in ("claims.md", "claims.txt"):
        assert (tmp_path / table).read_text().count("PASS") == len(claims)
    assert capsys.readouterr().out.count("PASS") == len(claims)
    for figure in FIGURES:
        assert (tmp_path / f"{figure}.png").stat().st_size > 10_000


def test_reproduce_exits_1_when_a_claim_fails(tmp_path, monkeypatch):
    """DRRAC runs filed under both laws: DARAC's fluctuation claims of experiment 2 must fail."""
    swapped = tuple(RunSpec(PUMA_EXP2, "drrac", label=law) for law in COMPARED)
    monkeypatch.setitem(SCENARIO_GROUPS, "puma_exp2",
                        Group("puma_exp2", swapped, SCENARIO_GROUPS["puma_exp2"].analyse))
    assert main(["reproduce", "--only", "puma_exp2", "--out", str(tmp_path)]) == 1
    claims = json.loads((tmp_path / "claims.json").read_text())
    assert {c["scenario"] for c in claims} == {"puma_exp2"}
    assert "FAIL" in (tmp_path / "claims.md").read_text()
    assert sorted(p.name for p in tmp_path.glob("*.png")) == ["puma_exp2.png"]


@pytest.mark.parametrize("filed", COMPARED)
def test_exp3_self_motion_claims_fail_when_one_law_is_filed_under_both(filed, tmp_path):
    """Experiment 3's self-motion claims separate the laws: with DRRAC's run filed as DARAC (or
    DARAC's as DRRAC) the 10× and the linear-versus-bounded claims fail, under both forms."""
    for scenario in EXP3_FORMS:
        run = run_scenario(scenario, filed)
        claims = wrist_claims({(scenario.name, law): run for law in COMPARED}, scenario,
                               str(tmp_path)).claims
        self_motion = [c for c in claims if "self-motion" in c.claim]
        assert len(self_motion) == 2 and not any(c.passed for c in self_motion), self_motion


def test_exp3_states_its_orientation_error():
    assert PUMA_EXP3.env_kwargs["orientation_error"] == "sin_half"
    assert PUMA_EXP3_THETA.env_kwargs["orientation_error"] == "theta"
    assert {**PUMA_EXP3_THETA.env_kwargs, "orientation_error": "sin_half"} == PUMA_EXP3.env_kwargs


def test_video_records_each_compared_scenario_of_the_selected_groups(tmp_path, monkeypatch):
    """The recording itself is tested in tests/test_video.py; here, which scenarios and how long."""
    pytest.importorskip("imageio_ffmpeg", reason="needs the 'video' extra")
    recorded = []
    monkeypatch.setattr(reproduce_module, "record_scenario",
                        lambda scenario, path, controllers, duration:
                        recorded.append((scenario.name, path, controllers, duration)))
    args = ["reproduce", "--quick", "--only", "two_link", "puma_exp3", "--video"]
    assert main([*args, "--out", str(tmp_path)]) == 0
    videos = str(tmp_path / "videos")
    assert recorded == [  # not the 45 ms one-sample run: nothing moves on screen
        ("two_link_outside", f"{videos}/two_link_outside.mp4", COMPARED, 1.0),
        ("two_link_singular", f"{videos}/two_link_singular.mp4", COMPARED, 1.0),
        ("puma_exp3", f"{videos}/puma_exp3.mp4", COMPARED, 6.0),
        ("puma_exp3_theta", f"{videos}/puma_exp3_theta.mp4", COMPARED, 6.0),
    ]


def test_reproduce_rejects_an_unknown_group(tmp_path, capsys):
    assert main(["reproduce", "--only", "three_link", "--out", str(tmp_path)]) == 2
    assert "three_link" in capsys.readouterr().err


def test_undamped_rac_breaks_down_beyond_the_paper():
    run = run_scenario(TWO_LINK_OUTSIDE, "rac")
    assert run.final_info["numerical_failure"] and run.trace["time"][-1] < 0.3
