"""Train PPO, SAC or TD3 (Stable-Baselines3) on a drrac_gym env: ``drrac-gym train`` and
``python -m drrac_gym.agents.train`` (same code, same arguments).

    drrac-gym train --algo sac --env drrac_gym/TwoLink-v0 --controller darac --seed 0 \\
        --out out/train/sac_darac

Hyperparameters come from ``agents/hyperparams/<algo>.yml`` (or ``--conf-file``), in rl-zoo3's
format: a mapping from env id to the algorithm's keyword arguments plus rl-zoo3's own keys
``n_timesteps``, ``policy``, ``n_envs``, ``normalize`` (bool, or a string ``"dict(norm_obs=...,
norm_reward=...)"``: wrap the env in ``VecNormalize``), ``policy_kwargs`` and
``replay_buffer_kwargs`` (strings such as ``"dict(net_arch=[128, 128])"``), ``learning_rate``
(a number or ``"lin_<x>"``, linearly decayed to 0), ``noise_type`` (``"normal"`` or
``"ornstein-uhlenbeck"``) with ``noise_std`` for the off-policy action noise, and
``replay_buffer_class`` (``"HerReplayBuffer"``; the env then needs ``obs_mode="dict"``). The same
file works with ``python -m rl_zoo3.train --algo sac --env drrac_gym/TwoLink-v0 --gym-packages
drrac_gym --conf-file agents/hyperparams/sac.yml``. ``--hyperparams K=V`` overrides entries.

Outputs in ``--out``: ``model.zip`` (and ``model_vecnormalize.pkl`` with ``normalize``),
``best_model.zip`` (highest mean evaluation return), ``checkpoints/``, ``evaluations.csv`` (one
row per evaluation: timesteps, wall time, mean return and the mean of every episode metric of
:class:`~drrac_gym.wrappers.EpisodeMetrics`), TensorBoard logs in ``tb/`` (the same values under
``eval/``, plus SB3's own), and ``manifest.json``: env id, env kwargs, algorithm, hyperparameters,
seed, timesteps, wall time, git commit, package versions and the final evaluation row
(``--final-eval-episodes`` paired episodes from reset seeds ``--eval-seed`` …, the statistics of
``drrac-gym evaluate``). ``--save-as PATH.zip`` also copies the model to PATH.zip, the manifest
to PATH.json and the ``VecNormalize`` statistics to PATH_vecnormalize.pkl (how
``agents/pretrained/`` is filled; ``drrac-gym evaluate`` finds the statistics there).

``--demo BASELINE`` (SAC, TD3; one env) warm-starts the agent from a scripted baseline of
:mod:`drrac_gym.baselines` when training starts: ``--demo-episodes`` noisy episodes of it in the
replay buffer, ``--bc-steps`` of behaviour cloning of the actor, ``--critic-warmup-steps`` of
critic training with the actor frozen (:mod:`drrac_gym.agents.demonstrations`).

Evaluation episodes are deterministic (``predict(deterministic=True)``) on a separate env from
reset seeds ``eval_seed + i``, so every evaluation during training sees the same episodes; the
first is at timestep 0, before any training step (after the warm start with ``--demo``).
"""

from __future__ import annotations

import argparse
import csv
import inspect
import json
import os
import shutil
import subprocess
import sys
import time
import types
import typing
from collections.abc import Callable, Sequence
from importlib.metadata import PackageNotFoundError, version
from typing import Any

import gymnasium as gym
import numpy as np
from drrac_gym.agents import HYPERPARAMS_DIR
from drrac_gym.agents.arguments import TRAINABLE_ALGOS, add_arguments
from drrac_gym.agents.residual import zero_action_head
from drrac_gym.agents.demonstrations import DEMONSTRATORS, make_demonstration_start

import drrac_gym
from drrac_gym import validation as check
from drrac_gym.cli_types import OneLineErrorParser
from drrac_gym.errors import DrracGymError, InvalidArgumentError, MissingExtraError
from drrac_gym.evaluation import (
    EvalConfig,
    EvaluationError,
    NormalizedPolicy,
    evaluate,
    parse_env_kwargs,
    run_episode,
    summarize,
)
from drrac_gym.evaluation.episode import gym_make
from drrac_gym.wrappers import EpisodeMetrics

#: rl-zoo3 keys this trainer understands besides the algorithm's own keyword arguments, and
#: drrac-gym's own ``zero_init`` (the action head at zero: :mod:`drrac_gym.agents.residual`).
ZOO_KEYS = ("n_timesteps", "policy", "n_envs", "normalize", "noise_type", "noise_std",
            "zero_init")
#: rl-zoo3 keys it does not support (they raise, instead of being silently ignored).
UNSUPPORTED_ZOO_KEYS = ("env_wrapper", "frame_stack", "callback", "vec_env_wrapper",
                        "normalize_kwargs", "policy_delay_steps")
#: Keyword arguments given as Python expressions (strings) in the yml, as rl-zoo3 allows.
EXPRESSION_KEYS = ("policy_kwargs", "replay_buffer_kwargs", "normalize")


class TrainingError(InvalidArgumentError):
    """Bad user input (unknown algorithm, env id, hyperparameter ...): a one-line message."""


# ----------------------------------------------------------------------------- hyperparameters


def _expression(key: str, value: Any) -> Any:
    """A yml value written as a Python expression (``"dict(net_arch=[64, 64])"``), evaluated with
    only ``dict`` and ``torch.nn`` (as ``nn``) in scope."""
    if not isinstance(value, str):
        return value
    import torch  # the 'train' extra

    try:
        return eval(value, {"__builtins__": {}}, {"dict": dict, "nn": torch.nn})
    except Exception as err:  # noqa: BLE001 (any error in the user's expression)
        raise TrainingError(f"hyperparameter {key}: cannot evaluate {value!r} ({err})") from None


def _linear_schedule(initial: float):
    def schedule(progress_remaining: float) -> float:
        return progress_remaining * initial

    return schedule


def load_hyperparams(algo: str, env_id: str, conf_file: str | None = None,
                     overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """The yml entry of ``env_id`` for ``algo`` (``agents/hyperparams/<algo>.yml`` unless
    ``conf_file``), with ``overrides`` applied; values as written (strings not evaluated)."""
    import yaml  # the 'train' extra

    path = conf_file or os.path.join(HYPERPARAMS_DIR, f"{algo}.yml")
    try:
        with open(path) as f:
            table = yaml.safe_load(f) or {}
    except OSError as err:
        raise TrainingError(f"--conf-file: cannot read {path!r} ({err.strerror})") from None
    except (yaml.YAMLError, UnicodeDecodeError):
        table = None
    if not isinstance(table, dict) or not all(isinstance(v, dict) for v in table.values()):
        raise TrainingError(f"--conf-file: {path!r} is no rl-zoo3 hyperparameter file (a YAML "
                            "mapping from env id to hyperparameters)")
    if env_id not in table:
        raise TrainingError(
            f"no {algo} hyperparameters for {env_id!r} in {path}; it has: {', '.join(table)}"
        )
    params = dict(table[env_id])
    params.update(overrides or {})
    bad = sorted(set(params) & set(UNSUPPORTED_ZOO_KEYS))
    if bad:
        raise TrainingError(f"hyperparameter(s) {bad} are rl-zoo3 features this trainer lacks")
    return params


def algorithm_kwargs(algo: str, params: dict[str, Any], action_dim: int) -> dict[str, Any]:
    """The algorithm's constructor keyword arguments from the yml entry (rl-zoo3 semantics)."""
    import stable_baselines3 as sb3  # the 'train' extra
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    kwargs = {k: v for k, v in params.items() if k not in ZOO_KEYS}
    for key in ("policy_kwargs", "replay_buffer_kwargs"):
        if key in kwargs:
            kwargs[key] = _expression(key, kwargs[key])
    lr = kwargs.get("learning_rate")
    if isinstance(lr, str):
        if not lr.startswith("lin_"):
            raise TrainingError(f"learning_rate must be a number or 'lin_<x>', got {lr!r}")
        kwargs["learning_rate"] = _linear_schedule(float(lr[4:]))
    if "replay_buffer_class" in kwargs:
        name = kwargs["replay_buffer_class"]
        if not hasattr(sb3, name):
            raise TrainingError(f"unknown replay_buffer_class {name!r} (e.g. HerReplayBuffer)")
        kwargs["replay_buffer_class"] = getattr(sb3, name)
    noise = params.get("noise_type")
    if noise is not None:
        if algo == "ppo":
            raise TrainingError("noise_type applies to off-policy algorithms (sac, td3) only")
        std = float(params.get("noise_std", 0.1))
        classes = {"normal": NormalActionNoise, "ornstein-uhlenbeck": OrnsteinUhlenbeckActionNoise}
        if noise not in classes:
            raise TrainingError(f"noise_type must be one of {', '.join(classes)}, got {noise!r}")
        kwargs["action_noise"] = classes[noise](np.zeros(action_dim), std * np.ones(action_dim))
    return kwargs


# ----------------------------------------------------------------------------- evaluation


def _metric_means(rows: Sequence[dict[str, Any]]) -> dict[str, float | None]:
    """Mean over episodes of every entry of the rows but the goal's coordinates; None values are
    left out, and a metric that is None in every episode (e.g. ``settling_time``) is None."""
    means: dict[str, float | None] = {}
    for key in rows[0]:
        if not key.startswith("goal_"):
            values = [float(r[key]) for r in rows if r.get(key) is not None]
            means[key] = float(np.mean(values)) if values else None
    return means


def make_eval_callback(env_id: str, env_kwargs: dict[str, Any], out_dir: str, eval_freq: int,
                       episodes: int, seed: int):
    """An SB3 callback that every ``eval_freq`` timesteps runs ``episodes`` deterministic episodes
    (reset seeds ``seed + i``) under :class:`~drrac_gym.wrappers.EpisodeMetrics`, logs the mean
    return and metrics under ``eval/``, appends them to ``evaluations.csv`` and keeps
    ``best_model.zip``."""
    from stable_baselines3.common.callbacks import BaseCallback  # the 'train' extra

    class MetricsEvalCallback(BaseCallback):
        def _init_callback(self) -> None:
            self.env = EpisodeMetrics(gym_make(env_id, **env_kwargs))
            self.last, self.best, self.best_timesteps, self.start = 0, -np.inf, None, time.time()
            self.csv_path = os.path.join(out_dir, "evaluations.csv")
            self.rows: list[dict[str, Any]] = []

        def _on_training_start(self) -> None:
            self.evaluate()

        def _on_step(self) -> bool:
            if self.num_timesteps - self.last >= eval_freq:
                self.last = self.num_timesteps
                self.evaluate()
            return True

        def _on_training_end(self) -> None:
            if self.num_timesteps != self.last:
                self.evaluate()
            self.env.close()

        def evaluate(self) -> None:
            vn = self.model.get_vec_normalize_env()
            policy = self.model if vn is None else NormalizedPolicy(self.model, vn)
            episodes_rows = [run_episode(self.env, policy, seed + i) for i in range(episodes)]
            means = _metric_means(episodes_rows)
            for key, value in means.items():
                if value is not None:
                    self.logger.record(f"eval/{key}", value)
            self.logger.dump(self.num_timesteps)
            row = {"timesteps": self.num_timesteps,
                   "wall_time_s": round(time.time() - self.start, 1), **means}
            self.rows.append(row)
            with open(self.csv_path, "w", newline="") as f:
                writer = csv.DictWriter(f, fieldnames=list(row))
                writer.writeheader()
                writer.writerows(self.rows)
            if means["return"] > self.best:
                self.best, self.best_timesteps = means["return"], self.num_timesteps
                self.model.save(os.path.join(out_dir, "best_model.zip"))
                if vn is not None:
                    vn.save(os.path.join(out_dir, "best_model_vecnormalize.pkl"))

    return MetricsEvalCallback()


def make_wall_time_stop(minutes: float):
    """An SB3 callback that ends training after ``minutes`` of wall time (the manifest then
    records the timesteps reached; retrain with ``--timesteps`` that number)."""
    from stable_baselines3.common.callbacks import BaseCallback  # the 'train' extra

    class StopOnWallTime(BaseCallback):
        def _on_training_start(self) -> None:
            self.deadline = time.time() + 60.0 * minutes

        def _on_step(self) -> bool:
            return time.time() < self.deadline

    return StopOnWallTime()


# ----------------------------------------------------------------------------- provenance


def _git_commit() -> dict[str, Any]:
    """HEAD of the checkout this file is in, whether tracked files differ from it, and which."""
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                                text=True, check=True).stdout.strip()
        changed = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                 cwd=here, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return {"commit": None, "dirty": None}
    files = [line[3:] for line in changed.splitlines() if line.strip()]
    return {"commit": commit, "dirty": bool(files), "changed_files": files}


def _versions() -> dict[str, str]:
    out = {}
    for name in ("drrac-gym", "stable-baselines3", "torch", "gymnasium", "mujoco", "numpy"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            continue
    return out


def final_evaluation(model_path: str, env_id: str, controller: str, env_kwargs: dict[str, Any],
                     algo: str, episodes: int, seed: int) -> dict[str, Any]:
    """The ``drrac-gym evaluate`` statistics (n, mean, 95 % interval per metric) of the saved
    model over ``episodes`` paired episodes from reset seed ``seed``."""
    config = EvalConfig(env_id=env_id, controllers=(controller,), policies=(model_path,),
                        episodes=episodes, seed=seed, env_kwargs=env_kwargs, algo=algo)
    stats = summarize(evaluate(config))
    return {rec["metric"]: {k: rec[k] for k in ("n", "mean", "ci_low", "ci_high")}
            for rec in stats["summary"]}


# ----------------------------------------------------------------------------- training


def _accepts(annotation: Any, value: Any) -> bool:
    """Whether ``value`` can be of the type ``annotation`` (a parameter's annotation): plain
    classes by ``isinstance`` (an int for a float, never a bool for a number), generics by their
    origin, callables by ``callable``; anything else is taken on trust."""
    if annotation is inspect.Parameter.empty or annotation is Any:
        return True
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        return any(_accepts(member, value) for member in typing.get_args(annotation))
    if origin is not None:
        return callable(value) if origin is Callable else isinstance(value, origin)
    if annotation is type(None):
        return value is None
    if annotation in (int, float) and isinstance(value, bool):
        return False
    if annotation is float:
        return isinstance(value, (int, float))
    if isinstance(annotation, type) and annotation.__module__ == "builtins":
        return isinstance(value, annotation)
    return True


def check_hyperparams(algo: str, params: dict[str, Any], overrides: dict[str, Any]) -> None:
    """:class:`TrainingError` for a key of ``params`` that is neither a keyword argument of the
    algorithm's class nor an rl-zoo3 key this trainer reads (with the closest name), and for a
    value of ``overrides`` (``--hyperparams``) of a type the algorithm's signature refuses."""
    import stable_baselines3 as sb3  # the 'train' extra

    cls = getattr(sb3, algo.upper())
    signature = inspect.signature(cls.__init__).parameters
    allowed = [k for k in check.keyword_arguments(cls) if k not in ("self", "policy", "env")]
    allowed += [k for k in ZOO_KEYS if k not in allowed] + ["replay_buffer_class"]
    unknown = [key for key in params if key not in allowed]
    if unknown:
        raise TrainingError(
            f"--hyperparams: unknown {algo} hyperparameter(s) "
            f"{check.unknown_names(unknown, allowed)}; allowed: {', '.join(sorted(allowed))}"
        )
    for key, value in overrides.items():
        if key in (*EXPRESSION_KEYS, "replay_buffer_class") or key not in signature or (
                key == "learning_rate" and isinstance(value, str)):  # names the trainer converts
            continue
        annotation = signature[key].annotation
        if not _accepts(annotation, value):
            shown = getattr(annotation, "__name__", None) or str(annotation).replace("typing.", "")
            raise TrainingError(
                f"--hyperparams {key}={value!r}: {cls.__name__} takes {key} of type {shown}"
            )


def _check_can_learn(algo: str, params: dict[str, Any], timesteps: int) -> None:
    """A warning on stderr when an off-policy run ends before its first gradient step."""
    import stable_baselines3 as sb3  # the 'train' extra

    if algo == "ppo":
        return
    default = inspect.signature(getattr(sb3, algo.upper()).__init__).parameters["learning_starts"]
    starts = params.get("learning_starts", default.default)
    if isinstance(starts, int) and timesteps <= starts:
        print(f"drrac-gym train: warning: --timesteps {timesteps} <= learning_starts {starts}: "
              "this run takes no gradient step (raise --timesteps, or lower it with "
              "--hyperparams learning_starts=...)", file=sys.stderr)


def train(args: argparse.Namespace) -> dict[str, Any]:
    """Train as the parsed arguments say; returns the manifest (also written to the out dir).
    Every argument and hyperparameter is checked, and the model built, before anything is
    written."""
    import stable_baselines3 as sb3  # the 'train' extra
    import torch
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.vec_env import VecNormalize

    algo = args.algo.lower()
    if algo not in TRAINABLE_ALGOS:
        raise TrainingError(
            f"unknown algorithm {args.algo!r}; allowed: {', '.join(TRAINABLE_ALGOS)}"
        )
    if args.env not in gym.registry:
        raise TrainingError(f"unknown env id {args.env!r}; allowed: {', '.join(drrac_gym.ENV_SPECS)}")
    env_kwargs = parse_json_or_pairs("--env-kwargs", args.env_kwargs)
    if "controller" in env_kwargs:
        raise TrainingError("--env-kwargs: give the controller with --controller")
    env_kwargs = {"controller": args.controller, **env_kwargs}
    try:
        gym_make(args.env, **env_kwargs).close()
    except (TypeError, ValueError) as err:
        raise TrainingError(f"--env-kwargs: {' '.join(str(err).split())}") from None
    overrides = parse_json_or_pairs("--hyperparams", args.hyperparams)
    params = load_hyperparams(algo, args.env, args.conf_file, overrides)
    check_hyperparams(algo, params, overrides)
    timesteps = check.positive_int("--timesteps", int(float(
        args.timesteps if args.timesteps is not None else params["n_timesteps"])))
    n_envs = check.positive_int("--n-envs", int(
        args.n_envs if args.n_envs is not None else params.get("n_envs", 1)))
    eval_freq = check.frequency("--eval-freq", args.eval_freq)
    if args.keep == "best" and eval_freq == 0:
        raise TrainingError("--keep best needs evaluations: give --eval-freq > 0")
    if args.demo is not None:
        _check_demo_args(args, algo, n_envs)
    vec_threads = getattr(args, "vec_threads", None)
    if vec_threads is not None:
        check.positive_int("--vec-threads", vec_threads)
    _check_can_learn(algo, params, timesteps)
    if not isinstance(params.get("zero_init", False), bool):
        raise TrainingError(f"hyperparameter zero_init must be True or False, "
                            f"got {params['zero_init']!r}")

    git = _git_commit()  # at the start: the code this run executes
    torch.set_num_threads(check.positive_int("--threads", args.threads))
    vec_env = _training_envs(args.env, env_kwargs, n_envs, args.seed, vec_threads)
    normalize = _expression("normalize", params.get("normalize", False))
    if normalize:
        vec_env = VecNormalize(vec_env, **(normalize if isinstance(normalize, dict) else {}),
                               gamma=params.get("gamma", 0.99))
    action_dim = int(np.prod(vec_env.action_space.shape))
    kwargs = algorithm_kwargs(algo, params, action_dim)
    tb_dir = os.path.join(args.out, "tb") if _has_tensorboard() else None
    try:
        model = getattr(sb3, algo.upper())(params.get("policy", "MlpPolicy"), vec_env,
                                           seed=args.seed, device="cpu", verbose=args.verbose,
                                           tensorboard_log=tb_dir, **kwargs)
    except (TypeError, ValueError, AssertionError) as err:  # SB3's own checks of the values
        vec_env.close()
        raise TrainingError(f"--hyperparams: {algo.upper()} refuses them "
                            f"({' '.join(str(err).split()) or type(err).__name__})") from None
    if params.get("zero_init", False):
        zero_action_head(model)
    os.makedirs(args.out, exist_ok=True)
    callbacks = []
    evaluation = None
    if eval_freq > 0:
        evaluation = make_eval_callback(args.env, env_kwargs, args.out, eval_freq,
                                        args.eval_episodes, args.eval_seed)
        callbacks.append(evaluation)
    if args.demo is not None:
        callbacks.insert(0, make_demonstration_start(
            args.env, env_kwargs, args.demo, margin=args.demo_margin, episodes=args.demo_episodes,
            noise=args.demo_noise, bc_steps=args.bc_steps, critic_steps=args.critic_warmup_steps,
            bc_per_rollout=args.bc_per_rollout, seed=args.demo_seed, cache=args.demo_cache))
    if args.checkpoint_freq > 0:
        callbacks.append(CheckpointCallback(
            max(args.checkpoint_freq // n_envs, 1), os.path.join(args.out, "checkpoints"),
            name_prefix=algo, save_vecnormalize=bool(normalize)))
    if args.max_minutes is not None:
        callbacks.append(make_wall_time_stop(args.max_minutes))
    start = time.time()
    model.learn(timesteps, callback=CallbackList(callbacks), progress_bar=args.progress,
                tb_log_name=algo)
    wall = time.time() - start
    model_path = os.path.join(args.out, "model.zip")
    model.save(model_path)
    if normalize:
        vec_env.save(os.path.join(args.out, "model_vecnormalize.pkl"))
    vec_env.close()
    kept = {"model": "model.zip", "timesteps": int(model.num_timesteps)}
    if args.keep == "best":
        model_path = os.path.join(args.out, "best_model.zip")
        kept = {"model": "best_model.zip", "timesteps": evaluation.best_timesteps,
                "selected_by": f"mean return of the {args.eval_episodes} evaluation episodes"}
    stats_path = model_path.removesuffix(".zip") + "_vecnormalize.pkl"

    manifest: dict[str, Any] = {
        "env_id": args.env, "env_kwargs": env_kwargs, "algorithm": algo.upper(),
        "hyperparameters": params, "seed": args.seed, "timesteps": int(model.num_timesteps),
        "n_envs": n_envs, "wall_time_s": round(wall, 1), "git": git,
        "kept": kept, "versions": _versions(),
        "command": "drrac-gym train " + " ".join(_command_args(args)),
    }
    if args.final_eval_episodes > 0:
        manifest["evaluation"] = {
            "episodes": args.final_eval_episodes, "seed": args.eval_seed,
            "summary": final_evaluation(model_path, args.env, args.controller,
                                        {k: v for k, v in env_kwargs.items() if k != "controller"},
                                        algo, args.final_eval_episodes, args.eval_seed),
        }
    with open(os.path.join(args.out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=2, default=str)
        f.write("\n")
    if args.save_as:
        stem = args.save_as.removesuffix(".zip")
        os.makedirs(os.path.dirname(stem) or ".", exist_ok=True)
        shutil.copyfile(model_path, stem + ".zip")
        shutil.copyfile(os.path.join(args.out, "manifest.json"), stem + ".json")
        if normalize:
            shutil.copyfile(stats_path, stem + "_vecnormalize.pkl")
    return manifest


def _check_demo_args(args: argparse.Namespace, algo: str, n_envs: int) -> None:
    if algo == "ppo":
        raise TrainingError("--demo needs a replay buffer: algorithm sac or td3")
    if n_envs != 1:
        raise TrainingError(f"--demo fills the replay buffer of one env; got --n-envs {n_envs}")
    if args.demo not in DEMONSTRATORS:
        raise TrainingError(f"--demo: unknown demonstrator {args.demo!r}; allowed: "
                            f"{', '.join(DEMONSTRATORS)}")
    check.positive_int("--demo-episodes", args.demo_episodes)
    for name in ("bc_steps", "critic_warmup_steps", "bc_per_rollout"):
        check.non_negative_int(f"--{name.replace('_', '-')}", getattr(args, name))
    if args.demo_margin is not None:
        check.positive("--demo-margin", args.demo_margin, allow_zero=True)
    check.positive("--demo-noise", args.demo_noise, allow_zero=True)


def _training_envs(env_id: str, env_kwargs: dict[str, Any], n_envs: int, seed: int,
                   threads: int | None = None) -> Any:
    """The SB3 ``VecEnv`` of ``n_envs`` envs seeded seed + i: ``DummyVecEnv`` over one env, the
    batched vector env (:class:`drrac_gym.vector.SB3VecEnv`, N arms in this process, its physics
    on ``threads`` threads, None: the cores available) for more."""
    from stable_baselines3.common.env_util import make_vec_env  # the 'train' extra
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    from drrac_gym.vector import SB3VecEnv  # an SB3 VecEnv: the 'train' extra

    if n_envs == 1:
        return make_vec_env(_make_env, n_envs=1, seed=seed, vec_env_cls=DummyVecEnv,
                            env_kwargs={"env_id": env_id, **env_kwargs})
    batched = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point",
                           autoreset_mode=gym.vector.AutoresetMode.SAME_STEP, num_threads=threads,
                           **env_kwargs)
    vec_env = VecMonitor(SB3VecEnv(batched))
    vec_env.seed(seed)
    return vec_env


def _make_env(env_id: str, **kwargs: Any) -> Any:
    """``gym.make`` (a module-level function, so that SB3 can pickle it)."""
    return gym_make(env_id, **kwargs)


def _has_tensorboard() -> bool:
    try:
        import tensorboard  # noqa: F401  (the 'train' extra)
    except ImportError:
        return False
    return True


def _command_args(args: argparse.Namespace) -> list[str]:
    """The arguments that reproduce this run (algorithm, env, controller, kwargs, seed, ...)."""
    out = ["--algo", args.algo, "--env", args.env, "--controller", args.controller,
           "--seed", str(args.seed)]
    if args.env_kwargs:
        out += ["--env-kwargs", *[f"'{a}'" for a in args.env_kwargs]]
    for flag, value in (("--timesteps", args.timesteps), ("--n-envs", args.n_envs),
                        ("--conf-file", args.conf_file), ("--max-minutes", args.max_minutes)):
        if value is not None:
            out += [flag, str(value)]
    if args.hyperparams:
        out += ["--hyperparams", *[f"'{a}'" for a in args.hyperparams]]
    if args.demo is not None:
        for flag, value in (("--demo", args.demo), ("--demo-margin", args.demo_margin),
                            ("--demo-episodes", args.demo_episodes),
                            ("--demo-noise", args.demo_noise), ("--demo-seed", args.demo_seed),
                            ("--bc-steps", args.bc_steps),
                            ("--critic-warmup-steps", args.critic_warmup_steps),
                            ("--bc-per-rollout", args.bc_per_rollout)):
            if value is not None:
                out += [flag, str(value)]
    out += ["--eval-freq", str(args.eval_freq), "--eval-episodes", str(args.eval_episodes),
            "--keep", args.keep]
    return out


def parse_json_or_pairs(name: str, items: Sequence[str] | None) -> dict[str, Any]:
    """``--env-kwargs``: one JSON object (``'{"max_speed": 0.5}'``) or ``K=V`` pairs (Python
    literals, as ``drrac-gym evaluate``)."""
    items = list(items or [])
    if len(items) == 1 and items[0].lstrip().startswith("{"):
        try:
            value = json.loads(items[0])
        except json.JSONDecodeError as err:
            raise TrainingError(f"{name}: invalid JSON ({err})") from None
        if not isinstance(value, dict):
            raise TrainingError(f"{name}: expected a JSON object, got {items[0]!r}")
        return value
    try:
        return parse_env_kwargs(items)
    except EvaluationError as err:
        raise TrainingError(str(err).replace("--env-kwargs", name)) from None


# ----------------------------------------------------------------------------- command line


def _require_train_extra() -> None:
    """:class:`~drrac_gym.errors.MissingExtraError` unless the ``train`` extra's packages
    (Stable-Baselines3, PyTorch, PyYAML) import."""
    try:  # the 'train' extra
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
        import yaml  # noqa: F401
    except ImportError as err:
        raise MissingExtraError("train", "drrac-gym train", err.name) from None


def run(args: argparse.Namespace) -> int:
    try:
        _require_train_extra()
        manifest = train(args)
    except DrracGymError as err:
        print(f"drrac-gym train: error: {err}", file=sys.stderr)
        return 2
    summary = manifest.get("evaluation", {}).get("summary", {})
    line = ", ".join(f"{m} {summary[m]['mean']:.4g}" for m in
                     ("return", "fluctuation_count", "excess_distance") if m in summary)
    print(f"trained {manifest['algorithm']} for {manifest['timesteps']} steps in "
          f"{manifest['wall_time_s']} s -> {os.path.join(args.out, 'model.zip')}"
          + (f"; final evaluation: {line}" if line else ""))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = OneLineErrorParser(prog="python -m drrac_gym.agents.train",
                                description=__doc__.split("\n")[0])
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
