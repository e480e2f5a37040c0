"""Builds the C step (drrac_gym/control/_tick.c with _law.h and _pool.h) against the MuJoCo headers
of the mujoco package, and states the core requirements with MuJoCo pinned to the release of those
headers; the rest of the metadata is in pyproject.toml.

Without a C compiler (or the headers) the package still installs and runs the same control tick in
Python (drrac_gym.control.kernel says why; the envs warn once), 3-8 times slower. The install then
says so loudly rather than in a line of the build log; DRRAC_GYM_REQUIRE_KERNEL=1 makes a failed
build fail the install instead.
"""

import os
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

try:
    import mujoco  # the build's (pyproject.toml's build-system requires it)
except ImportError:
    mujoco = None

#: The core requirements less MuJoCo (pyproject.toml lists ``dependencies`` as dynamic).
#: Gymnasium 1.4.0's ``PassiveEnvChecker`` (what ``gymnasium.make`` wraps by default) raises
#: ``TypeError`` on the first ``step`` after a first ``reset`` that raised (its reset/step
#: data-reuse check compares against ``None``): an env whose bad seed was rejected is unusable.
REQUIREMENTS = ["gymnasium>=1.0,!=1.4.0,<2", "numpy>=1.24", "scipy>=1.10", "matplotlib>=3.7",
                "tqdm>=4.60", "tabulate>=0.9"]


def _mujoco_requirement() -> str:
    """The MuJoCo release whose headers the C step is compiled against: the compiled step runs
    with that release only (drrac_gym.control.kernel compares ``mjVERSION_HEADER`` with the loaded
    ``mj_version()``), so a wheel pins it; without MuJoCo in the build, the oldest supported."""
    return f"mujoco=={mujoco.__version__}" if mujoco is not None else "mujoco>=3.10"


def _mujoco_include() -> list[str]:
    return [os.path.join(os.path.dirname(mujoco.__file__), "include")] if mujoco is not None else []


class LoudBuildExt(build_ext):
    """``build_ext`` that reports a failed build of the optional kernel in a banner."""

    def run(self) -> None:
        try:
            super().run()
        except Exception as err:  # noqa: BLE001 (any build failure is reported, then allowed)
            self._report(err)

    def build_extension(self, ext: Extension) -> None:
        try:
            super().build_extension(ext)
        except Exception as err:  # noqa: BLE001
            self._report(err)

    @staticmethod
    def _report(err: BaseException) -> None:
        bar = "!" * 78
        print(f"\n{bar}\ndrrac-gym: the C step (drrac_gym/control/_tick.c) did NOT build:\n  {err}\n"
              "The envs will run the Python path, 3-8 times slower, and warn once when made.\n"
              "Install a C compiler (e.g. apt-get install build-essential) and reinstall.\n"
              f"{bar}\n", file=sys.stderr)
        if os.environ.get("DRRAC_GYM_REQUIRE_KERNEL", "") not in ("", "0"):
            raise SystemExit("DRRAC_GYM_REQUIRE_KERNEL is set: the C step must build")


setup(
    install_requires=[*REQUIREMENTS, _mujoco_requirement()],
    ext_modules=[
        Extension("drrac_gym.control._tick", ["drrac_gym/control/_tick.c"],
                  depends=["drrac_gym/control/_law.h", "drrac_gym/control/_pool.h",
                           "drrac_gym/control/_torque.h"],
                  include_dirs=_mujoco_include(), extra_compile_args=["-O2", "-pthread"],
                  extra_link_args=["-pthread"]),
    ],
    cmdclass={"build_ext": LoudBuildExt},
)
