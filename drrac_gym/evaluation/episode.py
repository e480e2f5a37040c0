"""One evaluation episode: the env it runs in (under
:class:`~drrac_gym.wrappers.EpisodeMetrics`) and the deterministic rollout."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from drrac_gym.wrappers import EpisodeMetrics

#: Gymnasium's note at ``gym.make`` that a ``-v0`` id has a ``-v1``. The v0 envs are the paper's
#: idealised setting, kept on purpose (DESIGN.md, "Versions"): where the lab makes one, the note
#: is left out.
V0_NOTE = r".*The environment drrac_gym/\w+-v0 is out of date"


def gym_make(env_id: str, **kwargs: Any) -> Any:
    """``gym.make(env_id, **kwargs)`` without Gymnasium's :data:`V0_NOTE` warning."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=V0_NOTE, category=DeprecationWarning)
        return gym.make(env_id, **kwargs)


def make_env(env_id: str, env_kwargs: dict[str, Any], controller: str,
             max_steps: int | None) -> Any:
    """``gym.make(env_id, controller=controller, **env_kwargs)`` under
    :class:`~drrac_gym.wrappers.EpisodeMetrics`, limited to ``max_steps`` steps if given."""
    kwargs = dict(env_kwargs)
    if max_steps is not None:
        kwargs["max_episode_steps"] = max_steps
    return EpisodeMetrics(gym_make(env_id, controller=controller, **kwargs))


def run_episode(env: Any, policy: Any, seed: int,
                on_step: Callable[[], None] | None = None) -> dict[str, Any]:
    """One deterministic episode from ``reset(seed=seed)``; the env must be wrapped in
    :class:`~drrac_gym.wrappers.EpisodeMetrics`. ``on_step`` is called after the reset and after
    every step (e.g. to render a frame). Returns goal, reachability, metrics, return."""
    obs, info = env.reset(seed=int(seed))
    if on_step is not None:
        on_step()
    goal = np.asarray(info["goal"], dtype=float)
    optimal = float(info["optimal_distance"])
    total, steps = 0.0, 0
    state, start = None, np.ones((1,), dtype=bool)
    while True:
        action, state = policy.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros((1,), dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        if on_step is not None:
            on_step()
        total += float(reward)
        steps += 1
        if terminated or truncated:
            break
    row: dict[str, Any] = {f"goal_{k}": float(v) for k, v in enumerate(goal)}
    row["reachable"] = optimal == 0.0
    row["optimal_distance"] = optimal
    row.update(info["episode_metrics"])
    row["return"] = total
    row["steps"] = steps
    return row
