"""The PUMA 560 wrist centre's reachable set within the joint limits."""

import numpy as np
import pytest

from drrac_gym.robots import puma560 as kin
from drrac_gym.robots.puma560 import BRANCHES, Puma560LimitedWorkspace, branch_of


@pytest.fixture(scope="module")
def ws():
    return Puma560LimitedWorkspace()


def test_points_reached_within_the_limits_are_contained(ws):
    rng = np.random.default_rng(1)
    for q in rng.uniform(kin.QLIM[:3, 0], kin.QLIM[:3, 1], (200, 3)):
        p = kin.wrist_centre(q)
        assert ws.contains(p) and ws.distance(p) == 0.0


def test_a_point_reached_only_beyond_the_limits_is_out_and_projects_into_the_set(ws):
    rng = np.random.default_rng(2)
    samples = np.array([kin.wrist_centre(q) for q in
                        rng.uniform(kin.QLIM[:3, 0], kin.QLIM[:3, 1], (200_000, 3))])
    found = 0
    for q in rng.uniform(-np.pi, np.pi, (400, 3)):
        p = kin.wrist_centre(q)
        if ws.contains(p):
            continue
        found += 1
        nearest = ws.project(p)
        assert ws.contains(nearest) or ws.distance(nearest) < 1e-6
        brute = np.min(np.linalg.norm(samples - p, axis=1))
        assert ws.distance(p) <= brute + 1e-9  # never worse than 200 000 samples (which are
        # sparse near the limits' boundary: the least-squares point is often 1-2 cm closer)
    assert found > 20


@pytest.mark.parametrize("branch", BRANCHES)
def test_branch_of_recovers_the_branch(branch):
    p = np.array([0.3, 0.4, 0.2])
    assert branch_of(kin.ik_wrist_centre(p, *branch)) == branch


def test_pose_path_refuses_a_wrist_beyond_its_limits():
    from drrac_gym.robots.puma560 import on_branch_pose_path

    q0 = np.array([0.3, 1.0, -2.2, 0.4, 0.9, 0.2])
    here = kin.fk(q0)
    assert on_branch_pose_path(q0, [here[:3, 3]], here[:3, :3], kin.QLIM)
    beyond = q0.copy()
    beyond[3] = kin.QLIM[3, 1] + 0.3  # joint 4 past +170°: the same pose needs q4 out of range
    far = kin.fk(beyond)
    assert not on_branch_pose_path(q0, [far[:3, 3]], far[:3, :3], kin.QLIM)
