"""The Panda model against independent sources: Franka's published kinematics and limits, and
the Gaz et al. (2019) inertial parameters through a recursive Newton–Euler written here.

The published numbers are typed in this file again (not read from drrac_gym.robots.panda), so
a wrong entry in the package's table or in the MJCF shows up as a mismatch."""

import mujoco
import numpy as np
import pytest

from drrac_gym.errors import InvalidArgumentError
from drrac_gym.robots.panda import PANDA_XML_PATH, PandaRobot
from drrac_gym.robots.panda import kinematics as kin

# Franka Control Interface documentation: modified DH (a_{i-1}, d_i, alpha_{i-1}), flange 0.107 m.
FRANKA_DH = [(0, 0.333, 0), (0, 0, -np.pi / 2), (0, 0.316, np.pi / 2), (0.0825, 0, np.pi / 2),
             (-0.0825, 0.384, -np.pi / 2), (0, 0, np.pi / 2), (0.088, 0, np.pi / 2)]
FLANGE = 0.107
Q_MIN = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
Q_MAX = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
TAU_MAX = [87, 87, 87, 87, 12, 12, 12]
# Gaz et al. 2019, supplementary Tables VIII-IX: mass, centre of mass (link frame), inertia about
# the centre of mass (Ixx, Ixy, Ixz, Iyy, Iyz, Izz).
GAZ_MASS = [4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522]
GAZ_COM = [(3.875e-3, 2.081e-3, 0), (-3.141e-3, -2.872e-2, 3.495e-3),
           (2.7518e-2, 3.9252e-2, -6.6502e-2), (-5.317e-2, 1.04419e-1, 2.7454e-2),
           (-1.1953e-2, 4.1065e-2, -3.8437e-2), (6.0149e-2, -1.4117e-2, -1.0517e-2),
           (1.0517e-2, -4.252e-3, 6.1597e-2)]
GAZ_INERTIA = [(7.0337e-1, -1.39e-4, 6.772e-3, 7.0661e-1, 1.9169e-2, 9.117e-3),
               (7.962e-3, -3.925e-3, 1.0254e-2, 2.811e-2, 7.04e-4, 2.5995e-2),
               (3.7242e-2, -4.761e-3, -1.1396e-2, 3.6155e-2, -1.2805e-2, 1.083e-2),
               (2.5853e-2, 7.796e-3, -1.332e-3, 1.9552e-2, 8.641e-3, 2.8323e-2),
               (3.5549e-2, -2.117e-3, -4.037e-3, 2.9474e-2, 2.29e-4, 8.627e-3),
               (1.964e-3, 1.09e-4, -1.158e-3, 4.354e-3, 3.41e-4, 5.433e-3),
               (1.2516e-2, -4.28e-4, -1.196e-3, 1.0027e-2, -7.41e-4, 4.815e-3)]
GRAVITY = np.array([0.0, 0.0, -9.81])


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


def link_transforms(q):
    """Craig's T_{i-1,i} = Rx(alpha) Tx(a) Rz(q) Tz(d), from elementary transforms."""
    return [rot_x(al) @ trans(a, 0, 0) @ rot_z(qi) @ trans(0, 0, d)
            for (a, d, al), qi in zip(FRANKA_DH, q)]


def flange_pose(q):
    T = np.eye(4)
    for A in link_transforms(q):
        T = T @ A
    return T @ trans(0, 0, FLANGE)


def rne(q, qd, qdd, gravity=GRAVITY):
    """Joint torques of the Gaz et al. link parameters (recursive Newton–Euler, link frames)."""
    A = link_transforms(q)
    w, dw, dv = np.zeros(3), np.zeros(3), -np.asarray(gravity, float)
    forces = []
    for i in range(7):
        R, p = A[i][:3, :3], A[i][:3, 3]
        z = np.array([0, 0, 1.0])
        w_new = R.T @ w + qd[i] * z
        dw_new = R.T @ dw + np.cross(R.T @ w, qd[i] * z) + qdd[i] * z
        dv = R.T @ (dv + np.cross(dw, p) + np.cross(w, np.cross(w, p)))
        w, dw = w_new, dw_new
        c, m = np.array(GAZ_COM[i]), GAZ_MASS[i]
        xx, xy, xz, yy, yz, zz = GAZ_INERTIA[i]
        inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        a_c = dv + np.cross(dw, c) + np.cross(w, np.cross(w, c))
        forces.append((m * a_c, inertia @ dw + np.cross(w, inertia @ w), c))
    f, n = np.zeros(3), np.zeros(3)
    tau = np.zeros(7)
    for i in reversed(range(7)):
        F, N, c = forces[i]
        if i < 6:
            R, p = A[i + 1][:3, :3], A[i + 1][:3, 3]
            n_child, f_child = R @ n, R @ f
            n = N + n_child + np.cross(c, F) + np.cross(p, f_child)
            f = F + f_child
        else:
            n, f = N + np.cross(c, F), F
        tau[i] = n[2]
    return tau


@pytest.fixture(scope="module")
def model():
    return PandaRobot().load_model()


@pytest.fixture
def data(model):
    return mujoco.MjData(model)


def random_q(n, seed=0):
    return np.random.default_rng(seed).uniform(Q_MIN, Q_MAX, (n, 7))


def test_end_effector_equals_franka_dh_at_1000_configurations(model, data):
    site = model.site("ee").id
    qs = random_q(1000)
    analytic_p, analytic_r = kin.ee_pose(qs)
    worst = 0.0
    for q, p, r in zip(qs, analytic_p, analytic_r):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        T = flange_pose(q)
        worst = max(worst, np.max(np.abs(data.site_xpos[site] - T[:3, 3])),
                    np.max(np.abs(data.site_xmat[site].reshape(3, 3) - T[:3, :3])),
                    np.max(np.abs(p - T[:3, 3])), np.max(np.abs(r - T[:3, :3])))
    assert worst <= 1e-9


def test_zero_pose_flange_is_where_franka_puts_it(model, data):
    mujoco.mj_kinematics(model, data)
    np.testing.assert_allclose(data.site_xpos[model.site("flange").id], [0.088, 0, 0.926], atol=1e-12)


def test_ee_offset_moves_the_end_effector_along_the_flange_z_axis():
    model = PandaRobot(ee_offset=0.1).load_model()
    data = mujoco.MjData(model)
    for q in random_q(20, seed=1):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        T = flange_pose(q)
        np.testing.assert_allclose(data.site_xpos[model.site("ee").id], T[:3, 3] + 0.1 * T[:3, 2],
                                   atol=1e-12)
        np.testing.assert_allclose(kin.ee_pose(q, 0.1)[0], T[:3, 3] + 0.1 * T[:3, 2], atol=1e-12)


@pytest.mark.parametrize("offset", [-0.01, 0.6, float("nan")])
def test_a_bad_ee_offset_names_the_parameter(offset):
    with pytest.raises(InvalidArgumentError, match="ee_offset"):
        PandaRobot(ee_offset=offset)


def test_analytic_jacobian_matches_mujoco(model, data):
    site = model.site("ee").id
    for q in random_q(50, seed=2):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        jacp, jacr = np.zeros((3, 7)), np.zeros((3, 7))
        mujoco.mj_jacSite(model, data, jacp, jacr, site)
        np.testing.assert_allclose(kin.jacobian(q), np.vstack([jacp, jacr]), atol=1e-12)


def test_joint_ranges_and_torque_limits_are_franka_published_values(model):
    assert model.nv == model.nu == 7
    assert np.all(model.jnt_type == int(mujoco.mjtJoint.mjJNT_HINGE))
    assert np.all(model.jnt_limited == 1)
    np.testing.assert_array_equal(model.jnt_range, np.c_[Q_MIN, Q_MAX])
    assert np.all(model.actuator_ctrllimited == 1)
    np.testing.assert_array_equal(model.actuator_ctrlrange, np.c_[np.negative(TAU_MAX), TAU_MAX])
    np.testing.assert_array_equal(model.actuator_gear[:, 0], 1.0)
    np.testing.assert_array_equal(model.actuator_trnid[:, 0], np.arange(7))


def test_no_friction_damping_or_armature(model):
    for field in (model.dof_damping, model.dof_frictionloss, model.dof_armature):
        np.testing.assert_array_equal(field, 0.0)


def test_mass_matrix_and_bias_forces_equal_newton_euler_of_the_gaz_parameters(model, data):
    rng = np.random.default_rng(3)
    M = np.zeros((7, 7))
    for q in random_q(50, seed=4):
        qd = rng.uniform(-2.0, 2.0, 7)
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, M)
        columns = np.array([rne(q, np.zeros(7), e, gravity=np.zeros(3)) for e in np.eye(7)]).T
        np.testing.assert_allclose(M, columns, atol=1e-9, rtol=0)
        np.testing.assert_allclose(data.qfrc_bias, rne(q, qd, np.zeros(7)), atol=1e-9, rtol=0)


def test_newton_euler_here_is_consistent_with_mujoco_mass_and_inverse_dynamics(model, data):
    """The test's own RNE agrees with MuJoCo's inverse dynamics for a non-zero q̈ (its sum of
    M q̈ and bias), so the comparison above checks M and bias separately and together."""
    rng = np.random.default_rng(5)
    q, qd, qdd = random_q(1, seed=6)[0], rng.uniform(-1, 1, 7), rng.uniform(-5, 5, 7)
    data.qpos[:], data.qvel[:], data.qacc[:] = q, qd, qdd
    mujoco.mj_inverse(model, data)
    np.testing.assert_allclose(data.qfrc_inverse, rne(q, qd, qdd), atol=1e-9, rtol=0)


def test_xml_comment_cites_the_sources():
    text = PANDA_XML_PATH.read_text()
    for source in ("Gaz", "RA-L", "FrankaEmikaPandaDynModel", "Denavit-Hartenberg", "Limits for Panda"):
        assert source in text


@pytest.fixture(scope="module")
def workspace():
    return PandaRobot().workspace


def test_configurations_within_the_limits_are_inside_the_reachable_set(workspace):
    for p in kin.ee_pose(random_q(30, seed=7))[0]:
        assert workspace.distance(p) == 0.0 and workspace.contains(p)


def test_distance_outside_is_to_a_reachable_point_and_no_sample_is_nearer(workspace):
    rng = np.random.default_rng(8)
    for x in rng.uniform(-1.1, 1.1, (15, 3)) + [0, 0, 0.333]:
        d = workspace.distance(x)
        nearest = np.min(np.linalg.norm(workspace.points - x, axis=1))
        assert d <= nearest + 1e-12
        if d > 0.0:
            p = workspace.project(x)
            assert workspace.distance(p) == 0.0
            assert np.linalg.norm(p - x) == pytest.approx(d)


def test_points_beyond_the_stretched_arm_are_out_of_reach(workspace):
    """No configuration puts the flange farther from the shoulder than the links' lengths."""
    reach = np.hypot(0.316, 0.0825) + np.hypot(0.384, 0.0825) + np.hypot(0.088, 0.107)
    x = np.array([0.0, 0.0, 0.333]) + (reach + 0.1) * np.array([0.6, 0.0, 0.8])
    assert workspace.distance(x) >= 0.1


def test_site_kinematics_equals_the_analytic_kinematics():
    from drrac_gym.robots.panda.model import SiteKinematics

    site = SiteKinematics(0.05)
    for q in random_q(20, seed=9):
        p, r = site.pose(q)
        np.testing.assert_allclose(p, kin.ee_pose(q, 0.05)[0], atol=1e-12)
        np.testing.assert_allclose(r, kin.ee_pose(q, 0.05)[1], atol=1e-12)
        np.testing.assert_allclose(site.jacobian(q), kin.jacobian(q, 0.05), atol=1e-12)
