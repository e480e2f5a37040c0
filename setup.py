"""Builds the optional C physics loop (drrac_gym/envs/_substeps.c); the metadata is in
pyproject.toml. Without a C compiler the package installs without it and runs the same loop in
Python (drrac_gym.envs.kernel)."""

from setuptools import Extension, setup

setup(ext_modules=[
    Extension("drrac_gym.envs._substeps", ["drrac_gym/envs/_substeps.c"], optional=True),
])
