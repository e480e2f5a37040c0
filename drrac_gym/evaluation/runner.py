"""Running an :class:`~drrac_gym.evaluation.config.EvalConfig`: every (controller, policy,
episode) task, in one process or a ``spawn`` pool (each worker keeps its envs and policies in a
per-process cache), and videos of the first episodes."""

from __future__ import annotations

import json
import multiprocessing as mp
import os
from collections.abc import Callable, Collection
from typing import Any

from tqdm.auto import tqdm

from drrac_gym.baselines import BASELINES
from drrac_gym.evaluation.config import EvalConfig, apply_policy_env_kwargs, validate_config
from drrac_gym.evaluation.episode import make_env, run_episode
from drrac_gym.evaluation.policies import PolicySource, make_policy
from drrac_gym.evaluation.ray_tasks import ray_map, ray_session
from drrac_gym.video import VideoWriter, frame_recorder

#: The envs and policies of this process, by config and controller (and policy spec).
_CACHE: dict[Any, Any] = {}
#: One episode to run: the env's config, controller, policy, episode index and reset seed.
Task = tuple[dict[str, Any], str, PolicySource, int, int]


def _cached(config_key: tuple, controller: str, source: PolicySource, config: dict[str, Any]):
    key = (config_key, controller)
    if key not in _CACHE:
        _CACHE[key] = make_env(
            config["env_id"], config["env_kwargs"], controller, config["max_episode_steps"]
        )
    env = _CACHE[key]
    pkey = (config_key, controller, source.spec)
    if pkey not in _CACHE:
        _CACHE[pkey] = make_policy(source, env, config["algo"], config["margin"],
                                   config["scripted"])
    return env, _CACHE[pkey]


def _close_cache() -> None:
    for value in _CACHE.values():
        close = getattr(value, "close", None)
        if callable(close) and hasattr(value, "unwrapped"):
            close()
    _CACHE.clear()


def _run_task(task: Task) -> dict[str, Any]:
    config, controller, source, episode, seed = task
    key = (config["env_id"], json.dumps(config["env_kwargs"], sort_keys=True, default=repr),
           config["max_episode_steps"], config["algo"], config["margin"])
    env, policy = _cached(key, controller, source, config)
    row = {"env": config["env_id"], "controller": controller, "policy": source.label,
           "episode": episode, "seed": seed}
    row.update(run_episode(env, policy, seed))
    return row


def scripted_choices(config: EvalConfig) -> tuple[tuple[str, float | None], ...]:
    """The (name, margin) of each scripted baseline of ``config`` (its own margin argument, else
    ``config.margin``; None: the default): what the oracle adds to its search."""
    return tuple((p.baseline, p.options.get("margin", config.margin)) for p in config.policies
                 if p.baseline in BASELINES)


def scripted_labels(config: EvalConfig) -> tuple[str, ...]:
    """The labels of ``config``'s scripted baselines (the candidates for the paired differences'
    reference: the best of them)."""
    return tuple(p.label for p in config.policies if p.baseline in BASELINES)


def row_key(row: dict[str, Any]) -> tuple[str, str, int]:
    """What tells an episode of an evaluation apart: controller, policy label, episode index."""
    return row["controller"], row["policy"], int(row["episode"])


#: Env kwargs that only parametrise the action (how an action maps to a target), not the task.
ACTION_KWARGS = ("action_mode", "action_scale", "rotation_scale")


def _tasks(config: EvalConfig) -> list[Task]:
    """The episodes to run. A scripted policy (a baseline, the oracle) commands its targets; it
    runs in the env's default action mode (``config.env_kwargs`` without :data:`ACTION_KWARGS`),
    where every target in the box is an action, so that a learned policy's action mode (say
    ``"projected_offset"``, whose actions reach only a few mm from the projected goal) never
    clips what a baseline commands. The episodes (reset seeds) are the same."""
    plain = {"env_id": config.env_id, "env_kwargs": dict(config.env_kwargs),
             "max_episode_steps": config.max_episode_steps, "algo": config.algo,
             "margin": config.margin, "scripted": scripted_choices(config)}
    scripted = {**plain, "env_kwargs": {k: v for k, v in config.env_kwargs.items()
                                        if k not in ACTION_KWARGS}}
    return [
        (plain if p.baseline is None else scripted, c, p, i, config.seed + i)
        for i in range(config.episodes)
        for c in config.controllers
        for p in config.policies
    ]


def sort_rows(config: EvalConfig, rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``rows`` by controller, policy (in the config's orders) and episode."""
    corder = {c: k for k, c in enumerate(config.controllers)}
    porder = {label: k for k, label in enumerate(config.labels)}
    return sorted(rows, key=lambda r: (corder[r["controller"]], porder[r["policy"]],
                                       int(r["episode"])))


def available_cores() -> int:
    """CPU cores this process may run on (its affinity mask where the system has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def evaluate(config: EvalConfig, progress: bool = False) -> list[dict[str, Any]]:
    """Run every (controller, policy, episode) of ``config``, in the env its learned policies were
    trained in (:func:`~drrac_gym.evaluation.config.apply_policy_env_kwargs`); rows sorted by
    controller, policy (in the given orders) and episode. Validates the config first
    (:func:`~drrac_gym.evaluation.config.validate_config`).
    Runs at most :func:`available_cores` worker processes (more would only compete for them;
    the rows do not depend on the count)."""
    config = apply_policy_env_kwargs(config)[0]
    validate_config(config)
    return run_tasks(config, progress)


def run_tasks(config: EvalConfig, progress: bool = False, backend: str = "local",
              address: str | None = None, on_row: Callable[[dict[str, Any]], None] | None = None,
              skip: Collection[tuple[str, str, int]] = ()) -> list[dict[str, Any]]:
    """:func:`evaluate` for a ``config`` already through
    :func:`~drrac_gym.evaluation.config.apply_policy_env_kwargs` and
    :func:`~drrac_gym.evaluation.config.validate_config`, less the episodes whose
    :func:`row_key` is in ``skip``; ``on_row`` is called with each row as it comes (in task
    order, so that what ran before an interruption is kept). ``backend="ray"`` runs every
    episode as a Ray task of one CPU (:mod:`~drrac_gym.evaluation.ray_tasks`: a local instance
    with ``config.workers`` CPUs if more than 1, else all; or the cluster at ``address``); the
    rows are the same as on the local backend."""
    tasks = [t for t in _tasks(config) if (t[1], t[2].label, t[3]) not in skip]
    if not tasks:
        return []
    workers = min(config.workers, available_cores(), len(tasks))
    bar = tqdm(total=len(tasks), desc="episodes", unit="ep", disable=not progress, leave=False)
    rows: list[dict[str, Any]] = []

    def collect(row: dict[str, Any]) -> None:
        rows.append(row)
        if on_row is not None:
            on_row(row)
        bar.update()

    try:
        if backend == "ray":
            def on_result(task: Any, row: Any, error: BaseException | None) -> None:
                if error is not None:
                    raise error
                collect(row)

            with ray_session(address, config.workers if config.workers > 1 else None):
                ray_map(_run_task, tasks, on_result)
        elif workers == 1:
            for task in tasks:
                collect(_run_task(task))
        else:
            ctx = mp.get_context("spawn")
            with ctx.Pool(workers) as pool:
                for row in pool.imap(_run_task, tasks, chunksize=1):
                    collect(row)
    finally:
        bar.close()
        if workers == 1 and backend != "ray":
            _close_cache()
    return sort_rows(config, rows)


def record_episodes(config: EvalConfig, episodes: int, out_dir: str) -> list[str]:
    """MP4s ``out_dir/<controller>-<policy>-ep<i>.mp4`` of the first ``episodes`` episodes of
    every controller × policy cell of ``config``: the same seeds, and so the same runs, as in
    :func:`evaluate` (with the policies' training env kwargs), rendered (``render_mode="rgb_array"``; frame size from the env kwargs
    ``width``/``height``) once per env step and played in real time. Returns the paths."""
    config = apply_policy_env_kwargs(config)[0]
    kwargs = {**config.env_kwargs, "render_mode": "rgb_array"}
    paths = []
    for controller in config.controllers:
        env = make_env(config.env_id, kwargs, controller, config.max_episode_steps)
        try:
            for source in config.policies:
                policy = make_policy(source, env, config.algo, config.margin)
                for i in range(min(episodes, config.episodes)):
                    seed = config.seed + i
                    path = os.path.join(out_dir, f"{controller}-{source.label}-ep{i:03d}.mp4")
                    label = f"{controller} / {source.label} / seed {seed}"
                    with VideoWriter(path, 1.0 / env.unwrapped.dt) as writer:
                        run_episode(env, policy, seed, frame_recorder(writer, env, label))
                    paths.append(path)
        finally:
            env.close()
    return paths
