"""Publishing a sweep: the README block and the best seeds shipped with their manifests."""

from __future__ import annotations

import json
import shutil

import pytest

from drrac_gym.cli import main
from drrac_gym.evaluation import EvalConfig, evaluate
from drrac_gym.sweep.publish import BEGIN, END, readme_section
from drrac_gym.sweep.report import best_seeds
from drrac_gym.sweep.store import collect
from drrac_gym.sweep.tables import paired_sentences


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
    paired = json.loads((out / "paired.json").read_text())
    assert {r["policy"] for r in paired} == {"ppo"}  # the TD3 runs of the case fail
    assert all(line in block for line in paired_sentences(paired, "drrac_gym/TwoLink-v1"))


def test_readme_without_the_block_is_refused_with_exit_code_2(local_sweep, tmp_path, capsys):
    out, _ = local_sweep
    readme = tmp_path / "README.md"
    readme.write_text("# no block\n")
    assert main(["sweep", "--aggregate-only", "--out", str(out), "--readme", str(readme)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--readme" in err
    assert readme.read_text() == "# no block\n"


def test_shipped_policy_is_the_best_seed_and_reproduces_its_sweep_rows(local_sweep, tmp_path):
    out, _ = local_sweep
    copy = tmp_path / "sweep"
    shutil.copytree(out, copy)
    dest = tmp_path / "pretrained"
    dest.mkdir()
    assert main(["sweep", "--aggregate-only", "--out", str(copy), "--ship", str(dest),
                 "--reps", "100"]) == 0
    medians = {(m["env"], m["controller"], m["policy"]): m for m in best_seeds(collect(str(copy)))}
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
