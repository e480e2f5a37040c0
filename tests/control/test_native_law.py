"""The compiled step (``_tick.c`` with ``_law.h``: the law in C, a Jacobi SVD) against the law in
NumPy/LAPACK (``native_law=False``), on every env and controller.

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
from drrac_gym.envs.arm_env import CONTROLLERS
from drrac_gym.envs.tick_loop import TickLoop

pytestmark = pytest.mark.skipif(RUN is None, reason="the compiled step was not built")

ENV_IDS = ["drrac_gym/TwoLink-v0", "drrac_gym/TwoLink-v1", "drrac_gym/Puma560Position-v1",
           "drrac_gym/Puma560Pose-v0", "drrac_gym/Puma560Pose-v1", "drrac_gym/MJCFArm-v0"]


def _pair(env_id, **kwargs):
    compiled, numpy_law = (gym.make(env_id, **kwargs).unwrapped for _ in range(2))
    numpy_law.tick_loop = TickLoop(numpy_law.controller, numpy_law.ticks_per_step,
                                   native_law=False)
    assert compiled.tick_loop.compiled_law and not numpy_law.tick_loop.compiled_law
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
    assert not env.tick_loop.compiled_law
    env.reset(seed=0)
    assert np.all(np.isfinite(env.step(env.action_space.sample())[0]))


def test_run_rejects_settings_of_the_wrong_size():
    env = gym.make("drrac_gym/TwoLink-v0").unwrapped
    run, icfg, dcfg = env.controller.native_settings(env.ticks_per_step, 1e3)
    loop, ctl = env.tick_loop, env.controller
    with pytest.raises(ValueError, match="settings of the wrong size"):
        run(icfg[:-1], dcfg, *ctl._addresses, np.ones(1, dtype=bool), env.target[None], ctl.q_hold,
            ctl.jj, ctl.xpos, ctl.xquat, ctl.time, ctl.qpos, ctl.qvel, ctl.limit, ctl.unstable,
            *np.zeros((12, 1)), 1)
    with pytest.raises(TypeError, match="28 arguments"):
        run(icfg, dcfg)
    assert loop.compiled_law
