"""Vector envs: the batched native vector env (:class:`ArmVectorEnv`, what
``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")`` builds) and its SB3 adapter
(:class:`SB3VecEnv`)."""

from drrac_gym.vector.batched import AUTORESET_MODES, ArmVectorEnv

__all__ = ["AUTORESET_MODES", "ArmVectorEnv"]
