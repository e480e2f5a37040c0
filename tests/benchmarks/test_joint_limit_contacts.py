"""benchmarks/joint_limit_contacts.py: its geometry helpers on cases with known answers."""

import importlib.util
from pathlib import Path

import numpy as np

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "joint_limit_contacts.py"
spec = importlib.util.spec_from_file_location("joint_limit_contacts", SCRIPT)
jlc = importlib.util.module_from_spec(spec)
spec.loader.exec_module(jlc)


def test_axis_distance_of_a_segment():
    # across the axis: 0; parallel to it at 0.3 m: 0.3; ending 0.2 m from it: 0.2
    assert jlc.axis_distance(np.array([0.5, 0.0, 0.1]), np.array([-0.5, 0.0, 0.4])) < 1e-9
    assert np.isclose(jlc.axis_distance(np.array([0.3, 0.0, -0.2]), np.array([0.3, 0.0, 0.5])), 0.3)
    assert np.isclose(jlc.axis_distance(np.array([0.6, 0.0, 0.0]), np.array([0.2, 0.0, 0.0])), 0.2)


def test_goal_kind_and_shell_margin():
    q0 = np.deg2rad([0.0, 45.0, -90.0, 0.0, 0.0, 0.0])
    assert jlc.goal_kind(np.array([0.05, 0.0, 0.3]), False) == "cylinder"
    assert jlc.goal_kind(np.array([1.0, 0.5, 0.2]), False) == "beyond shell"
    assert jlc.goal_kind(np.array([0.05, 0.0, 0.3]), True) == "reachable"
    assert jlc.shell_margin_joint2(q0, np.array([0.4, -0.15, 0.3])) is None  # inside the shell
    margin = jlc.shell_margin_joint2(q0, np.array([1.0, -0.15, 0.3]))
    assert margin is not None and 0.0 < margin < 180.0


def test_usage_and_a_missing_folder(tmp_path):
    assert jlc.main([]) == 2
    assert jlc.main([str(tmp_path)]) == 2
