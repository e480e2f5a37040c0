"""drrac-gym: singularity-robust resolved-acceleration control environments on MuJoCo.

Importing the package registers the environments (``drrac_gym/TwoLink-v0``, ...) with Gymnasium
(where Gymnasium is installed: without it only the control layer, ``drrac_gym.control``, works),
and, on a Linux machine without a display and with ``MUJOCO_GL`` unset, picks MuJoCo's headless
OpenGL backend (:func:`drrac_gym.gl.headless_gl_default`) before anything imports MuJoCo.
"""

from drrac_gym.gl import headless_gl_default

headless_gl_default()  # MuJoCo reads MUJOCO_GL when it is first imported

__version__ = "0.2.0"  # the one place of the version (pyproject.toml reads it)

try:
    import gymnasium  # noqa: F401
except ImportError:  # the control layer alone (drrac_gym.control) needs only numpy and mujoco
    __all__ = ["__version__"]
else:
    from drrac_gym.envs import ENV_SPECS, register_envs

    register_envs()
    __all__ = ["ENV_SPECS", "__version__", "register_envs"]
