"""Two-link analytic kinematics against MuJoCo's own, and the annulus workspace."""

import mujoco
import numpy as np
import pytest

from drrac_gym.envs.arm_env import ASSETS
from drrac_gym.robots.two_link import TwoLinkKinematics
from drrac_gym.robots.workspace import Annulus

KIN = TwoLinkKinematics()


@pytest.fixture(scope="module")
def mj():
    model = mujoco.MjModel.from_xml_path(f"{ASSETS}/two_link.xml")
    return model, mujoco.MjData(model)


def configurations(n=20, seed=0):
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, size=(n, 2))


@pytest.mark.parametrize("q", configurations())
def test_forward_jacobian_and_drift_match_mujoco(mj, q):
    model, data = mj
    qd = np.array([1.3, -2.1])
    data.qpos[:], data.qvel[:] = q, qd
    mujoco.mj_forward(model, data)
    site = model.site("ee").id
    jacp, jdot = np.zeros((3, 2)), np.zeros((3, 2))
    mujoco.mj_jacSite(model, data, jacp, None, site)
    mujoco.mj_jacDot(model, data, jdot, None, data.site_xpos[site], model.site_bodyid[site])
    np.testing.assert_allclose(KIN.forward(q), data.site_xpos[site, :2], atol=1e-12)
    np.testing.assert_allclose(KIN.jacobian(q), jacp[:2], atol=1e-12)
    np.testing.assert_allclose(KIN.jacobian_dot_qdot(q, qd), jdot[:2] @ qd, atol=1e-10)


@pytest.mark.parametrize("elbow", [1, -1])
@pytest.mark.parametrize("q", configurations(10, seed=1))
def test_inverse_round_trips_forward_on_both_branches(q, elbow):
    x = KIN.forward(q)
    q_ik = KIN.inverse(x, elbow=elbow)
    np.testing.assert_allclose(KIN.forward(q_ik), x, atol=1e-10)
    assert np.sign(np.sin(q_ik[1])) == elbow


@pytest.mark.parametrize("x", [(0.0, 1.2), (0.05, 0.0), (0.0, 0.0)])
def test_inverse_rejects_unreachable_points(x):
    with pytest.raises(ValueError, match="out of reach"):
        KIN.inverse(np.array(x))


def test_workspace_is_the_annulus_between_the_singular_circles():
    ws = KIN.workspace
    assert (ws.r_inner, ws.r_outer) == pytest.approx((0.1, 1.0))
    assert ws.contains(np.array([0.0, 0.5])) and not ws.contains(np.array([0.0, 1.2]))
    np.testing.assert_allclose(ws.project(np.array([0.0, 1.2])), [0.0, 1.0])
    np.testing.assert_allclose(ws.project(np.array([0.03, 0.04])), [0.06, 0.08])
    assert ws.distance(np.array([0.0, 1.2])) == pytest.approx(0.2)
    assert ws.distance(np.array([0.03, 0.04])) == pytest.approx(0.05)
    assert ws.distance(np.array([0.3, 0.4])) == 0.0


def test_annulus_rejects_bad_radii():
    with pytest.raises(ValueError, match="r_inner < r_outer"):
        Annulus(1.0, 0.5)
