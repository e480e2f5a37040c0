"""The compiled step (``_tick.c`` with ``_law.h``), if it was built, and why not if it was not.

``RUN`` is the extension's ``run``: a whole env step's control ticks of N arms, law included,
threaded, GIL released, with ``mj_step1``, ``mj_step2``, ``mj_mulM``, ``mj_jacSite``, ``mj_jacDot``
``mju_mat2Quat`` and ``mj_solveM`` bound to it from the libmujoco that the ``mujoco`` package loaded. It is None,
and :data:`REASON` says why, when

- ``DRRAC_GYM_PURE_PYTHON=1`` is set (the Python path on purpose: the NumPy reference law and
  Python physics, the same MuJoCo calls in the same order);
- the extension was not built (no C compiler at install time: the install says so loudly);
- it was compiled against other MuJoCo headers than the loaded library's (its structs would not
  match), or that library cannot be found;
- its tables (law, damping, orientation-form and torque-mode names, ``spec_t``'s layout) are not those of
  :mod:`drrac_gym.control.spec`.

Envs made without the compiled step warn once (:func:`warn_if_missing`), unless it was turned off
on purpose; ``drrac-gym list`` reports :func:`status`.
"""

from __future__ import annotations

import ctypes
import glob
import os
import warnings
from collections.abc import Callable

import mujoco

from .spec import layout_mismatch

__all__ = ["FUNCTIONS", "PURE_PYTHON_VARIABLE", "REASON", "RUN", "status", "warn_if_missing"]

#: The MuJoCo functions the kernel calls, in ``bind``'s order.
FUNCTIONS = ("mj_step1", "mj_step2", "mj_mulM", "mj_jacSite", "mj_jacDot", "mju_mat2Quat",
             "mj_solveM")
#: The environment variable that selects the Python path on purpose.
PURE_PYTHON_VARIABLE = "DRRAC_GYM_PURE_PYTHON"


def _load() -> tuple[Callable[..., None] | None, str | None]:
    if os.environ.get(PURE_PYTHON_VARIABLE, "") not in ("", "0"):
        return None, f"{PURE_PYTHON_VARIABLE}={os.environ[PURE_PYTHON_VARIABLE]} is set"
    try:
        from drrac_gym.control import _tick  # optional: the C extension may not be built
    except ImportError as err:
        return None, f"the C extension drrac_gym.control._tick was not built ({err})"
    if _tick.header_version() != mujoco.mj_version():
        return None, (f"the C extension was compiled against MuJoCo {_tick.header_version()}, "
                      f"but MuJoCo {mujoco.mj_version()} is loaded: reinstall drrac-gym")
    mismatch = layout_mismatch(_tick.tables())
    if mismatch:
        return None, f"the C extension does not match this Python code ({mismatch}): reinstall"
    folder = os.path.dirname(mujoco.__file__)
    paths = [p for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")
             for p in sorted(glob.glob(os.path.join(folder, pattern)))]
    if not paths:
        return None, f"no MuJoCo library found next to {mujoco.__file__}"
    # The file the mujoco package's own extension is linked to, already loaded: dlopen gives
    # back that same library, so these are the functions (and globals) the bindings use.
    lib = ctypes.CDLL(paths[0])
    if lib.mj_version() != mujoco.mj_version():
        return None, f"{paths[0]} is another MuJoCo version than the mujoco package's"
    _tick.bind(*[ctypes.cast(getattr(lib, name), ctypes.c_void_p).value for name in FUNCTIONS])
    return _tick.run, None


RUN, REASON = _load()
_warned = False


def status() -> str:
    """One line: which path runs an env step's ticks, and why."""
    if RUN is not None:
        return "compiled (the C kernel: law, physics and measurement in one call per step)"
    return f"Python (the NumPy reference law and Python physics): {REASON}"


def warn_if_missing() -> None:
    """Warn once per process that the envs run the Python path, unless that was chosen with
    :data:`PURE_PYTHON_VARIABLE`."""
    global _warned
    if RUN is None and not _warned and not REASON.startswith(PURE_PYTHON_VARIABLE):
        _warned = True
        warnings.warn(f"drrac-gym runs without its compiled step, 3-8 times slower: {REASON}",
                      RuntimeWarning, stacklevel=3)
