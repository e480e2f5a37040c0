"""The ``drrac-gym evaluate`` command."""

from __future__ import annotations

import dataclasses
import os
import sys
from typing import Any

from drrac_gym.errors import DrracGymError
from drrac_gym.evaluation.config import (
    EvalConfig,
    EvaluationError,
    apply_policy_env_kwargs,
    parse_env_kwargs,
    trained_env_id,
    validate_config,
)
from drrac_gym.evaluation.log import EpisodeLog
from drrac_gym.evaluation.policies import resolve_policy
from drrac_gym.evaluation.ray_tasks import require_ray
from drrac_gym.evaluation.report import format_table, reference_text, write_outputs
from drrac_gym.evaluation.runner import (
    available_cores,
    record_episodes,
    row_key,
    run_tasks,
    scripted_labels,
    sort_rows,
)
from drrac_gym.evaluation.stats import summarize
from drrac_gym.video import check_available


def _config(args: Any) -> tuple[EvalConfig, list[str]]:
    """The checked config of the parsed arguments and the notes to print; a
    :class:`~drrac_gym.errors.DrracGymError` for bad input."""
    sources = tuple(resolve_policy(p) for p in args.policy)
    config = EvalConfig(
        env_id=args.env or trained_env_id(sources) or EvalConfig.env_id,
        controllers=tuple(args.controller), policies=sources, episodes=args.episodes,
        seed=args.seed, workers=args.workers, env_kwargs=parse_env_kwargs(args.env_kwargs or []),
        max_episode_steps=args.max_episode_steps, algo=args.algo, margin=args.margin,
        reference=args.reference,
    )
    config, notes = apply_policy_env_kwargs(config)
    if args.backend not in ("local", "ray"):
        raise EvaluationError(f"--backend: unknown {args.backend!r}; allowed: local, ray")
    if args.address is not None and args.backend != "ray":
        raise EvaluationError("--address joins a Ray cluster: give --backend ray")
    if args.backend == "ray":
        require_ray()
    cores = available_cores()
    if config.workers > cores and args.backend == "local":
        notes.append(f"--workers {config.workers} is more than the {cores} CPU core(s) here; "
                     f"running {cores}")
        config = dataclasses.replace(config, workers=cores)
    if args.video:
        try:
            check_available()
        except ImportError as err:
            raise EvaluationError(f"--video: {err}") from None
    validate_config(config)
    return config, notes


def run_cli(args: Any) -> int:
    """``drrac-gym evaluate``: validate, run with a progress bar (episodes.csv growing as they
    end), write and print the tables. Bad input (any :class:`~drrac_gym.errors.DrracGymError`)
    is one line on stderr, exit code 2; an interruption keeps the episodes that ran (exit code
    130: ``--resume`` runs the others)."""
    try:
        config, notes = _config(args)
        wanted = {(c, label, i) for c in config.controllers for label in config.labels
                  for i in range(config.episodes)}
        log = EpisodeLog(args.out, config, args.resume, wanted)
    except DrracGymError as err:
        print(f"drrac-gym evaluate: error: {err}", file=sys.stderr)
        return 2
    for note in notes:  # after the checks: bad input stays one line
        print(f"drrac-gym evaluate: note: {note}", file=sys.stderr)
    if log.kept:
        print(f"drrac-gym evaluate: note: --resume: {len(log.kept)} of {len(wanted)} episodes "
              f"are in {log.path}; running the others", file=sys.stderr)
    try:
        rows = run_tasks(config, progress=not args.no_progress, backend=args.backend,
                         address=args.address, on_row=log.append,
                         skip={row_key(r) for r in log.kept})
    except KeyboardInterrupt:
        print(f"drrac-gym evaluate: interrupted: the episodes that ran are in {log.path}; "
              "run the same command with --resume to finish", file=sys.stderr)
        return 130
    except DrracGymError as err:
        print(f"drrac-gym evaluate: error: {err}", file=sys.stderr)
        return 2
    finally:
        log.close()
    rows = sort_rows(config, log.kept + rows)
    stats = summarize(rows, config.reference, scripted_labels(config))
    paths = write_outputs(rows, stats, args.out, config)
    if args.video:
        paths += record_episodes(config, args.video, os.path.join(args.out, "videos"))
    print(format_table(stats))
    if stats["paired"]:
        print(f"\npaired differences against {reference_text(stats)}:")
        print(format_table(stats, kind="paired"))
    print(f"\nwrote {', '.join(paths)}")
    return 0
