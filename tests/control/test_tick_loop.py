"""The control tick of every env (its ArmController and TickLoop) against a plain
reimplementation of the same equations.

The tick's fast paths (one stacked Jacobian buffer for ẋ and J̇q̇, bound views of MjData, the
per-tick records stacked once per step, the computed torque written straight into ``ctrl``, the
compiled physics kernel) must agree with the straightforward code to 1e-10, on random states
including singular ones.
"""

import copy

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import drrac_gym
from drrac_gym.control import (
    ArmController,
    darac_acceleration,
    drrac_acceleration,
    rac_acceleration,
    task_acceleration,
    wampler_leifer_acceleration,
)
from drrac_gym.control.kernel import REASON, RUN
from drrac_gym.envs.arm_env import CONTROLLERS
from drrac_gym.robots.two_link import TwoLinkRobot

ENV_IDS = list(drrac_gym.ENV_SPECS)


def random_states(env, rng, count=8):
    """Joint angles and velocities: random, and exactly singular (two-link: q2 = 0 or π; the
    MJCF env's 3-link arm: stretched, q2 = q3 = 0; PUMA: the stretched elbow
    q3 = atan2(a3, d4) − π/2, or the wrist q5 = 0)."""
    n = env.n_joints
    states = []
    for i in range(count):
        q = rng.uniform(-np.pi, np.pi, n)
        if n == 2:
            q[1] = (0.0, np.pi, q[1])[i % 3]
        elif n == 3:
            q[1:] = (0.0, 0.0) if i % 2 else q[1:]
        elif i % 3 == 0:
            q[4] = 0.0
        elif i % 3 == 1:
            q[2] = np.arctan2(0.0203, 0.4318) - np.pi / 2
        states.append((q, rng.standard_normal(n)))
    return states


def set_state(env, q, qd):
    env.data.qpos[:] = q
    env.data.qvel[:] = qd
    env.controller.hold(q + 0.1)
    mujoco.mj_forward(env.model, env.data)


def plain_command(env, target):
    """x, the law's result and q̈* (n,), computed without the env's buffers."""
    m, d, n, p = env.model, env.data, env.n_joints, env.position_dim
    ctl = env.controller
    site = m.site(ctl.site).id
    jacp, jacr, jdp, jdr = (np.zeros((3, n)) for _ in range(4))
    mujoco.mj_jacSite(m, d, jacp, jacr, site)
    mujoco.mj_jacDot(m, d, jdp, jdr, d.site_xpos[site].copy(), m.site_bodyid[site])
    pose = ctl.task_space.dim > p
    jac = np.vstack([jacp, jacr]) if pose else jacp[:p]
    jdot = np.vstack([jdp, jdr]) if pose else jdp[:p]
    ee = d.site_xpos[site][:p] - np.asarray(env.robot.base_position)[:p]
    if pose:
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, d.site_xmat[site].copy())
        x = np.r_[ee, -quat if quat[0] < 0.0 else quat]
    else:
        x = ee
    a = task_acceleration(ctl.task_space.error(x, target), jac @ d.qvel, jdot @ d.qvel, ctl.kp,
                          ctl.kd, max_speed=ctl.max_speed, speed_rows=slice(0, p))
    driven = list(ctl.driven)
    J, qd = jac[:, driven], d.qvel[driven].copy()
    law = ctl.law_name
    if law == "rac":
        result = rac_acceleration(J, a)
    elif law == "darac":
        result = darac_acceleration(J, a, ctl.damping)
    elif law == "drrac":
        result = drrac_acceleration(J, a, qd, ctl.damping, ctl.control_period)
    else:
        result = wampler_leifer_acceleration(J, a, qd, ctl.damping, float(np.mean(ctl.kd)))
    qdd = np.zeros(n)
    qdd[driven] = result.qdd
    held = [j for j in range(n) if j not in driven]
    qdd[held] = ctl.hold_kp * (ctl.q_hold[0, held] - d.qpos[held]) - ctl.hold_kd * d.qvel[held]
    return x, result, qdd


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_command_agrees_with_the_plain_computation(env_id, controller):
    env = gym.make(env_id, controller=controller, max_speed=0.5).unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(3)
    for q, qd in random_states(env, rng):
        set_state(env, q, qd)
        action = rng.uniform(-1.0, 1.0, env.action_space.shape)
        target = env.task.target_from_action(action, env.goal, env.target)
        x, result, qdd = env.controller.command(target)
        x0, result0, qdd0 = plain_command(env, target)
        np.testing.assert_allclose(x, x0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(result.sigma, result0.sigma, rtol=0, atol=1e-12)
        assert result.rho == pytest.approx(result0.rho, rel=1e-12, abs=1e-15)
        scale = 1.0 + np.abs(qdd0).max()
        np.testing.assert_allclose(qdd, qdd0, rtol=0, atol=1e-10 * scale)
    env.close()


@pytest.mark.parametrize("torque_hold", ["physics", "control"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_physics_agrees_with_the_plain_computed_torque_loop(env_id, torque_hold):
    env = gym.make(env_id, torque_hold=torque_hold).unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(5)
    m = env.model
    for q, qd in random_states(env, rng, count=4):
        set_state(env, q, qd)
        qdd = rng.standard_normal(env.n_joints) * 10.0
        d = copy.copy(env.data)
        first = None
        for s in range(env.substeps):
            if torque_hold == "physics" or s == 0:
                tau = np.zeros(env.n_joints)
                mujoco.mj_mulM(m, d, tau, qdd)
                d.ctrl[:] = tau + d.qfrc_bias
                first = d.ctrl.copy() if first is None else first
            mujoco.mj_step2(m, d)
            mujoco.mj_step1(m, d)
        torque = env.controller.integrate(qdd)
        np.testing.assert_allclose(torque, first, rtol=0, atol=1e-10 * np.abs(first).max())
        np.testing.assert_allclose(env.data.qpos, d.qpos, rtol=0, atol=1e-12)
        np.testing.assert_allclose(env.data.qvel, d.qvel, rtol=0, atol=1e-10)
        assert env.data.time == d.time
    env.close()


@pytest.mark.skipif(RUN is None, reason=f"no compiled step: {REASON}")
@pytest.mark.parametrize("torque_mode", ["clip", "scale"])
@pytest.mark.parametrize("torque_hold", ["physics", "control"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_compiled_physics_is_the_python_physics_bit_for_bit(env_id, torque_hold, torque_mode):
    """Each tick of a compiled step, replayed in Python from the same MjData with the q̈* the
    compiled law chose: the same torque and, at the next tick, the same state to the last bit
    (the same MuJoCo calls in the same order, and the same arithmetic for the scale). The qp's
    two implementations sum in other orders: tests/control/test_native_law.py compares them."""
    env = gym.make(env_id, torque_hold=torque_hold, torque_mode=torque_mode).unwrapped
    assert env.tick_loop.compiled
    env.reset(seed=6)
    rng = np.random.default_rng(4)
    replay = mujoco.MjData(env.model)
    python = ArmController(env.model, replay, env.controller.site, **env.controller.settings)
    for _ in range(10):
        start = copy.copy(env.data)
        ticks = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))[4]["ticks"]
        if not ticks["valid"].all():
            break
        mujoco.mj_copyData(replay, env.model, start)
        for k in range(env.ticks_per_step):
            np.testing.assert_array_equal(replay.qpos, ticks["qpos"][k])
            np.testing.assert_array_equal(replay.qvel, ticks["qvel"][k])
            torque = python.integrate(ticks["qacc"][k])
            limits = env.tick_loop.torque_limits
            applied = torque if limits is None else np.clip(torque, -limits, limits)
            np.testing.assert_array_equal(applied, ticks["torque"][k])
        np.testing.assert_array_equal(replay.qpos, env.data.qpos)
        np.testing.assert_array_equal(replay.qvel, env.data.qvel)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_tick_records_are_the_measured_state_and_the_law_output(env_id):
    env = gym.make(env_id, controller="drrac")
    env.reset(seed=2)
    base = env.unwrapped
    ticks = env.step(env.action_space.sample())[4]["ticks"]
    driven = list(base.controller.driven)
    qd = ticks["qvel"][:, driven]
    np.testing.assert_allclose(ticks["degenerate_speed"],
                               np.abs(np.sum(ticks["v_min"] * qd, axis=1)), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(ticks["sigma_min"], ticks["sigma"][:, -1])
    np.testing.assert_array_equal(ticks["degenerate_speed"], ticks["singular_speed"][:, -1])
    np.testing.assert_allclose(np.linalg.norm(ticks["v_min"], axis=1), 1.0, rtol=1e-12)
    # the state after the step is where the last tick's state leads
    assert base.data.time == pytest.approx(ticks["time"][-1] + base.control_period, rel=1e-12)
    env.close()


def test_a_model_whose_actuators_are_not_unit_joint_motors_is_rejected():
    model = TwoLinkRobot().load_model()
    model.actuator_gear[1, 0] = 2.0
    with pytest.raises(ValueError, match="gear-1 motor per joint"):
        ArmController(model, mujoco.MjData(model), "ee")
