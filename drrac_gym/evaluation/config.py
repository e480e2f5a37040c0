"""What an evaluation runs (:class:`EvalConfig`), the checks of it that turn bad input into
one-line :class:`EvaluationError` s, and the env kwargs its learned policies were trained with
(:func:`apply_policy_env_kwargs`)."""

from __future__ import annotations

import ast
import dataclasses
import difflib
import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym

from drrac_gym import validation as check
from drrac_gym.baselines import BASELINES
from drrac_gym.envs import ENV_SPECS
from drrac_gym.envs.arm_env import CONTROLLERS
from drrac_gym.errors import EvaluationError, without_gymnasium_suffix
from drrac_gym.evaluation.episode import make_env
from drrac_gym.evaluation.policies import (
    ALGOS,
    POLICY_FORMS,
    PolicySource,
    make_policy,
    model_algo,
    resolve_policy,
)

__all__ = ["EvalConfig", "EvaluationError", "apply_policy_env_kwargs", "check_env_id",
           "parse_env_kwargs", "trained_env_id", "validate_config"]

#: Env constructor kwargs that the command sets through a flag of its own.
FLAG_KWARGS = {"controller": "--controller", "max_episode_steps": "--max-episode-steps"}


@dataclass(frozen=True)
class EvalConfig:
    """What :func:`~drrac_gym.evaluation.runner.evaluate` runs (the ``drrac-gym evaluate`` options).

    ## Arguments
    | Parameter | Default | Description |
    |-----------|---------|-------------|
    | `env_id` | `"drrac_gym/TwoLink-v0"` | registered env id (`--env`) |
    | `controllers` | `("darac", "drrac")` | controllers compared (`--controller`) |
    | `policies` | `("goal", "projected", "detour")` | `--policy` values (baseline names, paths to SB3 `.zip` files, ...), each resolved once into a `PolicySource` |
    | `episodes` | `10` | paired episodes per controller × policy |
    | `seed` | `0` | episode i starts from `reset(seed=seed + i)` |
    | `workers` | `1` | processes; the results do not depend on it |
    | `env_kwargs` | `{}` | constructor keyword arguments of the env (`--env-kwargs`) |
    | `max_episode_steps` | `None` | step limit (None: the registered one) |
    | `algo` | `None` | SB3 algorithm of the `.zip` policies (None: read from the file) |
    | `margin` | `None` | margin (m) of the projected and detour baselines without a margin argument of their own (`detour:margin=0.003`; None: their default, 3 mm) |
    | `reference` | `None` | reference policy of the paired differences (None: per controller, the best scripted baseline: highest mean success rate, then highest mean return; else the first policy) |
    """

    env_id: str = "drrac_gym/TwoLink-v0"
    controllers: tuple[str, ...] = ("darac", "drrac")
    policies: tuple[PolicySource, ...] = ("goal", "projected", "detour")  # type: ignore[assignment]
    episodes: int = 10
    seed: int = 0
    workers: int = 1
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    max_episode_steps: int | None = None
    algo: str | None = None
    margin: float | None = None
    reference: str | None = None

    def __post_init__(self) -> None:
        """Resolves each ``--policy`` value (:func:`~drrac_gym.evaluation.policies.resolve_policy`):
        :class:`EvaluationError` for one that names nothing usable."""
        resolved = tuple(p if isinstance(p, PolicySource) else resolve_policy(p)
                         for p in self.policies)
        object.__setattr__(self, "policies", resolved)

    @property
    def labels(self) -> tuple[str, ...]:
        """The policies' names in the tables."""
        return tuple(p.label for p in self.policies)

    def record(self) -> dict[str, Any]:
        """The config as JSON-ready values, each policy as the ``--policy`` value it came from."""
        return {**dataclasses.asdict(self), "policies": [p.spec for p in self.policies]}


def _same(a: Any, b: Any) -> bool:
    """Equal values, also across JSON's lists and Python's tuples."""
    if a == b:
        return True
    def as_json(v: Any) -> str:
        return json.dumps(v, sort_keys=True, default=repr)
    return as_json(a) == as_json(b)


def trained_env_id(policies: Iterable[PolicySource]) -> str | None:
    """The env id the learned ``policies`` record having been trained on, if they record one and
    agree on it; else None."""
    ids = {source.env_id for source in policies if source.env_id}
    return ids.pop() if len(ids) == 1 else None


def apply_policy_env_kwargs(config: EvalConfig) -> tuple[EvalConfig, list[str]]:
    """``config`` with the env kwargs its learned policies were trained with added to its
    ``env_kwargs`` (the controller aside: comparing controllers is the point), so that each policy
    runs in the env it was trained in; and a note per policy that added some. Raises
    :class:`EvaluationError` naming the kwarg if a policy was trained on another env id, with a
    value ``config.env_kwargs`` sets otherwise, or with a value another policy's differs from."""
    given, added, notes = dict(config.env_kwargs), {}, []
    for source in config.policies:
        if source.recorded_in is None:
            continue
        where = f"policy {source.label!r} ({source.recorded_in})"
        if source.env_id is not None and source.env_id != config.env_id:
            raise EvaluationError(
                f"{where} was trained on {source.env_id}, not {config.env_id}: give --env "
                f"{source.env_id}"
            )
        mine = {}
        for key, value in source.env_kwargs.items():
            if key == "controller":
                continue
            if key in given and not _same(given[key], value):
                raise EvaluationError(
                    f"--env-kwargs {key}={given[key]!r}, but {where} was trained with "
                    f"{key}={value!r}: leave it out, or evaluate that policy apart"
                )
            if key in added and not _same(added[key][0], value):
                raise EvaluationError(
                    f"{where} was trained with {key}={value!r}, policy {added[key][1]!r} with "
                    f"{key}={added[key][0]!r}: evaluate them apart"
                )
            if key not in given and key not in added:
                added[key] = (value, source.label)
                mine[key] = value
        if mine:
            shown = ", ".join(f"{k}={v!r}" for k, v in mine.items())
            notes.append(f"env kwargs {shown} from {where}: the env it was trained in")
    if not added:
        return config, notes
    env_kwargs = {**given, **{key: value for key, (value, _) in added.items()}}
    return dataclasses.replace(config, env_kwargs=env_kwargs), notes


def parse_env_kwargs(items: Iterable[str]) -> dict[str, Any]:
    """``["k=v", ...]`` → dict; values are Python literals (``0.5``, ``None``, ``(1, 2)``) or,
    failing that, strings."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            raise EvaluationError(f"--env-kwargs: expected key=value, got {item!r}")
        try:
            out[key] = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            out[key] = raw
    return out


def _entry_point(env_id: str) -> Any:
    """The class (or function) an env id is made by."""
    entry = gym.spec(env_id).entry_point
    if isinstance(entry, str):
        module, _, attr = entry.partition(":")
        entry = getattr(__import__(module, fromlist=[attr]), attr)
    return entry


def check_env_id(env_id: str) -> str:
    """``env_id``, if it is a registered drrac_gym env (one of :data:`drrac_gym.ENV_SPECS`, or an
    id registered elsewhere for a drrac_gym env class): an evaluation reads its goal and metrics.
    Else :class:`EvaluationError` naming the allowed ids."""
    allowed = f"allowed: {', '.join(ENV_SPECS)}"
    if env_id not in gym.registry:
        raise EvaluationError(f"unknown env id {env_id!r}; {allowed}")
    if not getattr(_entry_point(env_id), "__module__", "").startswith("drrac_gym."):
        raise EvaluationError(f"{env_id!r} is not a drrac_gym env (an evaluation reads the goal "
                              f"and metrics of its info); {allowed}")
    return env_id


def _unknown_env_kwargs(env_id: str, unknown: list[str], allowed: list[str]) -> EvaluationError:
    """The error for env kwargs ``env_id`` does not take: a misspelt flag's kwarg (``controler``)
    points to the flag, anything else gets the closest kwarg."""
    for key in unknown:
        close = difflib.get_close_matches(key.lower(), FLAG_KWARGS, n=1)
        if close:
            return EvaluationError(f"--env-kwargs: unknown env kwarg {key!r}; did you mean the "
                                   f"flag {FLAG_KWARGS[close[0]]}?")
    return EvaluationError(
        f"unknown env kwarg(s) {check.unknown_names(unknown, allowed)} for {env_id}; allowed: "
        f"{', '.join(allowed)}"
    )


def validate_config(config: EvalConfig) -> None:
    """Raise :class:`EvaluationError` (one line, naming the bad value and the allowed ones) for
    unknown env ids, controllers, policies, files, algorithms or env kwargs; for a bad count or
    seed, :class:`~drrac_gym.errors.InvalidArgumentError` (out of range) or
    :class:`~drrac_gym.errors.ArgumentTypeError` (not an integer) naming its option."""
    check_env_id(config.env_id)
    if not config.controllers:
        raise EvaluationError(f"no controller given; allowed: {', '.join(CONTROLLERS)}")
    for c in config.controllers:
        if c not in CONTROLLERS:
            raise EvaluationError(f"unknown controller {c!r}; allowed: {', '.join(CONTROLLERS)}")
    if not config.policies:
        raise EvaluationError(f"no policy given; allowed: {', '.join(BASELINES)}, or {POLICY_FORMS}")
    labels = list(config.labels)
    twice = sorted({label for label in labels if labels.count(label) > 1})
    if twice:
        raise EvaluationError(
            f"policies must have distinct names, got {', '.join(labels)}: name them with "
            f"LABEL=..., e.g. a={config.policies[labels.index(twice[0])].spec}"
        )
    if len(set(config.controllers)) != len(config.controllers):
        raise EvaluationError(f"controllers given twice: {', '.join(config.controllers)}")
    if config.algo is not None and config.algo.upper() not in ALGOS:
        raise EvaluationError(f"unknown algorithm {config.algo!r}; allowed: {', '.join(ALGOS)}")
    for source in config.policies:
        if source.path is not None:
            model_algo(source, config.algo)
    if config.reference is not None and config.reference not in labels:
        raise EvaluationError(
            f"unknown reference policy {config.reference!r}; allowed: {', '.join(labels)}"
        )
    check.positive_int("--episodes", config.episodes)
    check.positive_int("--workers", config.workers)
    check.non_negative_int("--seed", config.seed)
    if config.max_episode_steps is not None:
        check.positive_int("--max-episode-steps", config.max_episode_steps)
    for key, flag in FLAG_KWARGS.items():
        if key in config.env_kwargs:
            raise EvaluationError(f"--env-kwargs: give {key} with {flag}, not {key}=")
    allowed_kwargs = [n for n in check.keyword_arguments(_entry_point(config.env_id))
                      if n not in FLAG_KWARGS]
    unknown = [key for key in config.env_kwargs if key not in allowed_kwargs]
    if unknown:
        raise _unknown_env_kwargs(config.env_id, unknown, allowed_kwargs)
    # Build each env and policy once, so bad values fail here with the env's own message.
    for controller in config.controllers:
        try:
            env = make_env(config.env_id, config.env_kwargs, controller, config.max_episode_steps)
        except (TypeError, ValueError) as err:
            raise EvaluationError(f"--env-kwargs: {_one_line(err)}") from None
        try:
            for source in config.policies:
                try:
                    make_policy(source, env, config.algo, config.margin)
                except EvaluationError:
                    raise
                except (TypeError, ValueError, OSError, RuntimeError, KeyError) as err:
                    raise EvaluationError(f"policy {source.label!r}: {_one_line(err)}") from None
        finally:
            env.close()


def _one_line(err: BaseException) -> str:
    return " ".join(without_gymnasium_suffix(str(err)).split()) or type(err).__name__
