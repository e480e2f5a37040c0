"""The compiled tick kernel's module: selection and argument checks (its results against the
Python loop are in tests/envs/test_tick_loop.py and tests/vector/)."""

import os
import subprocess
import sys

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import drrac_gym  # noqa: F401  (registers the envs)
from drrac_gym.control.kernel import TICK

needs_kernel = pytest.mark.skipif(TICK is None, reason="the C tick kernel was not built")


def test_pure_python_switch_selects_the_python_loop():
    env = {**os.environ, "DRRAC_GYM_PURE_PYTHON": "1"}
    code = "from drrac_gym.control.kernel import TICK; print(TICK is None)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "True"


@needs_kernel
def test_kernel_was_compiled_against_the_loaded_mujoco():
    from drrac_gym.control import _tick

    assert _tick.header_version() == mujoco.mj_version()


@needs_kernel
def test_bind_rejects_null_addresses():
    from drrac_gym.control import _tick

    with pytest.raises(ValueError, match="null function address"):
        _tick.bind(0, 0, 0, 0, 0, 0)


def _arguments(ctl, qdd):
    return [*ctl._addresses, np.ones(ctl.n_arms, dtype=np.uint8), qdd, ctl._torque, ctl.jj,
            ctl.xpos, ctl.xquat, ctl.time, ctl.qpos, ctl.qvel, ctl.limit, ctl.unstable,
            ctl.substeps, True, ctl._site, ctl._site_body, ctl._rotation, 1]


@needs_kernel
def test_tick_rejects_buffers_of_the_wrong_size_or_type():
    env = gym.make("drrac_gym/TwoLink-v0").unwrapped
    env.reset(seed=0)
    ctl = env.controller
    args = _arguments(ctl, np.zeros((1, 2)))
    with pytest.raises(ValueError, match="qdd must hold 2 contiguous items"):
        TICK(*_arguments(ctl, np.zeros((1, 3))))
    with pytest.raises(ValueError, match="qdd must hold 2 contiguous items"):
        TICK(*_arguments(ctl, np.zeros((1, 2), dtype=np.float32)))
    with pytest.raises(TypeError, match="19 arguments"):
        TICK(*args[:-1])
    bad_threads = list(args)
    bad_threads[-1] = 0
    with pytest.raises(ValueError, match="threads"):
        TICK(*bad_threads)
    time = env.data.time
    TICK(*args)
    assert env.data.time == pytest.approx(time + env.control_period)
    assert ctl.time[0] == env.data.time
