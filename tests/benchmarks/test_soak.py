"""A short run of the soak (benchmarks/soak.py), through the same code as the full one."""

import importlib.util
import sys
from pathlib import Path

SOAK = Path(__file__).resolve().parents[2] / "benchmarks" / "soak.py"


def load_soak(monkeypatch):
    spec = importlib.util.spec_from_file_location("soak", SOAK)
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "soak", module)  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_short_soak_has_no_nan_no_exception_and_reports_every_failure(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MUJOCO_LOG.TXT would land here
    soak = load_soak(monkeypatch)
    report = soak.soak(total_steps=2400, workers=1, seed=0, warmup=0)
    totals = soak.totals(report)
    batched = sum(1 for case in soak.cases() if case[3])
    assert batched and 2400 <= totals["steps"] < 2400 + soak.BATCH * batched  # whole vector steps
    assert totals["failures"] > 0  # the undamped rac blows up: the failure path is exercised
    assert soak.problems(report, check_memory=False) == []
    assert "total" in soak.format_report(report)
