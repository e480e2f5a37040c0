"""Publishing a sweep: the README block and the median seeds shipped with their manifests."""

from __future__ import annotations

import json
import shutil

import pytest

from drrac_gym.cli import main
from drrac_gym.evaluation import EvalConfig, evaluate
from drrac_gym.sweep.publish import BEGIN, END, readme_section, verdict
from drrac_gym.sweep.report import median_seeds
from drrac_gym.sweep.store import collect


@pytest.mark.parametrize("low, high, expected", [
    (0.55, 0.7, "better"), (0.3, 0.45, "worse"), (0.4, 0.6, "no difference"), (None, None, "1 seed"),
])
def test_verdict_reads_the_interval_of_the_probability_of_improvement(low, high, expected):
    assert verdict({"ci_low": low, "ci_high": high}) == expected


def test_readme_block_is_replaced_and_the_rest_kept(local_sweep, tmp_path):
    out, _ = local_sweep
    readme = tmp_path / "README.md"
    readme.write_text(f"# Title\n\nbefore\n\n{BEGIN}\nold\n{END}\n\nafter\n")
    assert main(["sweep", "--aggregate-only", "--out", str(out), "--readme", str(readme),
                 "--reps", "100"]) == 0
    text = readme.read_text()
    assert text.startswith("# Title\n\nbefore\n\n") and text.endswith("\n\nafter\n")
    assert "old" not in text and text.count(BEGIN) == 1 and text.count(END) == 1
    block = readme_section(str(out))
    assert block in text
    improvements = json.loads((out / "improvement.json").read_text())
    compared = [r for r in improvements if r["metric"] == "return" and r["baseline"] == "goal"]
    assert {verdict(r) for r in compared} <= {"better", "worse", "no difference"}
    assert all(f"{verdict(r)} ({r['probability']:.2f})" in block for r in compared)


def test_readme_without_the_block_is_refused_with_exit_code_2(local_sweep, tmp_path, capsys):
    out, _ = local_sweep
    readme = tmp_path / "README.md"
    readme.write_text("# no block\n")
    assert main(["sweep", "--aggregate-only", "--out", str(out), "--readme", str(readme)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--readme" in err
    assert readme.read_text() == "# no block\n"


def test_shipped_policy_is_the_median_seed_and_reproduces_its_sweep_rows(local_sweep, tmp_path):
    out, _ = local_sweep
    copy = tmp_path / "sweep"
    shutil.copytree(out, copy)
    dest = tmp_path / "pretrained"
    dest.mkdir()
    assert main(["sweep", "--aggregate-only", "--out", str(copy), "--ship", str(dest),
                 "--reps", "100"]) == 0
    medians = {(m["env"], m["controller"], m["policy"]): m for m in median_seeds(collect(str(copy)))}
    assert {k[2] for k in medians} == {"ppo"}  # the TD3 runs of the case fail
    for (_, controller, policy), m in medians.items():
        manifest = json.loads((dest / f"{policy}_TwoLink-v1_{controller}.json").read_text())
        assert manifest["seed"] == m["seed"] == manifest["sweep"]["shipped_seed"]
        assert manifest["sweep"]["seeds"] == [0, 1]
        assert manifest["evaluation"]["summary"]["return"]["mean"] == pytest.approx(m["score"])
        assert manifest["evaluation"]["episodes"] == 3
        rows = evaluate(EvalConfig(
            env_id="drrac_gym/TwoLink-v1", controllers=(controller,),
            policies=(f"{policy}={policy}:{dest / f'{policy}_TwoLink-v1_{controller}.zip'}",),
            episodes=2, seed=100_000))
        stored = next(r for r in collect(str(copy)) if r["folder"] == m["folder"])["episodes"]
        assert [r["return"] for r in rows] == [r["return"] for r in stored[:2]]
