"""drrac-gym: singularity-robust resolved-acceleration control environments on MuJoCo.

Importing the package registers the environments (``drrac_gym/TwoLink-v0``, ...) with Gymnasium.
"""

from drrac_gym.envs import ENV_SPECS, register_envs

__version__ = "0.1.0"

register_envs()

__all__ = ["ENV_SPECS", "__version__", "register_envs"]
