"""Builds the optional C tick kernel (drrac_gym/control/_tick.c) against the MuJoCo headers of the
mujoco package; the metadata is in pyproject.toml. Without a C compiler the package installs
without it and runs the same loop in Python (drrac_gym.control.kernel)."""

import os

from setuptools import Extension, setup


def _mujoco_include() -> list[str]:
    try:
        import mujoco
    except ImportError:
        return []
    return [os.path.join(os.path.dirname(mujoco.__file__), "include")]


setup(ext_modules=[
    Extension("drrac_gym.control._tick", ["drrac_gym/control/_tick.c"],
              depends=["drrac_gym/control/_law.h", "drrac_gym/control/_pool.h"],
              include_dirs=_mujoco_include(), extra_compile_args=["-O2", "-pthread"],
              extra_link_args=["-pthread"], optional=True),
])
