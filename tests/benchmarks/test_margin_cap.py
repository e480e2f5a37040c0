"""benchmarks/margin_cap.py on a synthetic two-link evaluate folder with known answers."""

import csv
import importlib.util
import json
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "margin_cap.py"
spec = importlib.util.spec_from_file_location("margin_cap", SCRIPT)
margin_cap = importlib.util.module_from_spec(spec)
spec.loader.exec_module(margin_cap)


def test_goals_nearer_the_boundary_than_the_margin_are_counted_as_the_cap(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({"config": {
        "env_id": "drrac_gym/TwoLink-v1", "env_kwargs": {}, "margin": 0.02}}))
    # The two-link reach is 1.0 m: a goal at 0.995 m has its 2 cm-inside point 1.5 cm away (the
    # cap); goals at 0.5 m and 0.7 m are the policy's own end points.
    rows = [("drrac", "detour", 0.995, "True", 0.015), ("drrac", "detour", 0.5, "True", 0.002),
            ("drrac", "detour", 0.7, "True", 0.3), ("drrac", "detour", 1.5, "False", 0.52),
            ("drrac", "goal", 0.5, "True", 0.0)]
    with open(tmp_path / "episodes.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(("controller", "policy", "goal_0", "goal_1", "reachable", "final_distance"))
        for controller, policy, x, reachable, final in rows:
            writer.writerow((controller, policy, x, 0.0, reachable, final))
    lines = margin_cap.table(tmp_path).splitlines()
    assert lines[0] == "margin 0.02 m"
    # 3 reachable detour goals, 1 capped, 1 of 3 within 1 cm, 1 of the 2 the cap leaves
    assert lines[-1] == "| drrac | detour | 3 | 1 | 33.3 % | 50.0 % |"
    assert margin_cap.main([str(tmp_path / "missing")]) == 2
