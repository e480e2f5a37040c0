"""The outputs of a sweep from a tiny synthetic runs folder: ``paired.json`` beside
``aggregate.json`` and ``improvement.json``, ``aggregate.md`` and the README block leading with
the paired table and its generated sentences, then the IQM and the probability of improvement,
and the same files again byte for byte."""

from __future__ import annotations

import json

from synthetic import result, write_runs

from drrac_gym.sweep.publish import readme_section
from drrac_gym.sweep.report import aggregate
from drrac_gym.sweep.tables import paired_sentences

RESULTS = [
    result("goal", [0.0, 0.0, 0.0, 0.0], success=[1, 0, 0, 1], learned=False),
    result("detour", [-2.0, -2.0, -2.0, -2.0], success=[1, 1, 1, 0], learned=False),
    *[result("ppo", [1.0 + s, 2.0, 0.0, 1.0], success=[1, 1, 1, 1], seed=s) for s in (0, 1, 2)],
    *[result("ppo", [-3.0, -3.0, -3.0, -3.0], success=[1, 1, 1, 0], seed=s, controller="drrac")
      for s in (0, 1)],
    result("detour", [-1.0, -1.0, -1.0, -1.0], success=[1, 1, 1, 0], controller="drrac",
           learned=False),
]
FILES = ("runs.csv", "aggregate.json", "improvement.json", "paired.json", "aggregate.md")


def test_aggregate_writes_the_paired_rows_and_leads_with_them(tmp_path):
    write_runs(tmp_path, RESULTS)
    paths = aggregate(str(tmp_path), reps=100, figures=False)
    assert [p.rsplit("/", 1)[1] for p in paths] == list(FILES)
    paired = json.loads((tmp_path / "paired.json").read_text())
    cells = {(r["controller"], r["metric"]): r for r in paired}
    assert {r["baseline"] for r in paired if r["controller"] == "darac"} == {"detour"}
    assert cells["darac", "success"]["mean_difference"] == 0.25
    assert cells["darac", "return"]["mean_difference"] == 3.25
    assert (cells["drrac", "return"]["verdict"], cells["drrac", "return"]["cell_verdict"]) == (
        "worse", "worse")
    text = (tmp_path / "aggregate.md").read_text()
    heads = ["### Learned − best scripted baseline", "### IQM across seeds",
             "### Probability of improvement"]
    assert [text.index(h) for h in heads] == sorted(text.index(h) for h in heads)
    assert all(line in text for line in paired_sentences(paired, "e"))
    assert "| episodes " in text and "| seeds " in text  # the IQM table's "interval over"
    block = readme_section(str(tmp_path))
    assert all(line in block for line in paired_sentences(paired, "e"))
    assert "#### Learned − best scripted baseline" in block
    before = {name: (tmp_path / name).read_bytes() for name in FILES}
    aggregate(str(tmp_path), reps=100, figures=False)
    assert {name: (tmp_path / name).read_bytes() for name in FILES} == before


def _paired(metric, difference, low, high, verdict, cell, deciding):
    return {"env": "e", "controller": "darac", "policy": "ppo", "n_seeds": 2, "baseline": "goal",
            "metric": metric, "mean_difference": difference, "ci_low": low, "ci_high": high,
            "verdict": verdict, "cell_verdict": cell, "deciding_metric": deciding}


def test_the_generated_sentences_follow_the_intervals():
    decided = [_paired("success", 0.0, -0.1, 0.1, "no difference", "worse", "return"),
               _paired("return", -1.0, -1.5, -0.5, "worse", "worse", "return")]
    assert paired_sentences(decided, "e") == [(
        "- `ppo` under darac (2 seeds) is worse than `goal`: Δ return -1 [-1.5, -0.5]; no "
        "difference in Δ success 0 [-0.1, 0.1].")]
    undecided = [_paired("success", 0.0, -0.1, 0.1, "no difference", "no difference", None),
                 _paired("return", -1.0, -1.5, 0.5, "no difference", "no difference", None)]
    assert paired_sentences(undecided, "e") == [(
        "- `ppo` under darac (2 seeds) shows no difference from `goal`: Δ success 0 [-0.1, 0.1], "
        "Δ return -1 [-1.5, 0.5], no interval excludes 0.")]
