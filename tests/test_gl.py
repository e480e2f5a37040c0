"""The headless OpenGL default (``import drrac_gym``, the drrac-gym command, the video script),
and no crash paths without a display: an exception saying what to do, never a dead process."""

import os
import subprocess
import sys

import gymnasium as gym
import pytest

from drrac_gym.envs import ENV_SPECS
from drrac_gym.errors import RenderingUnavailableError
from drrac_gym.gl import headless_gl_default


def test_headless_linux_gets_an_installed_offscreen_backend(monkeypatch, require_gl):
    require_gl(None)
    monkeypatch.setattr("sys.platform", "linux")
    environ = {}
    chosen = headless_gl_default(environ)
    assert chosen in ("egl", "osmesa")  # `make test` installs libosmesa6
    assert environ == {"MUJOCO_GL": chosen}


@pytest.mark.parametrize("environ", [{"MUJOCO_GL": "glfw"}, {"DISPLAY": ":0"},
                                     {"WAYLAND_DISPLAY": "wayland-0"}])
def test_a_chosen_backend_or_a_display_is_left_alone(monkeypatch, environ):
    monkeypatch.setattr("sys.platform", "linux")
    before = dict(environ)
    assert headless_gl_default(environ) is None
    assert environ == before


# ----------------------------------------------------------------------------- no crash paths
CHECK_ENVS = """
import warnings
warnings.simplefilter("ignore")
import gymnasium as gym
import drrac_gym
from gymnasium.utils.env_checker import check_env
for env_id in drrac_gym.ENV_SPECS:
    try:
        check_env(gym.make(env_id).unwrapped)
        print(env_id, "passed")
    except Exception as err:
        print(env_id, "raised", type(err).__name__, err)
print("the process goes on")
"""


def headless(**extra):
    """This process's environment without a display or a GL choice, plus ``extra``."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")}
    return {**env, **extra}


def run_python(code, env, tmp_path):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          cwd=tmp_path, timeout=600, check=False)


@pytest.mark.parametrize("gl", [None, "egl", "osmesa"])
def test_check_env_on_every_env_returns_or_raises_without_a_display(tmp_path, require_gl, gl):
    """Gymnasium's check_env tries every render mode, "human" too: with no display that raises
    RenderingUnavailableError (MuJoCo's viewer would end the process); rgb_array passes."""
    require_gl(gl)
    proc = run_python(CHECK_ENVS, headless(**({} if gl is None else {"MUJOCO_GL": gl})), tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[-1] == "the process goes on"
    assert len(lines) == len(ENV_SPECS) + 1
    for line in lines[:-1]:
        assert line.endswith("passed") or "raised RenderingUnavailableError render_mode='human'" in line
    assert "could not initialize GLFW" not in proc.stderr


def test_import_drrac_gym_picks_a_headless_backend_and_renders(tmp_path, require_gl):
    require_gl(None)
    code = ("import drrac_gym, mujoco, gymnasium as gym\n"
            "env = gym.make('drrac_gym/TwoLink-v0', render_mode='rgb_array', width=64, height=48)\n"
            "env.reset(seed=0)\nprint(env.render().shape, mujoco.GLContext.__module__)\nenv.close()")
    proc = run_python(code, headless(), tmp_path)
    assert proc.returncode == 0, proc.stderr
    shape, module = proc.stdout.split(") ")
    assert shape == "(48, 64, 3" and module.strip() in ("mujoco.egl", "mujoco.osmesa")


def test_mujoco_imported_first_gives_an_exception_saying_what_to_set(tmp_path):
    code = ("import mujoco, drrac_gym, gymnasium as gym\n"
            "env = gym.make('drrac_gym/TwoLink-v0', render_mode='rgb_array')\nenv.reset(seed=0)\n"
            "try:\n    env.render()\nexcept drrac_gym.errors.RenderingUnavailableError as err:\n"
            "    print(err)\nprint('the process goes on')")
    proc = run_python(code, headless(), tmp_path)
    assert proc.returncode == 0, proc.stderr
    message, last = proc.stdout.splitlines()
    assert last == "the process goes on"
    assert "MUJOCO_GL=egl or osmesa" in message and "import drrac_gym before mujoco" in message


def test_human_mode_without_a_display_raises_at_construction(monkeypatch):
    monkeypatch.setattr("drrac_gym.gl._glfw_problem", lambda: "X11: no display")
    with pytest.raises(RenderingUnavailableError, match="no display.*render_mode='rgb_array'"):
        gym.make("drrac_gym/TwoLink-v0", render_mode="human")
