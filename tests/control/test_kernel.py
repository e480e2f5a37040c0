"""The compiled step's module: selection, the reason when it is missing, and its tables checked
against the Python side (its results against the NumPy law: tests/control/test_native_law.py;
its physics against Python's: tests/control/test_tick_loop.py)."""

import os
import subprocess
import sys

import mujoco
import pytest

from drrac_gym.control import kernel
from drrac_gym.control.spec import CSpec, layout_mismatch

needs_kernel = pytest.mark.skipif(kernel.RUN is None, reason=f"no compiled step: {kernel.REASON}")


def _in_subprocess(code: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], env={**os.environ, **env},
                          capture_output=True, text=True, check=True)


def test_pure_python_switch_selects_the_python_path_and_says_so_without_warning():
    code = ("import warnings; warnings.simplefilter('error')\n"
            "import gymnasium as gym, drrac_gym\n"
            "from drrac_gym.control import kernel\n"
            "env = gym.make('drrac_gym/TwoLink-v0').unwrapped\n"
            "print(kernel.RUN is None, env.tick_loop.compiled); print(kernel.status())")
    out = _in_subprocess(code, DRRAC_GYM_PURE_PYTHON="1").stdout.splitlines()
    assert out == ["True False",
                   ("Python (the NumPy reference law and Python physics): "
                    "DRRAC_GYM_PURE_PYTHON=1 is set")]


def test_a_missing_kernel_is_reported_by_a_warning_when_an_env_is_made():
    code = ("import sys; sys.modules['drrac_gym.control._tick'] = None\n"
            "import warnings, gymnasium as gym, drrac_gym\n"
            "with warnings.catch_warnings(record=True) as caught:\n"
            "    warnings.simplefilter('always')\n"
            "    gym.make('drrac_gym/TwoLink-v0'); gym.make('drrac_gym/TwoLink-v0')\n"
            "print([str(w.message) for w in caught if w.category is RuntimeWarning])")
    out = _in_subprocess(code).stdout.strip()
    assert out.startswith("['drrac-gym runs without its compiled step, 3-8 times slower: the C "
                          "extension drrac_gym.control._tick was not built"), out
    assert out.count("drrac-gym runs without") == 1  # once per process


@needs_kernel
def test_kernel_was_compiled_against_the_loaded_mujoco():
    from drrac_gym.control import _tick

    assert _tick.header_version() == mujoco.mj_version()
    assert kernel.status().startswith("compiled")


@needs_kernel
def test_bind_rejects_null_addresses():
    from drrac_gym.control import _tick

    with pytest.raises(ValueError, match="null function address"):
        _tick.bind(0, 0, 0, 0, 0, 0, 0)


@needs_kernel
def test_the_kernel_s_tables_are_the_python_side_s():
    from drrac_gym.control import _tick

    tables = _tick.tables()
    assert layout_mismatch(tables) is None
    assert tables["spec_size"] == len(bytes(CSpec()))


@pytest.mark.parametrize("change, message", [
    (lambda t: t.update(laws=("rac", "drrac", "darac", "wampler_leifer")), "its laws are"),
    (lambda t: t.update(dampings=("lin_wu", "constant", "nakamura")), "its dampings are"),
    (lambda t: t.update(spec=(("law", 4, 4), *t["spec"][1:])), "laid out otherwise"),
    (lambda t: t.update(max_joints=8), "it takes 8 joints"),
])
def test_a_kernel_of_other_tables_is_refused(change, message):
    tables = {"laws": ("rac", "darac", "drrac", "wampler_leifer"),
              "torque_modes": ("clip", "scale", "qp"),
              "dampings": ("constant", "lin_wu", "nakamura"),
              "forms": ("theta", "tan_half", "sin", "sin_half"),
              "spec": tuple((name, getattr(CSpec, name).offset, getattr(CSpec, name).size)
                            for name, _ in CSpec._fields_),
              "spec_size": len(bytes(CSpec())), "max_joints": 16, "max_rows": 6}
    assert layout_mismatch(tables) is None
    change(tables)
    assert message in layout_mismatch(tables)
