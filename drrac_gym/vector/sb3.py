"""An SB3 ``VecEnv`` over the batched vector env: Stable-Baselines3 trains on N arms in one
process.

``SB3VecEnv(vector_env)`` takes an :class:`~drrac_gym.vector.ArmVectorEnv` made with
``autoreset_mode=AutoresetMode.SAME_STEP`` (SB3 resets a finished sub-env at once) and gives SB3's
semantics: ``reset()`` returns the observations only (seeded by :meth:`seed`, sub-env i with
seed + i, as ``DummyVecEnv``), ``step`` returns float32 rewards, ``dones`` and one info dict per
sub-env, where a finished episode's info is its last step's, with ``terminal_observation`` and
``TimeLimit.truncated`` added (and ``episode_metrics``), and the new episode's reset info goes to
``reset_infos``. Wrap it in SB3's ``VecMonitor`` for the episode statistics SB3 logs.

Given the same seeds, SB3 sees exactly what ``DummyVecEnv`` over the single envs gives it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv

from drrac_gym.errors import InvalidArgumentError
from drrac_gym.vector.batched import ArmVectorEnv

__all__ = ["SB3VecEnv"]


class SB3VecEnv(VecEnv):
    """Stable-Baselines3's ``VecEnv`` interface to an :class:`ArmVectorEnv` (same-step
    autoreset)."""

    def __init__(self, vector_env: ArmVectorEnv) -> None:
        if not isinstance(vector_env, ArmVectorEnv):
            raise InvalidArgumentError(
                f"SB3VecEnv needs a drrac_gym batched vector env (gymnasium.make_vec(..., "
                f"vectorization_mode='vector_entry_point')), got {type(vector_env).__name__}"
            )
        if vector_env.autoreset_mode != AutoresetMode.SAME_STEP:
            raise InvalidArgumentError(
                "SB3VecEnv needs the vector env made with autoreset_mode=AutoresetMode.SAME_STEP "
                "(SB3 resets a finished sub-env in the same step)"
            )
        self.venv = vector_env
        super().__init__(vector_env.num_envs, vector_env.single_observation_space,
                         vector_env.single_action_space)
        self._actions: np.ndarray | None = None

    def reset(self) -> Any:
        options = [o for o in self._options if o]
        if options and any(o != options[0] for o in self._options):
            raise InvalidArgumentError("SB3VecEnv: set_options must give every sub-env the same options")
        obs, infos = self.venv.reset_per_env(seed=list(self._seeds),
                                             options=options[0] if options else None)
        self.reset_infos = infos
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> tuple[Any, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, rewards, terminations, truncations, infos = self.venv.step_per_env(self._actions)
        dones = terminations | truncations
        out = []
        for i, info in enumerate(infos):
            if dones[i]:
                final = dict(info.pop("final_info"))
                final["terminal_observation"] = info.pop("final_obs")
                final["TimeLimit.truncated"] = bool(truncations[i] and not terminations[i])
                self.reset_infos[i] = info
                info = final
            out.append(info)
        return obs, rewards.astype(np.float32), dones, out

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self.venv.envs[i], attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        for i in self._get_indices(indices):
            setattr(self.venv.envs[i], attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None,
                   **method_kwargs: Any) -> list[Any]:
        return [getattr(self.venv.envs[i], method_name)(*method_args, **method_kwargs)
                for i in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [isinstance(self.venv.envs[i], wrapper_class) for i in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs

    def _get_indices(self, indices: Any) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices
