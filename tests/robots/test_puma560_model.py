"""The PUMA 560 MJCF model: generator, structure, FK/Jacobian vs the analytic ones, dynamics vs
an independent recursive Newton-Euler on the same parameter table."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from drrac_gym.robots.puma560 import (
    PUMA560_XML_PATH,
    QR,
    fk,
    flange_jacobian,
    load_puma560_model,
    wrist_centre_jacobian,
)
from drrac_gym.robots.puma560 import generate as gen
from drrac_gym.robots.puma560 import params as P

NAMED = {"qz": P.QZ, "qr": P.QR, "qs": P.QS, "qn": P.QN}
PEDESTAL = np.array([0.0, 0.0, P.BASE_HEIGHT])
G_VEC = np.array([0.0, 0.0, -P.GRAVITY])


@pytest.fixture(scope="module")
def model():
    return load_puma560_model()


@pytest.fixture()
def data(model):
    return mujoco.MjData(model)


def random_q(rng, n):
    return rng.uniform(P.QLIM[:, 0], P.QLIM[:, 1], size=(n, 6))


# ---------------------------------------------------------------- independent RNE (base frame)
def _dh(theta, d, a, alpha):
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, d],
            [0, 0, 0, 1],
        ]
    )


def rne(q, qd, qdd, gravity=G_VEC):
    """Joint torques of the DH table (+ armature), by recursive Newton-Euler in frame {0}."""
    T = np.eye(4)
    frames = [T]
    for i in range(6):
        T = T @ _dh(q[i], P.DH_D[i], P.DH_A[i], P.DH_ALPHA[i])
        frames.append(T)
    w = np.zeros(3)
    wd = np.zeros(3)
    a = -np.asarray(gravity, float)  # acceleration of the origin of frame {0}
    F, N, c = [], [], []
    for i in range(6):
        z = frames[i][:3, 2]
        p_prev, p = frames[i][:3, 3], frames[i + 1][:3, 3]
        R = frames[i + 1][:3, :3]
        w_new = w + z * qd[i]
        wd = wd + z * qdd[i] + np.cross(w, z * qd[i])
        w = w_new
        a = a + np.cross(wd, p - p_prev) + np.cross(w, np.cross(w, p - p_prev))
        ci = p + R @ P.LINK_COM[i]
        ac = a + np.cross(wd, ci - p) + np.cross(w, np.cross(w, ci - p))
        Iw = R @ P.LINK_INERTIA[i] @ R.T
        F.append(P.LINK_MASS[i] * ac)
        N.append(Iw @ wd + np.cross(w, Iw @ w))
        c.append(ci)
    tau = np.zeros(6)
    f_next, n_next = np.zeros(3), np.zeros(3)
    for i in reversed(range(6)):
        p_prev, p = frames[i][:3, 3], frames[i + 1][:3, 3]
        f = F[i] + f_next
        n = N[i] + n_next + np.cross(c[i] - p_prev, F[i]) + np.cross(p - p_prev, f_next)
        tau[i] = frames[i][:3, 2] @ n + P.ARMATURE[i] * qdd[i]
        f_next, n_next = f, n
    return tau


def rne_mass_matrix(q):
    return np.column_stack(
        [rne(q, np.zeros(6), np.eye(6)[j], gravity=np.zeros(3)) for j in range(6)]
    )


def mj_mass_matrix(model, data, q):
    data.qpos[:] = q
    data.qvel[:] = 0
    mujoco.mj_forward(model, data)
    M = np.zeros((6, 6))
    mujoco.mj_fullM(model, data, M)
    return M


# ---------------------------------------------------------------- generator and structure
def test_shipped_xml_is_generator_output():
    assert PUMA560_XML_PATH.read_text() == gen.generate_xml()


def test_structure(model):
    assert model.opt.timestep == 0.001
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    np.testing.assert_allclose(model.opt.gravity, [0, 0, -9.81])
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert np.all(model.geom_contype == 0) and np.all(model.geom_conaffinity == 0)
    assert model.vis.global_.offwidth == 1280 and model.vis.global_.offheight == 960
    assert model.njnt == 6 and model.nq == 6 and model.nv == 6 and model.nu == 6
    for i, name in enumerate(P.JOINT_NAMES):
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert j == i and model.jnt_qposadr[j] == i and model.jnt_dofadr[j] == i
        assert int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_HINGE)
        assert model.jnt_limited[j] == 1
        np.testing.assert_allclose(model.jnt_range[j], P.QLIM[i], rtol=1e-15)
    np.testing.assert_allclose(model.dof_armature, P.JM * P.G**2, rtol=1e-12)
    np.testing.assert_array_equal(model.dof_damping, 0)
    np.testing.assert_array_equal(model.dof_frictionloss, 0)
    for i, name in enumerate(P.ACTUATOR_NAMES):
        a = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        assert model.actuator_trnid[a, 0] == i
        assert model.actuator_gear[a, 0] == 1 and model.actuator_ctrllimited[a] == 1
        np.testing.assert_array_equal(model.actuator_ctrlrange[a], [-P.TORQUE_LIMITS[i], P.TORQUE_LIMITS[i]])
    assert np.all(model.geom_group[model.geom_bodyid > 0] == 1)


def test_exact_inertia_installed(model):
    for i, name in enumerate(P.BODY_NAMES):
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        assert model.body_mass[b] == P.LINK_MASS[i]
        np.testing.assert_array_equal(model.body_inertia[b], P.LINK_INERTIA_DIAG[i])
        np.testing.assert_array_equal(model.body_ipos[b], P.LINK_COM[i])
        np.testing.assert_array_equal(model.body_iquat[b], [1, 0, 0, 0])
    # the raw XML compiles with the stand-ins, and MuJoCo would reject the table values
    raw = mujoco.MjModel.from_xml_path(str(PUMA560_XML_PATH))
    assert raw.body_mass[mujoco.mj_name2id(raw, mujoco.mjtObj.mjOBJ_BODY, "link1")] == 1.0
    bad = PUMA560_XML_PATH.read_text().replace(
        'diaginertia="0.066 0.086 0.0201"', 'diaginertia="0.066 0.086 0.0125"'
    )
    with pytest.raises(ValueError):
        mujoco.MjModel.from_xml_string(bad)


def test_link1_standin_is_dynamically_exact():
    """Only link 3's stand-in changes M(q): the link-1 stand-in is equivalent."""
    raw = mujoco.MjModel.from_xml_path(str(PUMA560_XML_PATH))
    b3 = mujoco.mj_name2id(raw, mujoco.mjtObj.mjOBJ_BODY, "link3")
    raw.body_inertia[b3] = P.LINK_INERTIA_DIAG[2]
    d = mujoco.MjData(raw)
    rng = np.random.default_rng(7)
    for q in random_q(rng, 10):
        np.testing.assert_allclose(mj_mass_matrix(raw, d, q), rne_mass_matrix(q), atol=1e-12)


# ---------------------------------------------------------------- kinematics vs analytic
def test_base_frame_and_zero_pose(model, data):
    mujoco.mj_kinematics(model, data)
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base")
    np.testing.assert_allclose(data.xpos[b], PEDESTAL)
    np.testing.assert_allclose(data.xmat[b].reshape(3, 3), np.eye(3))


def test_fk_matches_mujoco(model, data):
    rng = np.random.default_rng(8)
    wc = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "wrist_centre")
    fl = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "flange")
    qs = np.vstack([random_q(rng, 100), *NAMED.values()])
    for q in qs:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        T = fk(q)
        np.testing.assert_allclose(data.site_xpos[fl] - PEDESTAL, T[:3, 3], atol=1e-9)
        np.testing.assert_allclose(data.site_xpos[wc] - PEDESTAL, T[:3, 3], atol=1e-9)
        np.testing.assert_allclose(data.site_xmat[fl].reshape(3, 3), T[:3, :3], atol=1e-9)
        # every body is its DH frame
        from drrac_gym.robots.puma560 import link_transforms

        for i, Ti in enumerate(link_transforms(q)):
            np.testing.assert_allclose(data.xpos[i + 2] - PEDESTAL, Ti[:3, 3], atol=1e-9)
            np.testing.assert_allclose(data.xmat[i + 2].reshape(3, 3), Ti[:3, :3], atol=1e-9)


def test_qr_wrist_centre_in_mujoco(model, data):
    data.qpos[:] = QR
    mujoco.mj_kinematics(model, data)
    wc = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "wrist_centre")
    np.testing.assert_allclose(
        data.site_xpos[wc] - PEDESTAL, [0.0203, -0.15005, 0.8636], atol=1e-12
    )


def test_jacobians_match_mujoco(model, data):
    rng = np.random.default_rng(9)
    wc = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "wrist_centre")
    fl = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "flange")
    jp, jr = np.zeros((3, 6)), np.zeros((3, 6))
    for q in random_q(rng, 100):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        J = flange_jacobian(q)
        mujoco.mj_jacSite(model, data, jp, jr, wc)
        np.testing.assert_allclose(jp, wrist_centre_jacobian(q), atol=1e-9)
        # the wrist_centre site is on link 5 (frame {5}): joint 6 does not turn it
        np.testing.assert_allclose(jr[:, :5], J[3:, :5], atol=1e-9)
        np.testing.assert_allclose(jr[:, 5], 0, atol=1e-15)
        mujoco.mj_jacSite(model, data, jp, jr, fl)
        np.testing.assert_allclose(np.vstack([jp, jr]), J, atol=1e-9)


# ---------------------------------------------------------------- dynamics
def test_mass_matrix_spd_and_independent_of_q1(model, data):
    rng = np.random.default_rng(10)
    for q in random_q(rng, 30):
        M = mj_mass_matrix(model, data, q)
        np.testing.assert_allclose(M, M.T, atol=1e-14)
        assert np.linalg.eigvalsh(M).min() > 0
        q2 = q.copy()
        q2[0] = rng.uniform(*P.QLIM[0])
        np.testing.assert_allclose(mj_mass_matrix(model, data, q2), M, atol=1e-12)


def _gravity(model, data, q):
    data.qpos[:] = q
    data.qvel[:] = 0
    mujoco.mj_forward(model, data)
    return data.qfrc_bias.copy()


def test_gravity_torque_zero_for_joint1_and_wrist_at_qr(model, data):
    rng = np.random.default_rng(11)
    for q in random_q(rng, 30):
        assert abs(_gravity(model, data, q)[0]) < 1e-12
    g = _gravity(model, data, QR)
    np.testing.assert_allclose(g[3:], 0, atol=1e-12)
    assert abs(g[1]) > 0.1  # the shoulder still carries the offset centres of mass


@pytest.mark.parametrize("name", list(NAMED))
def test_mass_matrix_and_gravity_match_rne(model, data, name):
    q = NAMED[name]
    np.testing.assert_allclose(mj_mass_matrix(model, data, q), rne_mass_matrix(q), atol=1e-12)
    np.testing.assert_allclose(
        _gravity(model, data, q), rne(q, np.zeros(6), np.zeros(6)), atol=1e-12
    )


def test_bias_forces_match_rne_with_velocity(model, data):
    rng = np.random.default_rng(12)
    for q in random_q(rng, 20):
        qd = rng.normal(0, 2.0, 6)
        data.qpos[:] = q
        data.qvel[:] = qd
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(data.qfrc_bias, rne(q, qd, np.zeros(6)), atol=1e-10)
        M = np.zeros((6, 6))
        mujoco.mj_fullM(model, data, M)
        np.testing.assert_allclose(M, rne_mass_matrix(q), atol=1e-12)


def test_armature_on_the_diagonal(model, data):
    M = mj_mass_matrix(model, data, P.QZ)
    arm = P.JM * P.G**2
    np.testing.assert_allclose(
        arm, [0.78403, 2.3248, 0.57687, 0.19079, 0.17071, 0.19406], rtol=2e-4
    )
    assert np.all(np.diag(M) > arm)


def test_gravity_holds_the_arm(model, data):
    """Applying the gravity torque keeps the arm still (sanity of signs and actuators)."""
    q0 = P.QN - np.array([0, 0, 2 * np.pi, 0, 0, 0])  # qn's q3 = pi is outside qlim; -pi is not
    data.qpos[:] = q0
    data.qvel[:] = 0
    mujoco.mj_forward(model, data)
    for _ in range(200):
        data.ctrl[:] = data.qfrc_bias
        mujoco.mj_step(model, data)
    np.testing.assert_allclose(data.qpos, q0, atol=1e-9)
