"""A small hyperparameter search with Optuna (TPE, as rl-zoo3's ``--optimize``), on validation
episodes disjoint from the sweep's held-out ones: ``python -m drrac_gym.agents.tune``.

    python -m drrac_gym.agents.tune --algo ppo --env drrac_gym/TwoLink-v1 --controller drrac \\
        --env-kwargs action_mode=projected_offset --hyperparams zero_init=True \\
        --trials 8 --timesteps 30000 --out docs/learned/tuning/ppo_TwoLink-v1_drrac

Each trial is one ``drrac-gym train`` run (:mod:`drrac_gym.agents.train`, the same seed for
every trial, so trials differ only in their hyperparameters) evaluated every ``--timesteps`` on
``--eval-episodes`` deterministic episodes from reset seeds ``--eval-seed`` … (default 200000:
not the sweep's held-out 100000 …). Its value is the mean return of the last evaluation minus
the first's (timestep 0, before any training step: with ``zero_init`` in ``action_mode=
"projected_offset"`` that is the ``projected`` baseline, so the value is the paired
improvement over it on the same episodes). Writes ``OUT/trials/<n>/`` (the runs, models
deleted), ``OUT/study.csv`` (one row per trial: its parameters, value, first and last return)
and ``OUT/best.yml``: the best trial's hyperparameters in rl-zoo3's format, keyed by the env id,
for ``drrac-gym train --conf-file`` / ``--hyperparams`` and ``drrac-gym sweep --hyperparams
ALGO:K=V`` (``zero_init`` is ``drrac-gym train``'s own key: rl-zoo3 does not read it).
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

from drrac_gym import cli_types as arg
from drrac_gym.agents.arguments import TRAINABLE_ALGOS
from drrac_gym.agents.train import main as train_main
from drrac_gym.cli_types import OneLineErrorParser
from drrac_gym.control import LAW_NAMES
from drrac_gym.evaluation import parse_env_kwargs

__all__ = ["SEARCH_SPACES", "main", "tune"]

_NET = "ortho_init=True, activation_fn=nn.ReLU, net_arch=dict(pi=[128, 128], vf=[128, 128])"


def _ppo(trial: Any) -> dict[str, Any]:
    log_std = trial.suggest_float("log_std_init", -5.5, -1.5)
    return {"learning_rate": trial.suggest_float("learning_rate", 3e-5, 1e-3, log=True),
            "gamma": trial.suggest_categorical("gamma", [0.9, 0.95, 0.98, 0.99]),
            "n_epochs": trial.suggest_categorical("n_epochs", [5, 10, 20]),
            "n_steps": trial.suggest_categorical("n_steps", [64, 128, 256]),
            "policy_kwargs": f"dict(log_std_init={log_std:.3f}, {_NET})"}


def _sac(trial: Any) -> dict[str, Any]:
    return {"learning_rate": trial.suggest_float("learning_rate", 3e-5, 1e-3, log=True),
            "gamma": trial.suggest_categorical("gamma", [0.9, 0.95, 0.98]),
            "ent_coef": trial.suggest_categorical("ent_coef", ["auto_0.1", "auto_0.01", "0.001"]),
            "tau": trial.suggest_categorical("tau", [0.005, 0.02]),
            "learning_starts": trial.suggest_categorical("learning_starts", [0, 1000])}


def _td3(trial: Any) -> dict[str, Any]:
    return {"learning_rate": trial.suggest_float("learning_rate", 3e-5, 1e-3, log=True),
            "gamma": trial.suggest_categorical("gamma", [0.9, 0.95, 0.98]),
            "policy_delay": trial.suggest_categorical("policy_delay", [2, 10, 20]),
            "noise_std": trial.suggest_categorical("noise_std", [0.1, 0.3])}


#: Per algorithm, the function that draws a trial's hyperparameters (yml entries) with Optuna.
SEARCH_SPACES: dict[str, Callable[[Any], dict[str, Any]]] = {"ppo": _ppo, "sac": _sac,
                                                              "td3": _td3}


def _returns(run_dir: str) -> tuple[float, float]:
    with open(os.path.join(run_dir, "evaluations.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    return float(rows[0]["return"]), float(rows[-1]["return"])


def _entry(key: str, value: Any) -> str:
    return f"{key}={value}"


def tune(args: argparse.Namespace) -> list[dict[str, Any]]:
    """Run the study of ``args`` (the arguments of :func:`main`); returns the rows of
    ``study.csv``."""
    import optuna  # the 'train' extra
    import yaml  # the 'train' extra

    os.makedirs(args.out, exist_ok=True)
    rows: list[dict[str, Any]] = []

    def objective(trial: Any) -> float:
        params = SEARCH_SPACES[args.algo](trial)
        run_dir = os.path.join(args.out, "trials", str(trial.number))
        argv = ["--algo", args.algo, "--env", args.env, "--controller", args.controller,
                "--seed", str(args.seed), "--timesteps", str(args.timesteps),
                "--eval-freq", str(args.timesteps), "--eval-episodes", str(args.eval_episodes),
                "--eval-seed", str(args.eval_seed), "--final-eval-episodes", "0",
                "--checkpoint-freq", "0", "--no-progress", "--out", run_dir,
                "--env-kwargs", *args.env_kwargs,
                "--hyperparams", *args.hyperparams, *(_entry(k, v) for k, v in params.items())]
        if args.n_envs is not None:
            argv += ["--n-envs", str(args.n_envs)]
        if train_main(argv) != 0:
            raise optuna.TrialPruned(f"trial {trial.number}: training refused its arguments")
        for name in ("model.zip", "best_model.zip", "model_vecnormalize.pkl",
                     "best_model_vecnormalize.pkl"):
            if os.path.exists(os.path.join(run_dir, name)):
                os.remove(os.path.join(run_dir, name))
        first, last = _returns(run_dir)
        rows.append({"trial": trial.number, **trial.params, "value": last - first,
                     "first_return": first, "last_return": last, "yml": params})
        return last - first

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="maximize",
                                sampler=optuna.samplers.TPESampler(seed=args.seed))
    study.optimize(objective, n_trials=args.trials)
    columns = list(dict.fromkeys(k for r in rows for k in r if k != "yml"))
    with open(os.path.join(args.out, "study.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        writer.writerows({k: r.get(k) for k in columns} for r in rows)
    best = max(rows, key=lambda r: r["value"])
    with open(os.path.join(args.out, "best.yml"), "w") as f:
        f.write(f"# Best of {len(rows)} Optuna trials (value {best['value']:+.4f}: the return "
                f"gained over the untrained policy on {args.eval_episodes} validation episodes, "
                f"reset seeds {args.eval_seed}...); python -m drrac_gym.agents.tune "
                f"{' '.join(args.argv)}\n")
        yaml.safe_dump({args.env: {"n_timesteps": args.timesteps, **best["yml"],
                                   **parse_env_kwargs(args.hyperparams)}},
                       f, sort_keys=False)
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    parser = OneLineErrorParser(prog="python -m drrac_gym.agents.tune",
                                description=__doc__.split("\n")[0])
    parser.add_argument("--algo", default="ppo", type=arg.one_of("algorithm", TRAINABLE_ALGOS))
    parser.add_argument("--env", default="drrac_gym/TwoLink-v1", type=arg.env_id)
    parser.add_argument("--controller", default="drrac", choices=LAW_NAMES)
    parser.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V")
    parser.add_argument("--hyperparams", nargs="*", default=[], metavar="K=V",
                        help="fixed yml entries of every trial")
    parser.add_argument("--n-envs", type=arg.positive_int, default=None)
    parser.add_argument("--trials", type=arg.positive_int, default=8)
    parser.add_argument("--timesteps", type=arg.positive_int, default=30_000)
    parser.add_argument("--eval-episodes", type=arg.positive_int, default=50)
    parser.add_argument("--eval-seed", type=arg.non_negative_int, default=200_000)
    parser.add_argument("--seed", type=arg.non_negative_int, default=0)
    parser.add_argument("--out", default="out/tune", type=arg.output_folder)
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    for row in tune(args):
        print(f"trial {row['trial']}: {row['value']:+.4f} ({row['yml']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
