"""Pure-NumPy PUMA 560 kinematics: FK, Jacobians, IK branches, workspace, paper frame."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from drrac_gym.robots import puma560 as K
from drrac_gym.robots.puma560 import (
    A2,
    A3,
    D3,
    D4,
    QLIM,
    QN,
    QR,
    QS,
    QZ,
    Puma560Kinematics,
    Puma560WristWorkspace,
    base_to_paper,
    fk,
    flange_jacobian,
    ik_pose,
    ik_wrist_centre,
    paper_to_base,
    wrist_centre,
    wrist_centre_jacobian,
)

BRANCHES = list(itertools.product(("right", "left"), ("up", "down"), ("noflip", "flip")))


def random_q(rng, n):
    return rng.uniform(QLIM[:, 0], QLIM[:, 1], size=(n, 6))


def test_constants():
    assert (A2, A3, D3, D4) == (0.4318, 0.0203, 0.15005, 0.4318)
    np.testing.assert_array_equal(QZ, np.zeros(6))
    np.testing.assert_allclose(QR, [0, np.pi / 2, -np.pi / 2, 0, 0, 0])
    np.testing.assert_allclose(QS, [0, 0, -np.pi / 2, 0, 0, 0])
    np.testing.assert_allclose(QN, [0, np.pi / 4, np.pi, 0, np.pi / 4, 0])


def test_named_poses():
    np.testing.assert_allclose(wrist_centre(QR), [0.0203, -0.15005, 0.8636], atol=1e-15)
    np.testing.assert_allclose(fk(QR)[:3, 3], [0.0203, -0.15005, 0.8636], atol=1e-15)
    # qr: flange frame = frame {0} (arm up, tool z up)
    np.testing.assert_allclose(fk(QR)[:3, :3], np.eye(3), atol=1e-15)
    # qz: the L shape: upper arm along x, forearm up
    np.testing.assert_allclose(wrist_centre(QZ), [A2 + A3, -D3, D4], atol=1e-15)
    # qs: stretched out along x
    np.testing.assert_allclose(wrist_centre(QS), [A2 + D4, -D3, -A3], atol=1e-15)


def test_fk_wrist_centre_consistent():
    rng = np.random.default_rng(0)
    for q in random_q(rng, 50):
        T = fk(q)
        np.testing.assert_allclose(T[:3, 3], wrist_centre(q), atol=1e-14)
        np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-14)
        np.testing.assert_allclose(wrist_centre(q[:3]), wrist_centre(q), atol=0)


def _rot_log(R):
    """Axis-angle vector of a small rotation (first order is enough for FD)."""
    return 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


def test_jacobians_match_finite_differences():
    rng = np.random.default_rng(1)
    h = 1e-6
    for q in random_q(rng, 30):
        J = flange_jacobian(q)
        Jw = wrist_centre_jacobian(q)
        np.testing.assert_allclose(J[:3], Jw, atol=0)
        R0 = fk(q)[:3, :3]
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            dp = (wrist_centre(q + dq) - wrist_centre(q - dq)) / (2 * h)
            np.testing.assert_allclose(Jw[:, i], dp, atol=1e-8)
            dR = fk(q + dq)[:3, :3] @ R0.T
            dRm = fk(q - dq)[:3, :3] @ R0.T
            w = (_rot_log(dR) - _rot_log(dRm)) / (2 * h)
            np.testing.assert_allclose(J[3:, i], w, atol=1e-8)


def test_class_interface():
    k = Puma560Kinematics()
    np.testing.assert_allclose(k.fk(QN), fk(QN))
    np.testing.assert_allclose(k.flange_jacobian(QN), flange_jacobian(QN))
    assert k.within_limits(QR) and not k.within_limits(np.r_[3.0, 0, 0, 0, 0, 0])


@pytest.mark.parametrize("arm,elbow,wrist", BRANCHES)
def test_ik_round_trips_every_branch(arm, elbow, wrist):
    rng = np.random.default_rng(2)
    for q in random_q(rng, 40):
        T = fk(q)
        qi = ik_pose(T[:3, 3], T[:3, :3], arm, elbow, wrist)
        Ti = fk(qi)
        np.testing.assert_allclose(Ti, T, atol=1e-9)
        qw = ik_wrist_centre(T[:3, 3], arm, elbow)
        np.testing.assert_allclose(qw, qi[:3], atol=0)
        np.testing.assert_allclose(wrist_centre(qw), T[:3, 3], atol=1e-9)
        # branch labels hold
        r, _ = K.kinematics._arm_plane(*qw)
        assert (r > 0) == (arm == "right")
        b = np.sin(qw[2] + K.PHI3)
        assert (b < 0) == ((arm == "right") == (elbow == "up"))
        assert (qi[4] >= 0) if wrist == "flip" else (qi[4] <= 0)


def test_ik_recovers_the_original_branch():
    rng = np.random.default_rng(3)
    hits = 0
    for q in random_q(rng, 40):
        T = fk(q)
        sols = [ik_pose(T[:3, 3], T[:3, :3], *b) for b in BRANCHES]
        d = [np.max(np.abs(np.angle(np.exp(1j * (s - q))))) for s in sols]
        hits += min(d) < 1e-7
    assert hits == 40


def test_qr_is_right_arm_elbow_up_side():
    q0 = np.r_[0.0, np.pi / 2, -np.pi / 2 - 0.5]  # elbow bent further than at qr
    np.testing.assert_allclose(ik_wrist_centre(wrist_centre(q0), "right", "up"), q0, atol=1e-12)
    # qr itself: the forearm leans slightly forward of the upper arm (q3 + phi < 0)
    np.testing.assert_allclose(ik_wrist_centre(wrist_centre(QR), "right", "up"), QR[:3], atol=1e-7)
    qd = ik_wrist_centre(wrist_centre(np.r_[0, 0.2, -0.9]), "right", "down")
    np.testing.assert_allclose(qd, [0, 0.2, -0.9], atol=1e-12)


def test_ik_unreachable_raises():
    with pytest.raises(ValueError, match="joint-1 axis"):
        ik_wrist_centre([0.05, 0.05, 0.5])
    with pytest.raises(ValueError, match="arm\\s+plane"):
        ik_wrist_centre([1.0, 0.0, 0.5])
    with pytest.raises(ValueError):
        ik_wrist_centre([0.3, 0.2, 0.1], arm="middle")
    with pytest.raises(ValueError):
        ik_pose([0.3, 0.2, 0.1], 2 * np.eye(3))
    with pytest.raises(ValueError):
        ik_wrist_centre([np.nan, 0.2, 0.1])


def test_ik_on_the_singular_circle_and_wrist_singularity():
    p = wrist_centre(QR)  # right on the cylinder? no: horizontal distance sqrt(a3^2 + d3^2)
    q = ik_pose(p, np.eye(3), "right", "up", "noflip")
    np.testing.assert_allclose(fk(q), fk(QR), atol=1e-9)
    # wrist centre exactly on the cylinder (r = 0): both arm branches coincide
    pc = np.array([0.0, -D3, 0.7])
    ql = ik_wrist_centre(pc, "left", "up")
    qr_ = ik_wrist_centre(pc, "right", "up")
    np.testing.assert_allclose(wrist_centre(ql), pc, atol=1e-12)
    np.testing.assert_allclose(wrist_centre(qr_), pc, atol=1e-12)


def test_experiment_start_configuration():
    p = paper_to_base([-0.1, 0.2, 0.8])
    q = ik_pose(p, np.eye(3), "right", "up", "flip")
    np.testing.assert_allclose(np.degrees(q), [-21.3, 97.3, -125.3, 0.0, 28.0, 21.3], atol=0.05)
    assert K.within_limits(q)
    np.testing.assert_allclose(fk(q)[:3, 3], p, atol=1e-12)
    np.testing.assert_allclose(fk(q)[:3, 2], [0, 0, 1], atol=1e-12)
    # not flipped, joint 4 would sit at 180 deg, outside its limits [-110, 170] deg
    qn = ik_pose(p, np.eye(3), "right", "up", "noflip")
    assert abs(abs(qn[3]) - np.pi) < 1e-9 and not K.within_limits(qn)


def test_paper_frame():
    np.testing.assert_allclose(paper_to_base([-0.1, 0.2, 0.8]), [0.1, -0.2, 0.8])
    np.testing.assert_allclose(base_to_paper(paper_to_base([0.15, -0.15, 0.8])), [0.15, -0.15, 0.8])
    pts = np.arange(12.0).reshape(4, 3)
    np.testing.assert_allclose(paper_to_base(pts)[:, :2], -pts[:, :2])
    # experiment-3 target (older d4): about 1 mm out of reach; qr's wrist centre is the stand-in
    ws = Puma560WristWorkspace()
    d = ws.distance(paper_to_base([-0.0203, 0.1501, 0.8649]))
    assert 0.0005 < d < 0.002
    np.testing.assert_allclose(base_to_paper(wrist_centre(QR)), [-0.0203, 0.15005, 0.8636])
    with pytest.raises(ValueError):
        paper_to_base([1.0, 2.0])


class TestWorkspace:
    ws = Puma560WristWorkspace()

    def test_radii(self):
        L3 = np.hypot(A3, D4)
        assert self.ws.r_min == pytest.approx(abs(A2 - L3))
        assert self.ws.r_max == pytest.approx(A2 + L3)

    def test_contains_matches_ik(self):
        rng = np.random.default_rng(4)
        pts = rng.uniform(-1.0, 1.0, size=(400, 3))
        inside = self.ws.contains(pts)
        assert inside.shape == (400,) and inside.any() and not inside.all()
        for p, c in zip(pts, inside):
            try:
                ik_wrist_centre(p)
                reachable = True
            except ValueError:
                reachable = False
            assert reachable == bool(c)

    def test_reachable_wrist_centres_are_inside(self):
        rng = np.random.default_rng(5)
        for q in random_q(rng, 100):
            assert self.ws.contains(wrist_centre(q), tol=1e-12)

    def test_inside_cylinder_projects_to_radius_d3(self):
        x = np.array([0.05, 0.02, 0.6])
        p = self.ws.project(x)
        assert np.hypot(p[0], p[1]) == pytest.approx(D3, abs=1e-15)
        assert p[2] == pytest.approx(0.6)
        np.testing.assert_allclose(p[:2] / D3, x[:2] / np.hypot(*x[:2]))
        assert self.ws.distance(x) == pytest.approx(D3 - np.hypot(0.05, 0.02))
        # on the axis: the -y side is chosen
        np.testing.assert_allclose(self.ws.project([0, 0, 0.5]), [0, -D3, 0.5], atol=1e-15)

    def test_joint_limits_remove_the_core_around_the_shoulder(self):
        # arm-plane distance 0.25 m < 0.312 m: kinematically reachable, not within the limits
        p = np.array([0.25, -D3, 0.0])
        assert self.ws.contains(p)
        for arm, elbow in itertools.product(("right", "left"), ("up", "down")):
            q = ik_wrist_centre(p, arm, elbow)
            np.testing.assert_allclose(wrist_centre(q), p, atol=1e-12)
            assert not K.within_limits(q)
        q = ik_wrist_centre(np.array([0.33, -D3, 0.0]), "right", "up")
        assert K.within_limits(q)

    def test_inside_points(self):
        for x in (wrist_centre(QR), wrist_centre(QN), [0.3, 0.3, 0.3]):
            assert self.ws.contains(x)
            np.testing.assert_array_equal(self.ws.project(x), x)
            assert self.ws.distance(x) == 0.0

    def test_outside_sphere(self):
        x = np.array([1.0, 1.0, 1.0])
        p = self.ws.project(x)
        np.testing.assert_allclose(np.linalg.norm(p), self.ws.R_out)
        np.testing.assert_allclose(p / np.linalg.norm(p), x / np.linalg.norm(x))
        # the paper's experiment-2 target projects onto the singular circle
        x2 = paper_to_base([-0.05, 0.05, 0.8])
        p2 = self.ws.project(x2)
        assert np.hypot(*p2[:2]) == pytest.approx(D3) and p2[2] == pytest.approx(0.8)

    def test_above_the_cylinder_goes_to_the_edge_circle(self):
        x = np.array([0.0, -0.01, 1.2])
        p = self.ws.project(x)
        np.testing.assert_allclose(p, [0.0, -D3, self.ws.r_max], atol=1e-12)

    def test_projection_is_nearest_by_sampling(self):
        rng = np.random.default_rng(6)
        # dense sample of the reachable set: wrist centres of random configurations
        q = rng.uniform(-np.pi, np.pi, size=(60000, 3))
        samples = np.array([wrist_centre(qq) for qq in q])
        for x in (
            [0.9, 0.2, 0.4],
            [0.05, -0.03, 0.3],
            [0.0, 0.02, 1.1],
            [-0.6, -0.6, -0.5],
            [0.01, 0.0, 0.0],
            [0.02, 0.1, -0.95],
        ):
            x = np.asarray(x, float)
            p = self.ws.project(x)
            assert not self.ws.contains(x)
            assert self.ws.contains(p, tol=1e-12)
            # on the boundary: a small step towards x leaves the set
            assert not self.ws.contains(p + 1e-6 * (x - p) / np.linalg.norm(x - p), tol=0)
            d_samples = np.min(np.linalg.norm(samples - x, axis=1))
            assert self.ws.distance(x) <= d_samples + 1e-12
            assert self.ws.distance(x) == pytest.approx(np.linalg.norm(p - x))
