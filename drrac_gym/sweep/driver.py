"""Running a sweep: :func:`validate` (bad input as one-line :class:`SweepError` s, before any run
starts) and :func:`sweep` (the runs not finished yet, on a backend, then the outputs)."""

from __future__ import annotations

import json
import os
import sys
from dataclasses import asdict
from typing import Any

import gymnasium as gym

import drrac_gym
from drrac_gym import validation as check
from drrac_gym.agents.arguments import TRAINABLE_ALGOS
from drrac_gym.agents.train import TrainingError, load_hyperparams
from drrac_gym.baselines import BASELINES
from drrac_gym.control import LAW_NAMES
from drrac_gym.errors import MissingExtraError
from drrac_gym.evaluation import EvaluationError, parse_env_kwargs
from drrac_gym.sweep.backends import BACKENDS, require_ray, run_local, run_ray
from drrac_gym.sweep.report import aggregate
from drrac_gym.sweep.run import train_parser
from drrac_gym.sweep.spec import (
    RunSpec,
    SweepConfig,
    SweepError,
    check_existing,
    expand,
    hyperparams_for,
    read_result,
    result_path,
    train_args_for,
)
from drrac_gym.sweep.store import store_payload

__all__ = ["resolve_env_id", "sweep", "validate"]


def resolve_env_id(name: str) -> str:
    """A registered env id, also from its name without the namespace (``TwoLink-v1``)."""
    for env_id in (name, f"drrac_gym/{name}"):
        if env_id in gym.registry:
            return env_id
    raise SweepError(f"unknown env id {name!r}; allowed: {', '.join(drrac_gym.ENV_SPECS)}")


def _require_extras() -> None:
    """:class:`~drrac_gym.errors.MissingExtraError` unless the ``train`` extra (the runs) and
    rliable (the statistics, ``sweep`` extra) import."""
    try:  # the 'train' extra
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
        import yaml  # noqa: F401
    except ImportError as err:
        raise MissingExtraError("train", "drrac-gym sweep", err.name) from None
    try:  # the 'sweep' extra
        import rliable  # noqa: F401
    except ImportError as err:
        raise MissingExtraError("sweep", "drrac-gym sweep", err.name) from None


def validate(config: SweepConfig) -> None:
    """:class:`SweepError` (one line) for an unknown env, controller, algorithm or baseline, a bad
    count, seed, hyperparameter or env kwarg; :class:`~drrac_gym.errors.MissingExtraError`
    without the ``train`` or ``sweep`` extra. The hyperparameters of every (algorithm, env) are
    looked up in the shipped yml here, and every (env, controller) is built once with the env
    kwargs."""
    _require_extras()
    for name, values, allowed in (("--controller", config.controllers, LAW_NAMES),
                                  ("--algo", config.algos, TRAINABLE_ALGOS),
                                  ("--baselines", config.baselines, tuple(BASELINES))):
        for value in values:
            if value not in allowed:
                raise SweepError(f"{name}: unknown {value!r}; allowed: {', '.join(allowed)}")
        if len(set(values)) != len(values):
            raise SweepError(f"{name}: given twice: {' '.join(values)}")
    for name in ("envs", "controllers"):
        if not getattr(config, name):
            raise SweepError(f"--{name.removesuffix('s')}: none given")
    if not (config.algos or config.baselines):
        raise SweepError("nothing to run: give --algo or --baselines")
    for name in ("timesteps", "eval_episodes", "curve_episodes", "n_envs"):
        check.positive_int(f"--{name.replace('_', '-')}", getattr(config, name))
    if config.eval_freq is not None:
        check.frequency("--eval-freq", config.eval_freq)
    for algo, steps in config.algo_timesteps:
        if algo not in config.algos:
            raise SweepError(f"--timesteps {algo}:{steps}: {algo!r} is not trained; --algo: "
                             f"{' '.join(config.algos) or 'none'}")
        check.positive_int(f"--timesteps {algo}", steps)
    check.non_negative_int("--eval-seed", config.eval_seed)
    if config.curve_episodes > config.eval_episodes:
        raise SweepError(f"--curve-episodes {config.curve_episodes} is more than --eval-episodes "
                         f"{config.eval_episodes} (the curve uses the first held-out episodes)")
    for item in config.hyperparams:
        head, sep, _ = item.partition(":")
        if sep and head.isidentifier() and "=" not in head and head.lower() not in TRAINABLE_ALGOS:
            raise SweepError(f"--hyperparams {item!r}: unknown algorithm {head!r}; allowed: "
                             f"{', '.join(TRAINABLE_ALGOS)}")
    for algo in config.algos:
        train_parser().parse_args(list(train_args_for(config.train_args, algo)))
    for env in config.envs:
        for algo in config.algos:
            try:
                overrides = parse_env_kwargs(hyperparams_for(config.hyperparams, algo))
                load_hyperparams(algo, env, None, overrides)
            except (TrainingError, EvaluationError) as err:
                raise SweepError(str(err).replace("--env-kwargs", "--hyperparams")) from None
        if "controller" in config.env_kwargs:
            raise SweepError("--env-kwargs: give the controller with --controller")
        for controller in config.controllers:
            try:
                gym.make(env, controller=controller, **config.env_kwargs).close()
            except (TypeError, ValueError) as err:
                raise SweepError(f"--env-kwargs: {' '.join(str(err).split())}") from None


def _pending(out: str, runs: list[RunSpec]) -> list[RunSpec]:
    """The runs without a finished result (a failed one is run again)."""
    done = [(read_result(result_path(out, s)) or {}).get("status") == "ok" for s in runs]
    return [s for s, d in zip(runs, done, strict=True) if not d]


def _record_invocation(out: str, invocation: dict[str, Any]) -> None:
    """Append ``invocation`` to ``out/sweep.json``'s ``invocations`` (the sweeps that wrote into
    ``out``, in order; a repeat of the last one is not added again)."""
    path = os.path.join(out, "sweep.json")
    invocation = json.loads(json.dumps(invocation, default=repr))
    try:
        with open(path) as f:
            stored = json.load(f)
    except (OSError, ValueError):
        stored = {}
    invocations = (stored.get("invocations", [stored] if "config" in stored else [])
                   if isinstance(stored, dict) else [])
    if not invocations or invocations[-1] != invocation:
        invocations.append(invocation)
    with open(path, "w") as f:
        json.dump({"invocations": invocations}, f, indent=1)
        f.write("\n")


def sweep(config: SweepConfig, out: str, backend: str = "local", workers: int | None = None,
          address: str | None = None, reps: int = 2000, quiet: bool = False) -> dict[str, Any]:
    """Validate ``config``, run its runs that ``out`` does not hold finished yet on ``backend``
    (``workers``: processes, or Ray tasks in flight; ``address``: a Ray cluster), storing each as
    it ends, then regenerate the outputs (:func:`~drrac_gym.sweep.report.aggregate`, ``reps``
    bootstrap replications). Returns ``{"runs", "ran", "skipped", "failed", "paths"}``: counts
    and the output files."""
    if backend not in BACKENDS:
        raise SweepError(f"--backend: unknown {backend!r}; allowed: {', '.join(BACKENDS)}")
    if workers is not None:
        check.positive_int("--workers", workers)
    if address is not None and backend != "ray":
        raise SweepError("--address joins a Ray cluster: give --backend ray")
    check.positive_int("--reps", reps)
    if backend == "ray":
        require_ray()
    validate(config)
    runs = expand(config)
    if os.path.exists(out) and not os.path.isdir(out):
        raise SweepError(f"--out {out!r} is a file, not a directory")
    check_existing(out, runs)
    todo = _pending(out, runs)
    os.makedirs(out, exist_ok=True)
    _record_invocation(out, {"config": asdict(config), "backend": backend, "workers": workers,
                             "address": address})
    failed: list[str] = []
    done = len(runs) - len(todo)

    def on_done(spec: RunSpec, payload: dict[str, Any]) -> None:
        nonlocal done
        store_payload(out, spec, payload)
        done += 1
        if payload["status"] != "ok":
            failed.append(spec.key)
        if not quiet:
            status = "ok" if payload["status"] == "ok" else f"FAILED: {payload['error']}"
            print(f"[{done}/{len(runs)}] {spec.key}: {status} ({payload.get('wall_s')} s)",
                  file=sys.stderr, flush=True)

    if backend == "ray":
        run_ray(todo, on_done, workers=workers, address=address)
    else:
        run_local(todo, on_done, workers=workers or 1)
    paths = aggregate(out, reps=reps)
    return {"runs": len(runs), "ran": len(todo), "skipped": len(runs) - len(todo),
            "failed": failed, "paths": paths}
