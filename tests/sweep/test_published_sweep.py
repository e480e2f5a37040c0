"""The committed sweep in ``docs/learned/``: the cells and seeds issue 17 asks for, statistics that
its runs give again (``paired.json`` among them), and the README block generated from it."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from drrac_gym.sweep.paired import cell_verdict
from drrac_gym.sweep.publish import BEGIN, END, readme_section
from drrac_gym.sweep.report import aggregate
from drrac_gym.sweep.stats import AGGREGATE_METRICS

ROOT = Path(__file__).resolve().parents[2]
LEARNED = ROOT / "docs" / "learned"
ROWS = json.loads((LEARNED / "aggregate.json").read_text())
CONFIRMATION = LEARNED / "confirmation"
CELLS = [(env, c) for env in ("drrac_gym/TwoLink-v1", "drrac_gym/Puma560Position-v1")
         for c in ("darac", "drrac")]


@pytest.mark.parametrize("env, controller", CELLS)
@pytest.mark.parametrize("policy, seeds", [("ppo", 10), ("sac", 10), ("goal", 1), ("projected", 1),
                                           ("detour", 1)])
def test_every_cell_has_its_seeds_on_every_metric(env, controller, policy, seeds):
    mine = [r for r in ROWS if (r["env"], r["controller"], r["policy"]) == (env, controller, policy)]
    assert {r["metric"] for r in mine} == set(AGGREGATE_METRICS)
    assert all(r["n_seeds"] >= seeds for r in mine)
    assert all(r["ci_low"] <= r["iqm"] <= r["ci_high"] for r in mine)


def test_the_statistics_come_from_the_committed_runs(tmp_path):
    copy = tmp_path / "learned"
    shutil.copytree(LEARNED / "runs", copy / "runs")
    aggregate(str(copy), figures=False)
    for name in ("aggregate.json", "improvement.json", "paired.json"):
        assert json.loads((copy / name).read_text()) == json.loads((LEARNED / name).read_text())
    assert (copy / "aggregate.md").read_text() == (LEARNED / "aggregate.md").read_text()


def test_the_readme_block_is_generated_from_the_sweep(monkeypatch):
    monkeypatch.chdir(ROOT)
    text = (ROOT / "README.md").read_text()
    block = text[text.index(BEGIN):text.index(END) + len(END)]
    assert block == readme_section("docs/learned")


def test_the_readme_s_summary_holds_for_the_sweep():
    """The README's "In short" (the cell verdicts of the paired differences, success then return):
    SAC from the oracle's demonstrations is better than the best scripted baseline on TwoLink-v1
    under both controllers and on the PUMA under DRRAC, no different under DARAC; no PPO cell is
    better."""
    paired = json.loads((LEARNED / "paired.json").read_text())
    verdicts = {(r["env"], r["controller"], r["policy"]): r["cell_verdict"] for r in paired}
    assert len(verdicts) == 4 * 2 + 2  # 4 cells × 2 algorithms, and PPO on the pose env
    for controller in ("darac", "drrac"):
        assert verdicts[("drrac_gym/TwoLink-v1", controller, "sac")] == "better"
    assert verdicts[("drrac_gym/Puma560Position-v1", "drrac", "sac")] == "better"
    assert verdicts[("drrac_gym/Puma560Position-v1", "darac", "sac")] == "no difference"
    assert all(v != "better" for (_, _, algo), v in verdicts.items() if algo == "ppo")


def confirmation_row(folder: str) -> tuple[str, str]:
    """(verdict, the row of docs/training.md's confirmation table) of the shipped policy evaluated
    in ``docs/learned/confirmation/<folder>``: its paired differences against the best scripted
    baseline of those episodes (Student-t intervals), the verdict in the benchmark's order."""
    summary = json.loads((CONFIRMATION / folder / "summary.json").read_text())
    name = Path(folder).name
    rows = {r["metric"]: {**r, "better": "higher"} for r in summary["paired"]
            if r["policy"] == name and r["metric"] in ("success", "return")}
    verdict, _ = cell_verdict(list(rows.values()))
    (reference,) = summary["reference"].values()
    cells = [f"{r['mean']:+.3f} ± {(r['ci_high'] - r['ci_low']) / 2:.3f}"
             for r in (rows["success"], rows["return"])]
    return verdict, f"| `{name}` | {rows['success']['n']} | `{reference}` | {' | '.join(cells)} | {verdict} |"


@pytest.mark.parametrize("folder, verdict", [
    ("sac_TwoLink-v1_darac", "better"), ("sac_TwoLink-v1_drrac", "worse"),
    ("sac_Puma560Position-v1_darac", "no difference"), ("sac_Puma560Position-v1_drrac", "worse"),
    ("1000-episodes/sac_TwoLink-v1_darac", "worse"), ("1000-episodes/sac_TwoLink-v1_drrac", "better"),
    ("1000-episodes/sac_Puma560Position-v1_darac", "worse"),
    ("1000-episodes/sac_Puma560Position-v1_drrac", "worse"),
])
def test_the_confirmation_table_is_the_shipped_policies_summaries(folder, verdict):
    """docs/training.md's table of the shipped SAC policies on fresh episodes, row by row, and the
    verdicts its sentences read from it."""
    got, row = confirmation_row(folder)
    assert got == verdict
    assert row in (ROOT / "docs" / "training.md").read_text()
