"""The compiled tick kernel (``_tick.c``), if it was built.

``TICK`` is the extension's ``tick`` function (one control tick's physics and measurement for N
arms, threaded, GIL released) and ``RUN`` its ``run`` (a whole env step's control ticks of N
arms, the law included: ``_law.h``), with MuJoCo's ``mj_step1``, ``mj_step2``, ``mj_mulM``,
``mj_jacSite``, ``mj_jacDot`` and ``mju_mat2Quat`` bound to it, taken from the libmujoco that the ``mujoco`` package
loaded. They are None when the extension was not built (no C compiler at install time), when it was
compiled against other MuJoCo headers than the loaded library's version (its structs would not
match), or when that library cannot be found; the envs then run the same loop in Python.
``DRRAC_GYM_PURE_PYTHON=1`` in the environment also selects the Python loop.
"""

from __future__ import annotations

import ctypes
import glob
import os
from collections.abc import Callable

import mujoco

__all__ = ["FUNCTIONS", "RUN", "TICK"]

#: The MuJoCo functions the kernel calls, in ``bind``'s order.
FUNCTIONS = ("mj_step1", "mj_step2", "mj_mulM", "mj_jacSite", "mj_jacDot", "mju_mat2Quat")


def _load() -> tuple[Callable[..., None], Callable[..., None]] | tuple[None, None]:
    if os.environ.get("DRRAC_GYM_PURE_PYTHON", "") not in ("", "0"):
        return None, None
    try:
        from drrac_gym.control import _tick
    except ImportError:
        return None, None
    if _tick.header_version() != mujoco.mj_version():
        return None, None
    folder = os.path.dirname(mujoco.__file__)
    paths = [p for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")
             for p in sorted(glob.glob(os.path.join(folder, pattern)))]
    if not paths:
        return None, None
    # The file the mujoco package's own extension is linked to, already loaded: dlopen gives
    # back that same library, so these are the functions (and globals) the bindings use.
    lib = ctypes.CDLL(paths[0])
    if lib.mj_version() != mujoco.mj_version():
        return None, None
    _tick.bind(*[ctypes.cast(getattr(lib, name), ctypes.c_void_p).value for name in FUNCTIONS])
    return _tick.tick, _tick.run


TICK, RUN = _load()
