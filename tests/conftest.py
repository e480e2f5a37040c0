"""The test tiers (docs/development.md, "Test tiers"), the headless GL backend, and the fixtures
that skip a test, with the reason, where what it needs is missing (a GL backend, SB3).

``lab`` marks the tests of the lab wing (evaluation, sweep, the paper's reproduction, cli,
video, agents, notebooks, the docs build, the benchmark scripts) and the tests that need a lab
extra (SB3 of ``train``): the folders and modules of :data:`LAB`, and any test marked
``@pytest.mark.lab``. ``pytest --library`` (``make test-fast``) runs the library tier: the
modules of :data:`LAB` are not even collected (they may import what only the lab installs), and
the other ``lab`` tests are deselected. ``pytest`` (``make test``) runs both tiers.

With ``DRRAC_GYM_REQUIRE_KERNEL`` set (the Makefile sets it), a session whose drrac_gym runs
without its compiled step (``drrac_gym.control.kernel``) stops before any test, rather than
skipping the compiled step's tests; unless the Python path was chosen on purpose.
"""

import functools
import os
import subprocess
import sys
from pathlib import Path

import pytest

# Headless rendering: MuJoCo reads MUJOCO_GL when it is first imported (and, for egl and
# osmesa, sets PYOPENGL_PLATFORM to match when it is unset).
os.environ.setdefault("MUJOCO_GL", "osmesa")

TESTS = Path(__file__).resolve().parent
#: Folders and modules of tests/ whose every test is a lab test.
LAB = frozenset({
    "agents", "benchmarks", "sweep", "test_cli.py", "test_cli_errors.py", "test_cli_values.py",
    "test_docs.py",
    "test_evaluation.py", "test_figures.py", "test_notebooks.py", "test_puma560_experiments.py",
    "test_reproduce.py", "test_reproduce_panda.py", "test_video.py", "vector/test_sb3.py",
})


def _in_lab(path: Path) -> bool:
    try:
        parts = Path(path).resolve().relative_to(TESTS).parts
    except ValueError:
        return False
    return any("/".join(parts[:k]) in LAB for k in range(1, len(parts) + 1))


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--library", action="store_true",
                     help="the library tier only (make test-fast): no lab test is collected or run")


def pytest_sessionstart(session: pytest.Session) -> None:
    if os.environ.get("DRRAC_GYM_REQUIRE_KERNEL", "") in ("", "0"):
        return
    from drrac_gym.control import kernel  # after MUJOCO_GL is set (above)

    if kernel.RUN is None and not kernel.REASON.startswith(kernel.PURE_PYTHON_VARIABLE):
        pytest.exit(f"DRRAC_GYM_REQUIRE_KERNEL is set, but {kernel.status()}",
                    returncode=pytest.ExitCode.USAGE_ERROR)


def pytest_ignore_collect(collection_path: Path, config: pytest.Config) -> bool | None:
    return True if config.getoption("library") and _in_lab(collection_path) else None


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if _in_lab(item.path):
            item.add_marker(pytest.mark.lab)
    if config.getoption("library"):
        lab = [item for item in items if item.get_closest_marker("lab")]
        if lab:
            config.hook.pytest_deselected(items=lab)
            items[:] = [item for item in items if not item.get_closest_marker("lab")]


@pytest.fixture
def sb3_check_env():
    """Stable-Baselines3's env checker (the ``train`` extra): a test using it is marked lab."""
    return pytest.importorskip("stable_baselines3.common.env_checker",
                               reason="needs the 'train' extra (stable-baselines3)").check_env


#: Renders one offscreen frame of an empty model (``import drrac_gym`` first: its backend choice).
_RENDER_ONE_FRAME = ("import drrac_gym, mujoco\n"
                     "r = mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8)\n"
                     "r.render()\nr.close()")


@functools.cache
def gl_problem(backend: str | None) -> str | None:
    """Why MuJoCo renders no offscreen frame with ``MUJOCO_GL=backend`` (None: unset, so
    drrac_gym's own headless choice) and no display, or None if it does. Asked in a subprocess:
    MuJoCo reads ``MUJOCO_GL`` once per process."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")}
    if backend is not None:
        env["MUJOCO_GL"] = backend
    proc = subprocess.run([sys.executable, "-c", _RENDER_ONE_FRAME], env=env, capture_output=True,
                          text=True, timeout=300, check=False)
    if proc.returncode == 0:
        return None
    lines = proc.stderr.strip().splitlines()
    return lines[-1] if lines else f"exit status {proc.returncode}"


@pytest.fixture
def require_gl():
    """``require_gl(backend)`` skips the test, naming the error, where no frame renders with
    ``MUJOCO_GL=backend`` (None: drrac_gym's choice); a rendering test calls it first."""

    def require(backend: str | None) -> None:
        problem = gl_problem(backend)
        if problem is not None:
            pytest.skip(f"no GL backend loads with MUJOCO_GL={backend or '(unset)'}: {problem}")

    return require


@pytest.fixture
def offscreen_gl(require_gl):
    """Skips a test that renders in this process where its backend (``MUJOCO_GL``, above)
    renders no frame."""
    require_gl(os.environ["MUJOCO_GL"])
