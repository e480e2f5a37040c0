"""Gymnasium environments; registered under the ``drrac_gym`` namespace on ``import drrac_gym``."""

from __future__ import annotations

import warnings

from gymnasium.envs.registration import register, registry

#: env id -> (entry point, max_episode_steps)
ENV_SPECS: dict[str, tuple[str, int]] = {
    "drrac_gym/TwoLink-v0": ("drrac_gym.envs.two_link:TwoLinkEnv", 60),
    "drrac_gym/Puma560Position-v0": ("drrac_gym.envs.puma560:Puma560PositionEnv", 100),
    "drrac_gym/Puma560Pose-v0": ("drrac_gym.envs.puma560:Puma560PoseEnv", 100),
    "drrac_gym/MJCFArm-v0": ("drrac_gym.envs.mjcf_arm:MJCFArmEnv", 100),
    "drrac_gym/TwoLink-v1": ("drrac_gym.envs.two_link:TwoLinkV1Env", 60),
    "drrac_gym/Puma560Position-v1": ("drrac_gym.envs.puma560:Puma560PositionV1Env", 100),
    "drrac_gym/Puma560Pose-v1": ("drrac_gym.envs.puma560:Puma560PoseV1Env", 100),
    "drrac_gym/PandaPosition-v1": ("drrac_gym.envs.panda:PandaPositionV1Env", 100),
    "drrac_gym/PandaPose-v1": ("drrac_gym.envs.panda:PandaPoseV1Env", 100),
}


def vector_entry_point(entry_point: str) -> str:
    """The batched vector env (:mod:`drrac_gym.vector.envs`) of an env class's entry point."""
    name = entry_point.rsplit(":", 1)[1].removesuffix("Env")
    return f"drrac_gym.vector.envs:{name}VectorEnv"


def register_envs() -> None:
    """Register every env id of :data:`ENV_SPECS` (idempotent).

    Gymnasium warns that an env id is "out of date" when a newer version is registered. Here v0 is
    not out of date: it is the paper's idealised setting, kept beside the physically grounded v1
    on purpose (``drrac-gym reproduce`` runs on it), so that warning is filtered for these ids."""
    warnings.filterwarnings(
        "ignore", message=r".*The environment drrac_gym/\w+-v0 is out of date", category=DeprecationWarning
    )
    for env_id, (entry_point, max_steps) in ENV_SPECS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point, max_episode_steps=max_steps,
                     vector_entry_point=vector_entry_point(entry_point))
