"""The ``drrac-gym evaluate`` command."""

from __future__ import annotations

import dataclasses
import os
import sys
from typing import Any

from drrac_gym import validation as check
from drrac_gym.errors import DrracGymError
from drrac_gym.evaluation.config import (
    EvalConfig,
    EvaluationError,
    apply_policy_env_kwargs,
    parse_env_kwargs,
    trained_env_id,
    validate_config,
)
from drrac_gym.evaluation.report import format_table, write_outputs
from drrac_gym.evaluation.runner import available_cores, record_episodes, run_tasks
from drrac_gym.evaluation.stats import summarize


def run_cli(args: Any) -> int:
    """``drrac-gym evaluate``: validate, run with a progress bar, write and print the tables.
    Bad input (any :class:`~drrac_gym.errors.DrracGymError`) is one line on stderr, exit code 2."""
    try:
        env_id = args.env or trained_env_id(args.policy) or EvalConfig.env_id
        config = EvalConfig(
            env_id=env_id, controllers=tuple(args.controller), policies=tuple(args.policy),
            episodes=args.episodes, seed=args.seed, workers=args.workers,
            env_kwargs=parse_env_kwargs(args.env_kwargs or []),
            max_episode_steps=args.max_episode_steps, algo=args.algo, margin=args.margin,
            reference=args.reference,
        )
        config, notes = apply_policy_env_kwargs(config)
        backend = getattr(args, "backend", "local")
        if backend not in ("local", "ray"):
            raise EvaluationError(f"--backend: unknown {backend!r}; allowed: local, ray")
        address = getattr(args, "address", None)
        if address is not None and backend != "ray":
            raise EvaluationError("--address joins a Ray cluster: give --backend ray")
        if backend == "ray":
            from drrac_gym.evaluation.ray_tasks import require_ray

            require_ray()
        cores = available_cores()
        if check.positive_int("--workers", config.workers) > cores and backend == "local":
            notes.append(f"--workers {config.workers} is more than the {cores} CPU core(s) here; "
                         f"running {cores}")
            config = dataclasses.replace(config, workers=cores)
        video = check.non_negative_int("--video", getattr(args, "video", 0))
        if video:
            from drrac_gym.video import check_available

            try:
                check_available()
            except ImportError as err:
                raise EvaluationError(f"--video: {err}") from None
        validate_config(config)
        for note in notes:  # after the checks: bad input stays one line
            print(f"drrac-gym evaluate: note: {note}", file=sys.stderr)
        rows = run_tasks(config, progress=not args.no_progress, backend=backend,
                         address=address)
    except DrracGymError as err:
        print(f"drrac-gym evaluate: error: {err}", file=sys.stderr)
        return 2
    stats = summarize(rows, config.reference)
    paths = write_outputs(rows, stats, args.out, config)
    if video:
        paths += record_episodes(config, video, os.path.join(args.out, "videos"))
    print(format_table(stats))
    if stats["paired"]:
        print(f"\npaired differences against {stats['reference']!r}:")
        print(format_table(stats, kind="paired"))
    print(f"\nwrote {', '.join(paths)}")
    return 0
