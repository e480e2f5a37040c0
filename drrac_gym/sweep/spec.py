"""What a sweep runs: :class:`SweepConfig` (the ``drrac-gym sweep`` options), its expansion into
one :class:`RunSpec` per training run and per scripted baseline, and where each run's files go.

Layout under the output directory ``DIR``::

    DIR/runs/<env name>/<controller>/<algo>/seed_<k>/   a training run (result.json, model.zip,
                                                        model_vecnormalize.pkl, manifest.json,
                                                        evaluations.csv, episodes.csv)
    DIR/runs/<env name>/<controller>/<baseline>/        a scripted baseline (result.json,
                                                        episodes.csv)

``<env name>`` is the env id without its namespace (``TwoLink-v1``). A run is *finished* when
its ``result.json`` says ``"status": "ok"``; :func:`check_existing` refuses a folder whose
finished runs were made with other settings (timesteps, hyperparameters, evaluation seeds ...),
so results of different configurations never mix.
"""

from __future__ import annotations

import json
import shlex
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from drrac_gym.errors import InvalidArgumentError

__all__ = ["RunSpec", "SweepConfig", "SweepError", "check_existing", "expand", "parse_seeds",
           "result_path", "run_dir"]

#: The file that marks a run as done (or failed), in its folder.
RESULT_FILE = "result.json"


class SweepError(InvalidArgumentError):
    """Bad input to ``drrac-gym sweep``: one line naming the option and what is allowed."""


@dataclass(frozen=True)
class SweepConfig:
    """The ``drrac-gym sweep`` options.

    Attributes:
        envs: registered env ids (``--env``).
        controllers: controller names (``--controller``).
        algos: trainable algorithms, lower case (``--algo``: ``ppo``, ``sac``, ``td3``).
        seeds: training seeds (``--seeds``).
        timesteps: training timesteps per run (``--timesteps N``).
        algo_timesteps: per algorithm, training timesteps that replace ``timesteps``
            (``--timesteps N ALGO:N``), as ((algo, timesteps), ...).
        eval_episodes: held-out evaluation episodes E per run (``--eval-episodes``).
        eval_seed: held-out episode i starts from ``reset(seed=eval_seed + i)`` (``--eval-seed``).
        eval_freq: timesteps between learning-curve evaluations during training (``--eval-freq``;
            None: a tenth of each run's timesteps).
        curve_episodes: episodes of each learning-curve evaluation, the first of the held-out
            seeds (``--curve-episodes``).
        n_envs: envs stepped together by PPO (the batched vector env); SAC / TD3 use one.
        hyperparams: ``K=V`` overrides of the yml for every algorithm, or ``ALGO:K=V`` for one.
        train_args: more ``drrac-gym train`` arguments (``--train-args``), one string for every
            algorithm or ``"ALGO:ARGS"`` for one (e.g. ``"sac:--demo oracle"``); the sweep's own
            settings (env, controller, seed, timesteps, evaluation, output) win over them.
        env_kwargs: env constructor kwargs (Python literals) of training and evaluation.
        baselines: scripted baselines evaluated once per (env, controller).
    """

    envs: tuple[str, ...]
    controllers: tuple[str, ...] = ("darac", "drrac")
    algos: tuple[str, ...] = ("ppo",)
    seeds: tuple[int, ...] = (0, 1)
    timesteps: int = 100_000
    algo_timesteps: tuple[tuple[str, int], ...] = ()
    eval_episodes: int = 100
    eval_seed: int = 100_000
    eval_freq: int | None = 10_000
    curve_episodes: int = 10
    n_envs: int = 16
    hyperparams: tuple[str, ...] = ()
    train_args: tuple[str, ...] = ()
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    baselines: tuple[str, ...] = ("goal", "projected", "detour")


@dataclass(frozen=True)
class RunSpec:
    """One unit of work: a training run (``algo`` set, ``baseline`` None) followed by its held-out
    evaluation, or the held-out evaluation of a scripted ``baseline``. Plain data (it is pickled
    to worker processes and Ray tasks)."""

    env: str
    controller: str
    eval_episodes: int
    eval_seed: int
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    algo: str | None = None
    seed: int | None = None
    timesteps: int | None = None
    n_envs: int | None = None
    hyperparams: tuple[str, ...] = ()
    train_args: tuple[str, ...] = ()
    eval_freq: int | None = None
    curve_episodes: int | None = None
    baseline: str | None = None

    @property
    def policy(self) -> str:
        """The policy's name in the tables: the algorithm or the baseline."""
        return self.algo if self.algo is not None else str(self.baseline)

    @property
    def learned(self) -> bool:
        return self.algo is not None

    @property
    def key(self) -> str:
        """The run's folder relative to ``DIR/runs``."""
        parts = [env_name(self.env), self.controller, self.policy]
        if self.learned:
            parts.append(f"seed_{self.seed}")
        return "/".join(parts)

    def settings(self) -> dict[str, Any]:
        """Everything that determines the run's result (compared on resume)."""
        return json.loads(json.dumps(asdict(self), default=repr))


def env_name(env_id: str) -> str:
    """``"drrac_gym/TwoLink-v1"`` -> ``"TwoLink-v1"``."""
    return env_id.rsplit("/", 1)[-1]


def run_dir(out: str, spec: RunSpec) -> str:
    return os.path.join(out, "runs", *spec.key.split("/"))


def result_path(out: str, spec: RunSpec) -> str:
    return os.path.join(run_dir(out, spec), RESULT_FILE)


def hyperparams_for(items: Sequence[str], algo: str) -> tuple[str, ...]:
    """The ``K=V`` entries of ``items`` that apply to ``algo``: unprefixed ones and
    ``ALGO:K=V`` with this algorithm (prefix removed)."""
    out = []
    for item in items:
        head, sep, tail = item.partition(":")
        if sep and head.isidentifier() and "=" not in head:
            if head.lower() == algo:
                out.append(tail)
        else:
            out.append(item)
    return tuple(out)


def train_args_for(items: Sequence[str], algo: str) -> tuple[str, ...]:
    """The ``drrac-gym train`` arguments of ``items`` (:attr:`SweepConfig.train_args`) for
    ``algo``, split as a shell would."""
    return tuple(token for item in hyperparams_for(items, algo) for token in shlex.split(item))


def expand(config: SweepConfig) -> list[RunSpec]:
    """The runs of ``config``: per env and controller, the scripted baselines, then every
    (algo, seed) training run. PPO steps ``n_envs`` envs; SAC / TD3 one."""
    runs: list[RunSpec] = []
    common = {"eval_episodes": config.eval_episodes, "eval_seed": config.eval_seed,
              "env_kwargs": dict(config.env_kwargs)}
    for env in config.envs:
        for controller in config.controllers:
            runs += [RunSpec(env, controller, baseline=b, **common) for b in config.baselines]
            for algo in config.algos:
                timesteps = dict(config.algo_timesteps).get(algo, config.timesteps)
                eval_freq = (max(timesteps // 10, 1) if config.eval_freq is None
                             else config.eval_freq)
                for seed in config.seeds:
                    runs.append(RunSpec(
                        env, controller, algo=algo, seed=seed, timesteps=timesteps,
                        n_envs=config.n_envs if algo == "ppo" else 1,
                        hyperparams=hyperparams_for(config.hyperparams, algo),
                        train_args=train_args_for(config.train_args, algo),
                        eval_freq=eval_freq, curve_episodes=config.curve_episodes,
                        **common))
    return runs


def parse_seeds(values: Sequence[str]) -> tuple[int, ...]:
    """``--seeds``: one integer K (seeds 0 … K−1), a list of seeds, or ranges ``A-B``
    (inclusive); duplicates dropped, order kept."""
    def integer(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise SweepError(f"--seeds: expected integers or ranges A-B, got {text!r}") from None
        if value < 0:
            raise SweepError(f"--seeds: seeds must be >= 0, got {value}")
        return value

    values = [str(v) for v in values]
    if len(values) == 1 and "-" not in values[0]:
        k = integer(values[0])
        if k < 1:
            raise SweepError(f"--seeds K must be >= 1, got {k}")
        return tuple(range(k))
    seeds: list[int] = []
    for value in values:
        low, sep, high = value.partition("-")
        span = range(integer(low), integer(high) + 1) if sep else [integer(value)]
        if sep and not span:
            raise SweepError(f"--seeds: empty range {value!r}")
        seeds += [s for s in span if s not in seeds]
    return tuple(seeds)


def parse_timesteps(values: Sequence[str]) -> tuple[int, tuple[tuple[str, int], ...]]:
    """``--timesteps``: the timesteps of every run (one integer; default 100000), then
    ``ALGO:N`` entries for an algorithm's own; returns (timesteps, ((algo, N), ...))."""
    default, own = 100_000, {}
    for value in values:
        head, sep, tail = value.rpartition(":")
        try:
            steps = int(tail)
        except ValueError:
            raise SweepError(f"--timesteps: expected N or ALGO:N with N an integer, "
                             f"got {value!r}") from None
        if steps <= 0:
            raise SweepError(f"--timesteps: must be > 0, got {value!r}")
        if sep:
            own[head.lower()] = steps
        else:
            default = steps
    return default, tuple(own.items())


def read_result(path: str) -> dict[str, Any] | None:
    """The ``result.json`` at ``path``, or None if there is none or it is unreadable."""
    try:
        with open(path) as f:
            result = json.load(f)
    except (OSError, ValueError):
        return None
    return result if isinstance(result, dict) else None


def check_existing(out: str, runs: Sequence[RunSpec]) -> None:
    """:class:`SweepError` if a finished run in ``out`` was made with other settings than the
    one now asked for in its place, naming the first setting that differs."""
    for spec in runs:
        result = read_result(result_path(out, spec))
        if result is None or result.get("status") != "ok":
            continue
        old, new = result.get("spec", {}), spec.settings()
        differ = [k for k in new if old.get(k) != new[k]]
        if differ:
            key = differ[0]
            raise SweepError(
                f"{run_dir(out, spec)} was run with {key}={old.get(key)!r}, not "
                f"{new[key]!r}: use another --out, or delete that run"
            )
