"""The compiled physics loop of a control tick (``_substeps.c``), if it was built.

``SUBSTEPS`` is the extension's ``substeps`` function with MuJoCo's ``mj_step1``, ``mj_step2``
and ``mj_mulM`` bound to it, taken from the libmujoco that the ``mujoco`` package loaded; it is
None when the extension was not built (no C compiler at install time) or that library cannot be
found, and the envs then run the same loop in Python. ``DRRAC_GYM_PURE_PYTHON=1`` in the
environment also selects the Python loop.
"""

from __future__ import annotations

import ctypes
import glob
import os
from collections.abc import Callable

import mujoco

__all__ = ["SUBSTEPS"]


def _load() -> Callable[..., None] | None:
    if os.environ.get("DRRAC_GYM_PURE_PYTHON", "") not in ("", "0"):
        return None
    try:
        from drrac_gym.envs import _substeps
    except ImportError:
        return None
    folder = os.path.dirname(mujoco.__file__)
    paths = [p for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")
             for p in sorted(glob.glob(os.path.join(folder, pattern)))]
    if not paths:
        return None
    # The file the mujoco package's own extension is linked to, already loaded: dlopen gives
    # back that same library, so these are the functions (and globals) the bindings use.
    lib = ctypes.CDLL(paths[0])
    if lib.mj_version() != mujoco.mj_version():
        return None
    addresses = [ctypes.cast(getattr(lib, name), ctypes.c_void_p).value
                 for name in ("mj_step1", "mj_step2", "mj_mulM")]
    _substeps.bind(*addresses)
    return _substeps.substeps


SUBSTEPS = _load()
