"""The compiled physics loop's module: selection and argument checks (its results against the
Python loop are in test_arm_env.py)."""

import os
import subprocess
import sys

import numpy as np
import pytest

from drrac_gym.envs.kernel import SUBSTEPS

needs_kernel = pytest.mark.skipif(SUBSTEPS is None, reason="the C physics loop was not built")


def test_pure_python_switch_selects_the_python_loop():
    env = {**os.environ, "DRRAC_GYM_PURE_PYTHON": "1"}
    code = "from drrac_gym.envs.kernel import SUBSTEPS; print(SUBSTEPS is None)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "True"


@needs_kernel
def test_bind_rejects_null_addresses():
    from drrac_gym.envs import _substeps

    with pytest.raises(ValueError, match="null function address"):
        _substeps.bind(0, 0, 0)


@needs_kernel
def test_substeps_rejects_buffers_of_the_wrong_size_or_type(make_env):
    env = make_env().unwrapped
    env.reset(seed=0)
    args = env.tick_loop._kernel_args
    with pytest.raises(ValueError, match="2 contiguous float64"):
        SUBSTEPS(*args, np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="2 contiguous float64"):
        SUBSTEPS(*args, np.zeros(2, dtype=np.float32), np.zeros(2))
    with pytest.raises(TypeError):
        SUBSTEPS(*args, np.zeros(2))
    time = env.data.time
    SUBSTEPS(*args, np.zeros(2), np.zeros(2))
    assert env.data.time == pytest.approx(time + env.control_period)
