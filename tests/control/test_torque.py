"""The torque modes (drrac_gym.control.torque, _torque.h): the qp's KKT conditions on random boxes
and Jacobians (singular ones too), equality with the unconstrained law where no limit binds,
s = 1 where nothing saturates, and |τ| within the limits at every tick of every mode."""

import gymnasium as gym
import numpy as np
import pytest

import drrac_gym  # noqa: F401
from drrac_gym.control.torque import TORQUE_MODES, box_qp, qp_problem, scale_factor

V1_ENVS = ["drrac_gym/TwoLink-v1", "drrac_gym/Puma560Position-v1", "drrac_gym/Puma560Pose-v1",
           "drrac_gym/PandaPosition-v1"]


def _problem(rng, n, singular):
    """H, g of the torque-space DRRAC cost on a random arm: M SPD, J with a chosen σ_min."""
    Q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    M = Q @ np.diag(rng.uniform(0.2, 3.0, n)) @ Q.T
    U, _, Vt = np.linalg.svd(rng.standard_normal((n, n)))
    sigma = np.linspace(1.0, 0.0 if singular else 0.3, n)
    J = U @ np.diag(sigma) @ Vt
    rho = 0.02
    A = np.vstack([J, rho * np.eye(n)])
    b = np.r_[rng.standard_normal(n) * 50.0, -rho * rng.standard_normal(n) * 100.0]
    return qp_problem(np.linalg.inv(M), rng.standard_normal(n) * 5.0, A, b)


@pytest.mark.parametrize("singular", [False, True], ids=["regular", "singular"])
@pytest.mark.parametrize("seed", range(20))
def test_box_qp_meets_the_kkt_conditions(seed, singular):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 8))
    H, g = _problem(rng, n, singular)
    limit = rng.uniform(0.5, 20.0, n)
    warm = rng.integers(-1, 2, n).astype(np.int8)
    out = box_qp(H, g, -limit, limit, warm, 100)
    assert out.converged
    x, grad = out.x, H @ out.x - g
    assert np.all(np.abs(x) <= limit * (1 + 1e-12))
    scale = 1e-9 * (1.0 + np.abs(g).max())
    free = out.active == 0
    np.testing.assert_allclose(grad[free], 0.0, atol=scale)  # stationary where free
    assert np.all(grad[out.active < 0] >= -scale)             # multipliers >= 0 at the bounds
    assert np.all(grad[out.active > 0] <= scale)
    np.testing.assert_array_equal(x[out.active < 0], -limit[out.active < 0])
    np.testing.assert_array_equal(x[out.active > 0], limit[out.active > 0])
    # the optimum: no feasible random point does better
    f = lambda y: 0.5 * y @ H @ y - g @ y
    trials = rng.uniform(-limit, limit, (200, n))
    assert f(x) <= min(f(y) for y in trials) + scale


def test_box_qp_inside_the_box_is_the_unconstrained_optimum():
    rng = np.random.default_rng(1)
    H, g = _problem(rng, 4, False)
    x = np.linalg.solve(H, g)
    out = box_qp(H, g, -np.abs(x) - 1.0, np.abs(x) + 1.0, np.zeros(4, dtype=np.int8), 10)
    assert out.converged and not out.active.any()
    np.testing.assert_allclose(out.x, x, rtol=1e-12)


def test_scale_factor_keeps_the_direction_and_fits_the_box():
    a, h, limit = np.array([30.0, -5.0]), np.array([2.0, 1.0]), np.array([10.0, 8.0])
    s, infeasible = scale_factor(a, h, limit)
    assert not infeasible and s == pytest.approx(8.0 / 30.0)
    assert np.all(np.abs(h + s * a) <= limit * (1 + 1e-15))
    assert scale_factor(a / 100.0, h, limit) == (1.0, False)    # nothing saturates: s = 1
    assert scale_factor(a, np.array([12.0, 0.0]), limit)[1]      # h alone beyond a limit


def _limits(env):
    return env.tick_loop.torque_limits


@pytest.mark.parametrize("mode", TORQUE_MODES)
@pytest.mark.parametrize("env_id", V1_ENVS)
def test_applied_torque_is_within_the_limits_at_every_tick(env_id, mode):
    env = gym.make(env_id, torque_mode=mode, max_speed=None).unwrapped
    rng = np.random.default_rng(2)
    env.reset(seed=3)
    saturated = 0
    for k in range(30):
        out = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
        ticks = out[4]["ticks"]
        valid = ticks["valid"]
        assert np.all(np.abs(ticks["torque"][valid]) <= _limits(env) * (1 + 1e-12))
        saturated += int(ticks["saturated"][valid].sum())
        if mode == "scale":
            assert np.all((ticks["torque_scale"][valid] >= 0) & (ticks["torque_scale"][valid] <= 1))
        if mode == "qp":
            assert np.all(ticks["active_joints"][valid] <= env.n_joints)
        if out[2] or out[3]:
            env.reset(seed=k)
    assert saturated > 0  # full-box targets without a speed limit exceed these motors
    env.close()


@pytest.mark.parametrize("env_id", V1_ENVS[:2])
def test_every_mode_is_the_computed_torque_where_no_limit_binds(env_id):
    """Slow targets near the start: nothing saturates, so scale and qp give clip's bits, s = 1
    and an empty active set."""
    runs = {}
    for mode in TORQUE_MODES:
        env = gym.make(env_id, torque_mode=mode, max_speed=0.05).unwrapped
        env.reset(seed=4)
        start = env.target.copy()
        action = env.action_from_target(start + 0.01 * np.sign(start))
        runs[mode] = [env.step(action)[4]["ticks"] for _ in range(5)]
        env.close()
    for ticks in runs["clip"]:
        assert not ticks["saturated"].any()
    for a, b, c in zip(runs["clip"], runs["scale"], runs["qp"]):
        np.testing.assert_array_equal(a["torque"], b["torque"])
        np.testing.assert_array_equal(a["torque"], c["torque"])
        np.testing.assert_array_equal(b["torque_scale"], 1.0)
        np.testing.assert_array_equal(c["active_joints"], 0)


def test_without_limits_the_modes_are_the_same_v0_rollout():
    outs = []
    for mode in TORQUE_MODES:
        env = gym.make("drrac_gym/TwoLink-v0", torque_mode=mode).unwrapped
        env.reset(seed=0)
        outs.append([env.step(a)[0] for a in np.random.default_rng(0).uniform(-1, 1, (10, 2))])
    for other in outs[1:]:
        np.testing.assert_array_equal(np.array(outs[0]), np.array(other))


def test_a_bad_torque_mode_names_the_parameter():
    with pytest.raises(ValueError, match="torque_mode"):
        gym.make("drrac_gym/TwoLink-v1", torque_mode="clamp")
