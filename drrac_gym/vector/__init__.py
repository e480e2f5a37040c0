"""Vector envs: the batched native vector env (:class:`ArmVectorEnv`, what
``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")`` builds) and its SB3 adapter
(:class:`SB3VecEnv`)."""

from typing import Any

from drrac_gym.vector.batched import AUTORESET_MODES, ArmVectorEnv

__all__ = ["AUTORESET_MODES", "ArmVectorEnv", "SB3VecEnv"]


def __getattr__(name: str) -> Any:
    """``SB3VecEnv`` on first use: it imports Stable-Baselines3 (the ``train`` extra)."""
    if name == "SB3VecEnv":
        from drrac_gym.vector.sb3 import SB3VecEnv  # the 'train' extra

        return SB3VecEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
