"""The compiled step (``_tick.c`` with ``_law.h``: the law in C, a Jacobi SVD) against the law in
NumPy/LAPACK (``compiled=False``), on every env and controller: the law's two implementations.

The two compute the same equations in a different order (and a different SVD algorithm), so they
agree to round-off, not to the bit: per tick about 1e-15 relative, grown by the closed loop over a
step's 10–15 ticks and the 20 steps here. The tolerances (1e-9 on joint angles, 1e-8 on σ and
rewards) leave that growth three orders of magnitude and would catch any wrong term.
"""

import gymnasium as gym
import numpy as np
import pytest

import drrac_gym  # noqa: F401
from drrac_gym.control.kernel import RUN
from drrac_gym.control.spec import CSpec
from drrac_gym.control.tick_loop import TickLoop
from drrac_gym.envs.arm_env import CONTROLLERS

pytestmark = pytest.mark.skipif(RUN is None, reason="the compiled step was not built")

ENV_IDS = ["drrac_gym/TwoLink-v0", "drrac_gym/TwoLink-v1", "drrac_gym/Puma560Position-v1",
           "drrac_gym/Puma560Pose-v0", "drrac_gym/Puma560Pose-v1", "drrac_gym/MJCFArm-v0"]


def _pair(env_id, **kwargs):
    compiled, numpy_law = (gym.make(env_id, **kwargs).unwrapped for _ in range(2))
    numpy_law.tick_loop = TickLoop(numpy_law.controller, numpy_law.ticks_per_step,
                                   compiled=False)
    assert compiled.tick_loop.compiled and not numpy_law.tick_loop.compiled
    return compiled, numpy_law


def _compare(compiled, numpy_law, actions, options=None):
    for env in (compiled, numpy_law):
        env.reset(seed=9, options=options)
    for action in actions:
        c, p = compiled.step(action), numpy_law.step(action)
        np.testing.assert_allclose(c[0], p[0], rtol=0, atol=1e-6)  # float32 observations
        assert c[1] == pytest.approx(p[1], abs=1e-8)
        assert c[2:4] == p[2:4]
        tc, tp = c[4]["ticks"], p[4]["ticks"]
        np.testing.assert_array_equal(tc["valid"], tp["valid"])
        np.testing.assert_allclose(tc["qpos"], tp["qpos"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(tc["sigma"], tp["sigma"], rtol=0, atol=1e-8)
        np.testing.assert_allclose(tc["rho"], tp["rho"], rtol=0, atol=1e-10)
        np.testing.assert_allclose(tc["degenerate_speed"], tp["degenerate_speed"], rtol=0,
                                   atol=1e-7)
        np.testing.assert_allclose(np.abs(tc["v_min"]), np.abs(tp["v_min"]), rtol=0, atol=1e-6)
        if c[2] or c[3]:
            break


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_compiled_step_agrees_with_the_numpy_law(env_id, controller):
    compiled, numpy_law = _pair(env_id, controller=controller)
    actions = np.random.default_rng(3).uniform(-1.0, 1.0, (20, *compiled.action_space.shape))
    _compare(compiled, numpy_law, actions)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_compiled_step_agrees_at_an_exact_singularity(controller):
    """The stretched two-link arm (σ_min = 0 exactly) commanded inwards: the ρ → 0⁺ limit
    of RAC and the damped laws with a rank-deficient J, the arm then folding in."""
    compiled, numpy_law = _pair("drrac_gym/TwoLink-v0", controller=controller)
    action = compiled.action_from_target([1.2, 0.0])
    _compare(compiled, numpy_law, [action] * 3, options={"q0": [0.0, 0.0], "goal": [1.2, 0.0]})


@pytest.mark.parametrize("kwargs", [{"max_speed": 0.2}, {"damping": 0.01},
                                    {"torque_hold": "control"}])
def test_compiled_step_agrees_with_speed_limit_constant_damping_and_held_torque(kwargs):
    compiled, numpy_law = _pair("drrac_gym/Puma560Pose-v0", **kwargs)
    actions = np.random.default_rng(5).uniform(-1.0, 1.0, (10, *compiled.action_space.shape))
    _compare(compiled, numpy_law, actions)


def test_a_damping_schedule_of_its_own_runs_the_numpy_law():
    env = gym.make("drrac_gym/TwoLink-v0", damping=lambda sigma: 0.01 * (sigma < 0.05)).unwrapped
    assert not env.tick_loop.compiled
    env.reset(seed=0)
    assert np.all(np.isfinite(env.step(env.action_space.sample())[0]))


def _run_arguments(env, spec):
    ctl = env.controller
    T, n = env.ticks_per_step, env.n_joints
    records = [np.zeros(T), np.zeros((T, len(env.target))), np.zeros((T, env.model.nq)),
               np.zeros((T, n)), np.zeros((T, ctl.task_space.dim)),
               np.zeros((T, ctl.driven.size, ctl.driven.size)), np.zeros((T, n)), np.zeros(T),
               np.zeros((T, n)), np.zeros((T, n), dtype=bool), np.zeros(T, dtype=bool),
               np.ones(T), np.zeros(T, dtype=np.int32), np.zeros(T, dtype=bool),
               np.zeros(1, dtype=bool)]
    return [spec, *ctl.addresses, np.ones(1, dtype=bool), env.target[None], ctl.q_hold, ctl.jj,
            ctl.xpos, ctl.xquat, ctl.time, ctl.qpos, ctl.qvel, ctl.limit, ctl.unstable, ctl.sigma,
            ctl.active_set, *records, 1]


@pytest.mark.parametrize("field, value", [("law", 7), ("damping", -1), ("m", 0), ("nv", 5),
                                          ("ticks", 0), ("driven", 9)])
def test_run_rejects_a_spec_that_does_not_fit(field, value):
    env = gym.make("drrac_gym/TwoLink-v0").unwrapped
    env.reset(seed=0)
    spec = CSpec.from_buffer_copy(env.controller.compiled_spec(env.ticks_per_step, 1e3))
    if field == "driven":
        spec.driven[0] = value
    else:
        setattr(spec, field, value)
    with pytest.raises(ValueError, match="spec does not fit"):
        RUN(*_run_arguments(env, bytes(spec)))


def test_run_rejects_a_spec_of_another_size_and_wrong_buffers():
    env = gym.make("drrac_gym/TwoLink-v0").unwrapped
    env.reset(seed=0)
    spec = env.controller.compiled_spec(env.ticks_per_step, 1e3)
    args = _run_arguments(env, spec)
    with pytest.raises(ValueError, match="bad spec size"):
        RUN(*_run_arguments(env, spec[:-8]))
    with pytest.raises(TypeError, match="32 arguments"):
        RUN(*args[:-1])
    bad = list(args)
    bad[4] = env.target[None].astype(np.float32)
    with pytest.raises(ValueError, match="targets must hold 2 contiguous items of 8 bytes"):
        RUN(*bad)
    time = env.data.time
    RUN(*args)
    assert env.data.time == pytest.approx(time + env.dt)
    np.testing.assert_allclose(env.controller.sigma[0], np.linalg.svd(
        env.controller.task_jacobian(slice(None))[0], compute_uv=False), rtol=1e-13)
    assert env.tick_loop.compiled
