"""The ``drrac-gym sweep`` command: its arguments (:func:`add_arguments`) and :func:`run_cli`."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from drrac_gym import cli_types as arg
from drrac_gym.errors import DrracGymError, InvalidArgumentError
from drrac_gym.evaluation import parse_env_kwargs
from drrac_gym.sweep.driver import resolve_env_id, sweep
from drrac_gym.sweep.publish import BEGIN, END, readme_section, ship_best_seeds, update_readme
from drrac_gym.sweep.report import aggregate
from drrac_gym.sweep.spec import SweepConfig, parse_seeds, parse_timesteps

__all__ = ["add_arguments", "config_from_args", "run_cli"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``drrac-gym sweep`` to ``parser`` (imports nothing heavy)."""
    parser.add_argument("--env", nargs="+", default=["drrac_gym/TwoLink-v1"], metavar="ID",
                        help="env ids (the drrac_gym/ namespace may be left out; default "
                        "drrac_gym/TwoLink-v1)")
    parser.add_argument("--controller", nargs="+", default=["darac", "drrac"], metavar="NAME",
                        help="controllers (default: darac drrac)")
    parser.add_argument("--algo", nargs="*", default=["ppo"], metavar="ALGO",
                        help="algorithms trained: ppo, sac, td3 (default ppo)")
    parser.add_argument("--seeds", nargs="+", default=["5"], metavar="K",
                        help="training seeds: K (0 … K-1), a list, or ranges A-B (default 5)")
    parser.add_argument("--timesteps", nargs="+", default=["100000"], metavar="N",
                        help="training timesteps per run (default 1e5), then ALGO:N for an "
                        "algorithm of its own (e.g. 40000 sac:8000)")
    parser.add_argument("--eval-episodes", type=arg.positive_int, default=100,
                        help="held-out evaluation episodes per run (default 100)")
    parser.add_argument("--eval-seed", type=arg.non_negative_int, default=100_000,
                        help="held-out episode i uses reset seed EVAL_SEED + i (default 100000)")
    parser.add_argument("--eval-freq", type=arg.frequency, default=None,
                        help="timesteps between learning-curve evaluations (0: none; default: a "
                        "tenth of each run's timesteps)")
    parser.add_argument("--curve-episodes", type=arg.positive_int, default=None,
                        help="episodes per learning-curve evaluation: the first held-out ones "
                        "(default: 10, at most --eval-episodes)")
    parser.add_argument("--n-envs", type=arg.positive_int, default=16,
                        help="envs PPO steps together in the batched vector env (default 16; "
                        "SAC and TD3 use one)")
    parser.add_argument("--hyperparams", nargs="*", default=[], metavar="K=V",
                        help="override the yml entries: K=V for every algorithm, ALGO:K=V for one "
                        "(e.g. ppo:n_steps=256)")
    parser.add_argument("--train-args", nargs="*", default=[], metavar="ARGS",
                        help="more drrac-gym train arguments, one string: for every algorithm, or "
                        "ALGO:ARGS for one (e.g. 'sac:--demo oracle --demo-episodes 150')")
    parser.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V",
                        help="env constructor kwargs of training and evaluation (Python literals)")
    parser.add_argument("--baselines", nargs="*", default=["goal", "projected", "detour"],
                        metavar="NAME", help="scripted baselines evaluated on the same held-out "
                        "episodes (default: goal projected detour)")
    parser.add_argument("--backend", default="local", help="local (default) or ray")
    parser.add_argument("--address", default=None,
                        help="Ray cluster to join (e.g. HEAD:6379, or auto); default: a local "
                        "Ray instance")
    parser.add_argument("--workers", type=arg.positive_int, default=None,
                        help="local: processes (default 1, in this process); ray: runs in flight "
                        "(default: as many as there are CPUs)")
    parser.add_argument("--reps", type=arg.positive_int, default=2000,
                        help="bootstrap replications of the intervals (default 2000)")
    parser.add_argument("--out", default="out/sweep", type=arg.output_folder,
                        help="output directory")
    parser.add_argument("--aggregate-only", action="store_true",
                        help="only regenerate runs.csv, aggregate.json/md, improvement.json, "
                        "paired.json and the figures from OUT/runs")
    parser.add_argument("--readme", default=None, metavar="PATH",
                        help="also rewrite the Learned vs scripted block of PATH (README.md) "
                        "from the outputs")
    parser.add_argument("--ship", default=None, metavar="DIR",
                        help="also copy each learned cell's best seed (model, statistics, "
                        "manifest) into DIR (agents/pretrained)")
    parser.add_argument("--quiet", action="store_true", help="no line per finished run")


def config_from_args(args: argparse.Namespace) -> Any:
    """The :class:`~drrac_gym.sweep.spec.SweepConfig` of the parsed arguments."""
    timesteps, algo_timesteps = parse_timesteps(args.timesteps)
    episodes = args.eval_episodes
    return SweepConfig(
        envs=tuple(resolve_env_id(e) for e in args.env),
        controllers=tuple(args.controller), algos=tuple(a.lower() for a in args.algo),
        seeds=parse_seeds(args.seeds), timesteps=timesteps, algo_timesteps=algo_timesteps,
        eval_episodes=episodes, eval_seed=args.eval_seed, eval_freq=args.eval_freq,
        curve_episodes=(args.curve_episodes if args.curve_episodes is not None
                        else max(min(10, episodes), 1)),
        n_envs=args.n_envs, hyperparams=tuple(args.hyperparams),
        train_args=tuple(args.train_args),
        env_kwargs=parse_env_kwargs(args.env_kwargs), baselines=tuple(args.baselines))


def run_cli(args: argparse.Namespace) -> int:
    """``drrac-gym sweep``: bad input is one line on stderr with exit code 2; exit code 1 if a
    run failed (the others ran; see runs.csv), else 0."""
    try:
        if args.aggregate_only:
            if not os.path.isdir(os.path.join(args.out, "runs")):
                print(f"drrac-gym sweep: error: --aggregate-only: no runs folder in {args.out!r}",
                      file=sys.stderr)
                return 2
            _check_publish(args)
            print(f"wrote {', '.join(aggregate(args.out, reps=args.reps) + _publish(args))}")
            return 0
        _check_publish(args)
        result = sweep(config_from_args(args), args.out, backend=args.backend,
                       workers=args.workers, address=args.address, reps=args.reps,
                       quiet=args.quiet)
        paths = result["paths"] + _publish(args)
    except DrracGymError as err:
        print(f"drrac-gym sweep: error: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
    print(f"{result['runs']} runs: {result['ran']} ran, {result['skipped']} already finished, "
          f"{len(result['failed'])} failed" + (f" ({', '.join(result['failed'])})"
                                               if result["failed"] else ""))
    print(f"wrote {', '.join(paths)}")
    return 1 if result["failed"] else 0


def _check_publish(args: argparse.Namespace) -> None:
    """Refuse a --readme without the markers or a --ship that is not a folder before any run."""
    if args.readme is not None:
        text = Path(args.readme).read_text() if os.path.isfile(args.readme) else ""
        if BEGIN not in text or END not in text:
            raise InvalidArgumentError(f"--readme: {args.readme!r} is not a file with a {BEGIN} "
                                       f"… {END} block")
    if args.ship is not None and not os.path.isdir(args.ship):
        raise InvalidArgumentError(f"--ship: {args.ship!r} is not a folder")


def _publish(args: argparse.Namespace) -> list[str]:
    paths = []
    if args.readme is not None:
        update_readme(args.readme, readme_section(args.out))
        paths.append(args.readme)
    if args.ship is not None:
        paths += ship_best_seeds(args.out, args.ship)
    return paths
