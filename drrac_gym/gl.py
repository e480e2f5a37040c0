"""MuJoCo's OpenGL backend on a machine without a display, and the checks that turn a missing
display into a Python exception instead of a dead process.

MuJoCo reads ``MUJOCO_GL`` once, when it is first imported, so :func:`headless_gl_default` must
run before anything imports MuJoCo: ``import drrac_gym`` calls it first thing (so do the
``drrac-gym`` command and ``python -m drrac_gym.video``). Import ``drrac_gym`` before ``mujoco``,
or set ``MUJOCO_GL`` in the shell, for headless frames.

MuJoCo's interactive viewer (``render_mode="human"``) opens a GLFW window; with no usable display
its C code prints ``ERROR: could not initialize GLFW`` and ends the process. :func:`require_display`
asks GLFW first, from Python, and raises :class:`~drrac_gym.errors.RenderingUnavailableError`
saying what to do.
"""

from __future__ import annotations

import ctypes.util
import os
import re
import sys
import warnings
from collections.abc import MutableMapping

from drrac_gym.errors import RenderingUnavailableError

__all__ = ["HEADLESS_BACKENDS", "headless_gl_default", "require_display",
           "require_offscreen_backend"]

#: Headless backends in order of preference, with the library each needs.
HEADLESS_BACKENDS = (("egl", "EGL"), ("osmesa", "OSMesa"))

#: What to do without a display, in every message about it.
HEADLESS_ADVICE = (
    "on a machine without a display use render_mode='rgb_array' with MUJOCO_GL=egl or osmesa "
    "(Debian: apt-get install libegl1 libegl-mesa0, or libosmesa6); for a window, run where a "
    "display is (DISPLAY or WAYLAND_DISPLAY set; xvfb-run gives a virtual one)"
)


def headless_gl_default(environ: MutableMapping[str, str] = os.environ) -> str | None:
    """Pick MuJoCo's OpenGL backend for a Linux machine without a display, before MuJoCo is
    imported: ``MUJOCO_GL=egl`` if libEGL is installed, else ``osmesa`` if libOSMesa is. Leaves a
    set ``MUJOCO_GL``, a display, and other systems alone (MuJoCo's default, GLFW, needs a
    display). Returns the value set, or None."""
    if (environ.get("MUJOCO_GL") or not sys.platform.startswith("linux")
            or environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY")):
        return None
    for backend, library in HEADLESS_BACKENDS:
        if ctypes.util.find_library(library):
            environ["MUJOCO_GL"] = backend
            return backend
    return None


def _glfw_problem() -> str | None:
    """Why GLFW cannot initialise in this process (GLFW's own message), or None if it can.
    Leaves GLFW initialised when it can (MuJoCo's viewer initialises it again, a no-op)."""
    try:
        import glfw  # optional: the GLFW backend's package, probed only for a window
    except (ImportError, OSError) as err:  # not installed, or its library failing to load
        return f"the glfw package is unavailable ({err})"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            ok = glfw.init()
        except glfw.GLFWError as err:  # with glfw.ERROR_REPORTING = "raise"
            return str(err)
    if ok:
        return None
    if not caught:
        return "glfw.init() failed"
    # pyGLFW's warning reads "(65550) b'X11: The DISPLAY environment variable is missing'"
    return re.sub(r"^\(\d+\) b?(['\"])(.*)\1$", r"\2", str(caught[-1].message))


def require_display() -> None:
    """Raise :class:`~drrac_gym.errors.RenderingUnavailableError` if MuJoCo's viewer cannot open a
    window here (``render_mode="human"``), instead of letting MuJoCo end the process."""
    problem = _glfw_problem()
    if problem is not None:
        raise RenderingUnavailableError(
            f"render_mode='human' opens MuJoCo's viewer, a GLFW window, and GLFW cannot start here: "
            f"{problem}; {HEADLESS_ADVICE}"
        )


def require_offscreen_backend() -> None:
    """Raise :class:`~drrac_gym.errors.RenderingUnavailableError` if MuJoCo's offscreen renderer
    uses GLFW (``MUJOCO_GL`` unset or ``glfw`` when MuJoCo was imported) and GLFW has no display:
    the case of ``mujoco`` imported before ``drrac_gym`` on a headless machine."""
    import mujoco  # deferred: importing it here first would fix MUJOCO_GL before the default

    context = getattr(mujoco, "GLContext", None)
    if context is None or not getattr(context, "__module__", "").startswith("mujoco.glfw"):
        return
    problem = _glfw_problem()
    if problem is not None:
        raise RenderingUnavailableError(
            "MuJoCo renders through GLFW in this process (MuJoCo reads MUJOCO_GL when it is first "
            f"imported, and it was unset or glfw then), and GLFW cannot start here: {problem}; "
            "set MUJOCO_GL=egl or osmesa in the environment before anything imports mujoco, or "
            "import drrac_gym before mujoco: it then picks one by itself (Debian: apt-get install "
            "libegl1 libegl-mesa0, or libosmesa6)"
        )
