"""The batched vector env of each registered env (its ``vector_entry_point``)."""

from __future__ import annotations

from drrac_gym.envs.mjcf_arm import MJCFArmEnv
from drrac_gym.envs.puma560 import (
    Puma560PoseEnv,
    Puma560PoseV1Env,
    Puma560PositionEnv,
    Puma560PositionV1Env,
)
from drrac_gym.envs.two_link import TwoLinkEnv, TwoLinkV1Env
from drrac_gym.vector.batched import ArmVectorEnv

__all__ = [
    "MJCFArmVectorEnv", "Puma560PoseV1VectorEnv", "Puma560PoseVectorEnv",
    "Puma560PositionV1VectorEnv", "Puma560PositionVectorEnv", "TwoLinkV1VectorEnv",
    "TwoLinkVectorEnv",
]


class TwoLinkVectorEnv(ArmVectorEnv):
    """``drrac_gym/TwoLink-v0``, batched."""

    env_class = TwoLinkEnv


class TwoLinkV1VectorEnv(ArmVectorEnv):
    """``drrac_gym/TwoLink-v1``, batched."""

    env_class = TwoLinkV1Env


class Puma560PositionVectorEnv(ArmVectorEnv):
    """``drrac_gym/Puma560Position-v0``, batched."""

    env_class = Puma560PositionEnv


class Puma560PositionV1VectorEnv(ArmVectorEnv):
    """``drrac_gym/Puma560Position-v1``, batched."""

    env_class = Puma560PositionV1Env


class Puma560PoseVectorEnv(ArmVectorEnv):
    """``drrac_gym/Puma560Pose-v0``, batched."""

    env_class = Puma560PoseEnv


class Puma560PoseV1VectorEnv(ArmVectorEnv):
    """``drrac_gym/Puma560Pose-v1``, batched."""

    env_class = Puma560PoseV1Env


class MJCFArmVectorEnv(ArmVectorEnv):
    """``drrac_gym/MJCFArm-v0``, batched."""

    env_class = MJCFArmEnv
