"""The batched native vector env: N arms in one process, one batched control tick for all.

``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` builds an
:class:`ArmVectorEnv` for every registered drrac_gym env. It holds N sub-envs (the registered env
class, each with its own ``MjData`` and ``np_random``) and runs their control ticks together: one
:class:`~drrac_gym.control.BatchArmController` over all N arms (one batched SVD per tick) and the
compiled kernel stepping every arm's physics in one call, split over ``num_threads`` threads with
the GIL released. Each sub-env then makes its own observation, reward and info from its rows.

Sub-env i gives exactly (bit for bit) what the single env gives with the same seed and actions.

Semantics are those of Gymnasium 1.x's ``SyncVectorEnv``: ``reset(seed=s)`` seeds sub-env i with
s + i (or takes a list of seeds), the registered ``max_episode_steps`` truncates, autoreset is
next-step by default (``autoreset_mode`` also takes ``AutoresetMode.SAME_STEP``, with ``final_obs`` /
``final_info``), and infos are in the vector-info form (``infos[key]`` per sub-env with its mask
``infos["_" + key]``). Differences, both to save the copies that training never reads:

- ``info["ticks"]`` is left out unless ``record_ticks=True``;
- ``info["episode_metrics"]`` (:func:`drrac_gym.metrics.episode_metrics`, as the
  :class:`~drrac_gym.wrappers.EpisodeMetrics` wrapper gives it) is computed in-process from the
  ticks and reported on the step that ends each sub-env's episode (``metrics=False`` turns it off).

A pickle holds the constructor call (Gymnasium's ``EzPickle``, as the single envs): unpickling makes a
fresh env. A sub-env whose step fails numerically is rolled back and reported (``numerical_failure``) like the
single env; the other arms are not touched.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium.utils import EzPickle
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space, concatenate, create_empty_array

from drrac_gym import validation as check
from drrac_gym.control import ArmController, BatchArmController, available_cores
from drrac_gym.control.arm_batch import index_of
from drrac_gym.control.tick_loop import TickLoop
from drrac_gym.envs.arm_env import ArmEnv
from drrac_gym.envs.batch_step import command, outcome
from drrac_gym.errors import InvalidArgumentError
from drrac_gym.vector.episodes import EpisodeTraces
from drrac_gym.vector.infos import stack_infos
from drrac_gym.wrappers import EpisodeRecorder

__all__ = ["AUTORESET_MODES", "ArmVectorEnv"]

#: The ``autoreset_mode`` values (Gymnasium's ``AutoresetMode``) the batched env runs.
AUTORESET_MODES = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)


class ArmVectorEnv(VectorEnv, EzPickle):
    """N copies of :attr:`env_class` stepped as one batch (see the module docstring).

    Args:
        num_envs: N, the number of sub-envs (>= 1).
        max_episode_steps: steps after which a sub-env's episode is truncated (``make_vec`` passes
            the registered value), or None.
        num_threads: threads of the compiled kernel over the arms; default the cores available.
        record_ticks: put each step's ``info["ticks"]`` in the infos (default False).
        metrics: report ``info["episode_metrics"]`` at each episode's end (default True).
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default) or ``AutoresetMode.SAME_STEP`` (or
            their values, ``"NextStep"``, ``"SameStep"``).
        **env_kwargs: the single env's keyword arguments (all but ``render_mode``, which the batch
            does not render: use ``vectorization_mode="sync"`` to render).
    """

    #: The single env every sub-env is (set by the registered subclasses).
    env_class: ClassVar[type[ArmEnv]]

    def __init__(
        self,
        num_envs: int = 1,
        *,
        max_episode_steps: int | None = None,
        num_threads: int | None = None,
        record_ticks: bool = False,
        metrics: bool = True,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        **env_kwargs: Any,
    ) -> None:
        EzPickle.__init__(self, num_envs, max_episode_steps=max_episode_steps,
                          num_threads=num_threads, record_ticks=record_ticks, metrics=metrics,
                          autoreset_mode=autoreset_mode, **env_kwargs)
        self.num_envs = check.positive_int("num_envs", num_envs)
        self.max_episode_steps = (None if max_episode_steps is None
                                  else check.positive_int("max_episode_steps", max_episode_steps))
        threads = available_cores() if num_threads is None else num_threads
        threads = check.positive_int("num_threads", threads)
        self.record_ticks = check.flag("record_ticks", record_ticks)
        self.metrics = check.flag("metrics", metrics)
        modes = [m.value for m in AUTORESET_MODES]
        mode = check.choice("autoreset_mode", getattr(autoreset_mode, "value", autoreset_mode), modes)
        self.autoreset_mode = AutoresetMode(mode)
        if env_kwargs.get("render_mode") is not None:
            raise InvalidArgumentError(
                "render_mode: the batched vector env does not render; make the env with "
                "vectorization_mode='sync' to render its sub-envs"
            )
        env_kwargs.pop("render_mode", None)
        self.envs = [self.env_class(**env_kwargs) for _ in range(self.num_envs)]
        first = self.envs[0]
        self.metadata = {**first.metadata, "autoreset_mode": self.autoreset_mode,
                         "render_modes": []}
        self.render_mode = None
        ctl = first.controller
        self.controller = BatchArmController(
            [e.model for e in self.envs], [e.data for e in self.envs], ctl.site,
            num_threads=threads, **ctl.settings,
        )
        self.tick_loop = TickLoop(self.controller, first.ticks_per_step)
        for i, env in enumerate(self.envs):  # each sub-env measures and holds in the batch's rows
            env.controller = ArmController.row_of(self.controller, i)
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._traces = (EpisodeTraces(EpisodeRecorder(first), self.num_envs, first.ticks_per_step,
                                      self.max_episode_steps) if self.metrics else None)
        self._observations = create_empty_array(self.single_observation_space, self.num_envs)
        self._obs: list[Any] = [None] * self.num_envs
        self._rewards = np.zeros(self.num_envs)
        self._terminations = np.zeros(self.num_envs, dtype=bool)
        self._truncations = np.zeros(self.num_envs, dtype=bool)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)

    @property
    def num_threads(self) -> int:
        return self.controller.num_threads

    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        obs, infos = self.reset_per_env(seed=seed, options=options)
        return obs, stack_infos(infos)

    def reset_per_env(self, *, seed: int | list[int | None] | None = None,
                      options: dict[str, Any] | None = None
                      ) -> tuple[Any, list[dict[str, Any] | None]]:
        """:meth:`reset` with each sub-env's info as it is (None for the sub-envs not reset)."""
        seeds = self._seeds(seed)
        options = {} if options is None else dict(options)
        if not isinstance(options, dict):
            raise InvalidArgumentError(f"options must be a dict, got {type(options).__name__}")
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_
                  and mask.shape == (self.num_envs,) and mask.any()):
            raise InvalidArgumentError(
                f"options['reset_mask'] must be a bool array of shape ({self.num_envs},) with a "
                f"True value, got {mask!r}"
            )
        infos: list[dict[str, Any] | None] = [None] * self.num_envs
        for i in np.flatnonzero(mask).tolist():
            infos[i] = self._reset_one(i, seeds[i], options or None)
        self._terminations[mask] = self._truncations[mask] = self._autoreset[mask] = False
        return self._batch_obs(), infos

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        obs, rewards, terminations, truncations, infos = self.step_per_env(actions)
        return obs, rewards, terminations, truncations, stack_infos(infos)

    def step_per_env(self, actions: Any
                     ) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """:meth:`step` with each sub-env's info dict as it is (a list of N), not stacked
        (what :class:`~drrac_gym.vector.SB3VecEnv` reads)."""
        actions = check.finite_array("actions", actions, self.action_space.shape)
        running = ~self._autoreset
        arms = np.flatnonzero(running)
        stepped = [self.envs[i] for i in arms.tolist()]
        if stepped:
            clipped, previous = command(stepped, actions[arms])
        targets = np.stack([env.target for env in self.envs])
        records, failed = self.tick_loop.run(targets, running)
        infos: list[dict[str, Any]] = [{}] * self.num_envs
        if stepped:
            rows = index_of(arms)
            stepped_records = records.rows(rows)
            obs, rewards, terminations, truncations, outcomes = outcome(
                stepped, self.controller, rows, stepped_records, failed[rows], clipped, previous,
                ticks=self.record_ticks)
            if self._traces is not None:
                self._traces.add(rows, stepped_records)
            for k, i in enumerate(arms.tolist()):
                self._elapsed[i] += 1
                truncated = bool(truncations[k]) or (
                    self.max_episode_steps is not None and self._elapsed[i] >= self.max_episode_steps)
                terminated = bool(terminations[k])
                self._obs[i] = obs[k]
                self._rewards[i] = rewards[k]
                self._terminations[i], self._truncations[i] = terminated, truncated
                info = outcomes[k]
                if self._traces is not None and (terminated or truncated):
                    info["episode_metrics"] = self._traces.compute(i, info)
                if self.autoreset_mode == AutoresetMode.SAME_STEP and (terminated or truncated):
                    info = {"final_obs": obs[k], "final_info": info, **self._reset_one(i, None, None)}
                infos[i] = info
        for i in np.flatnonzero(~running).tolist():  # next-step autoreset: only the reset
            infos[i] = self._reset_one(i, None, None)
            self._rewards[i] = 0.0
            self._terminations[i] = self._truncations[i] = False
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            self._autoreset = self._terminations | self._truncations
        return (self._batch_obs(), self._rewards.copy(), self._terminations.copy(),
                self._truncations.copy(), infos)

    def close_extras(self, **kwargs: Any) -> None:
        for env in self.envs:
            env.close()

    # ------------------------------------------------------------------ internals
    def _seeds(self, seed: int | list[int | None] | None) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (list, tuple)):
            if len(seed) != self.num_envs:
                raise InvalidArgumentError(
                    f"seed: a list of seeds needs num_envs={self.num_envs} entries, got {len(seed)}"
                )
            return [check.seed(s) for s in seed]  # all checked before any sub-env resets
        seed = check.seed(seed)
        return [seed + i for i in range(self.num_envs)]

    def _reset_one(self, i: int, seed: int | None, options: dict[str, Any] | None
                   ) -> dict[str, Any]:
        env = self.envs[i]
        self._obs[i], info = env.reset(seed=seed, options=options)
        self._elapsed[i] = 0
        if self._traces is not None:
            self._traces.start(i)
        return info

    def _batch_obs(self) -> Any:
        self._observations = concatenate(self.single_observation_space, self._obs,
                                         self._observations)
        return self._observations.copy() if isinstance(self._observations, np.ndarray) else (
            {k: v.copy() for k, v in self._observations.items()})

    def __repr__(self) -> str:
        return f"ArmVectorEnv({self.env_class.__name__}, num_envs={self.num_envs})"
