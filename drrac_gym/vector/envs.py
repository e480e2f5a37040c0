"""The batched vector env of each registered env (its ``vector_entry_point``,
``drrac_gym.vector.envs:<Name>VectorEnv``)."""

from __future__ import annotations

from drrac_gym.envs.arm_env import ArmEnv
from drrac_gym.envs.mjcf_arm import MJCFArmEnv
from drrac_gym.envs.panda import PandaPoseV1Env, PandaPositionV1Env
from drrac_gym.envs.puma560 import (
    Puma560PoseEnv,
    Puma560PoseV1Env,
    Puma560PositionEnv,
    Puma560PositionV1Env,
)
from drrac_gym.envs.two_link import TwoLinkEnv, TwoLinkV1Env
from drrac_gym.vector.batched import ArmVectorEnv


def _batched(env_class: type[ArmEnv]) -> type[ArmVectorEnv]:
    """The :class:`ArmVectorEnv` subclass of ``env_class``, named ``<Name>VectorEnv`` in this
    module (so that it pickles by name)."""
    name = f"{env_class.__name__.removesuffix('Env')}VectorEnv"
    doc = f"``{env_class.__name__}`` batched: N arms over one tick loop (:class:`ArmVectorEnv`)."
    return type(name, (ArmVectorEnv,), {"env_class": env_class, "__module__": __name__,
                                        "__qualname__": name, "__doc__": doc})


TwoLinkVectorEnv = _batched(TwoLinkEnv)
TwoLinkV1VectorEnv = _batched(TwoLinkV1Env)
Puma560PositionVectorEnv = _batched(Puma560PositionEnv)
Puma560PositionV1VectorEnv = _batched(Puma560PositionV1Env)
Puma560PoseVectorEnv = _batched(Puma560PoseEnv)
Puma560PoseV1VectorEnv = _batched(Puma560PoseV1Env)
MJCFArmVectorEnv = _batched(MJCFArmEnv)
PandaPositionV1VectorEnv = _batched(PandaPositionV1Env)
PandaPoseV1VectorEnv = _batched(PandaPoseV1Env)

__all__ = [
    "MJCFArmVectorEnv", "PandaPoseV1VectorEnv", "PandaPositionV1VectorEnv", "Puma560PoseV1VectorEnv", "Puma560PoseVectorEnv",
    "Puma560PositionV1VectorEnv", "Puma560PositionVectorEnv", "TwoLinkV1VectorEnv",
    "TwoLinkVectorEnv",
]
