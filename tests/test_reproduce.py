"""The paper's two-link claims (section 3.3, Figs. 3–5), measured on the MuJoCo model."""

import numpy as np
import pytest

from drrac_gym.cli import main
from drrac_gym.reproduce import SETTLED_AFTER, two_link_claims
from drrac_gym.scenarios import TWO_LINK_OUTSIDE, TWO_LINK_SINGULAR, run_scenario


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


def test_claims_pass_and_reproduce_writes_them(tmp_path):
    claims, _ = two_link_claims()
    assert all(c.passed for c in claims), [c for c in claims if not c.passed]
    assert main(["reproduce", "--quick", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "claims.md").read_text().count("PASS") == len(claims)
    for figure in ("two_link_outside", "two_link_singular", "two_link_beyond_paper"):
        assert (tmp_path / f"{figure}.png").stat().st_size > 10_000


def test_reproduce_rejects_an_unknown_group(tmp_path, capsys):
    assert main(["reproduce", "--only", "three_link", "--out", str(tmp_path)]) == 2
    assert "three_link" in capsys.readouterr().err


def test_undamped_rac_breaks_down_beyond_the_paper():
    run = run_scenario(TWO_LINK_OUTSIDE, "rac")
    assert run.final_info["numerical_failure"] and run.trace["time"][-1] < 0.3
