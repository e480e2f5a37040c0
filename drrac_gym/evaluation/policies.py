"""The policies of an evaluation, named on the command line as:

* a scripted baseline: ``goal``, ``projected``, ``detour``, with its arguments after a colon
  (``detour:margin=0.003``, ``projected:margin=0.01``: the margin in m; ``goal`` takes none);
* ``oracle``: a reference, not a deployable policy (:mod:`~drrac_gym.evaluation.oracle`);
* a Stable-Baselines3 model: ``path/to/model.zip``, its algorithm read from the file, given by
  ``--algo``, or by an ``ALGO:`` prefix (``sac:model.zip``); loaded with its ``VecNormalize``
  statistics when they lie beside it as ``<stem>_vecnormalize.pkl`` (what ``drrac-gym train``
  writes);
* ``pretrained:NAME``: a policy shipped in the package (:mod:`~drrac_gym.evaluation.shipped`;
  ``drrac-gym list`` names them), from any directory;
* an rl-zoo3 run folder (``logs/sac/drrac_gym-TwoLink-v0_1``): its final model
  ``<env>.zip`` (else ``best_model.zip``), with the algorithm, env id and env kwargs of
  ``<env>/args.yml`` and ``<env>/config.yml``, and the ``VecNormalize`` statistics
  ``<env>/vecnormalize.pkl`` when its hyperparameters normalise; a .zip inside such a folder
  (``best_model.zip``, a checkpoint) gets the same;
* any of these behind ``LABEL=``, which names it in the tables (``a=run1/model.zip
  b=run2/model.zip``; by default a model is named by its file's stem).

A model is evaluated in the env it was trained in: the env id and kwargs its manifest records
(``<stem>.json`` beside it, or ``manifest.json`` in its folder: what ``drrac-gym train`` writes;
or the rl-zoo3 run's ``args.yml``) are in its :class:`PolicySource`, and :func:`~drrac_gym.evaluation.config.apply_policy_env_kwargs`
applies them to the evaluation.

:func:`resolve_policy` turns such a value into a :class:`PolicySource`, checking the file on
the way (not a zip, a truncated zip, no Stable-Baselines3 model, a wrong algorithm); every problem
is an :class:`~drrac_gym.errors.EvaluationError` with a one-line message. A value is resolved once,
when an :class:`~drrac_gym.evaluation.config.EvalConfig` is made, and the evaluation carries the
:class:`PolicySource` down to :func:`make_policy` in every worker.
"""

from __future__ import annotations

import json
import os
import re
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from drrac_gym.baselines import BASELINE_ARGUMENTS, BASELINES, make_baseline
from drrac_gym.errors import EvaluationError, MissingExtraError
from drrac_gym.evaluation.oracle import ORACLE, OraclePolicy
from drrac_gym.evaluation.shipped import shipped_policy

#: Stable-Baselines3 algorithms accepted by ``--algo``.
ALGOS = ("A2C", "DDPG", "DQN", "PPO", "SAC", "TD3")
#: What ``--policy`` takes besides the baselines' names (for error messages).
POLICY_FORMS = ("pretrained:NAME, a path to a Stable-Baselines3 .zip or an rl-zoo3 run folder, "
                "optionally as LABEL=...")
#: The prefix of a shipped policy's name.
PRETRAINED = "pretrained:"
#: A label of ``LABEL=...``: no path separators, colons or spaces.
_LABEL = re.compile(r"[A-Za-z0-9_.+-]+")


@dataclass(frozen=True)
class PolicySource:
    """A ``--policy`` value, resolved: a baseline's name, or a model file and what goes with it."""

    spec: str
    label: str
    #: A scripted baseline's name (or ``"oracle"``) and its arguments (``margin``, m).
    baseline: str | None = None
    options: Mapping[str, float] = field(default_factory=dict)
    #: The model's .zip.
    path: str | None = None
    #: From an ``ALGO:`` prefix or an rl-zoo3 run's ``args.yml`` (upper case), else None; and
    #: which of them said it.
    algo: str | None = None
    algo_origin: str | None = None
    #: The ``VecNormalize`` statistics to load with the model, or None.
    vecnormalize: str | None = None
    #: The env id and kwargs the model was trained with, when a file records them; and that file.
    env_id: str | None = None
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    recorded_in: str | None = None


def split_label(spec: str) -> tuple[str | None, str]:
    """``"a=run/model.zip"`` -> ``("a", "run/model.zip")``; without a label, ``(None, spec)``."""
    head, sep, tail = spec.partition("=")
    if sep and tail and _LABEL.fullmatch(head):
        return head, tail
    return None, spec


def split_policy_spec(spec: str) -> tuple[str | None, str]:
    """``"sac:path.zip"`` -> ``("SAC", "path.zip")``; anything else -> ``(None, spec)`` (a
    ``LABEL=`` is dropped first)."""
    spec = split_label(spec)[1]
    head, sep, tail = spec.partition(":")
    if sep and head.upper() in ALGOS and (tail.endswith(".zip") or os.path.isdir(tail)):
        return head.upper(), tail
    return None, spec


def policy_label(spec: str) -> str:
    """Name of a policy in the tables: its ``LABEL=``, the baseline's or shipped policy's name,
    or the .zip's stem."""
    label, rest = split_label(spec)
    if label is not None:
        return label
    if rest.startswith(PRETRAINED):
        return rest[len(PRETRAINED):]
    path = split_policy_spec(rest)[1]
    if path.endswith(".zip"):
        return os.path.splitext(os.path.basename(path))[0]
    if os.path.isdir(path):
        return os.path.basename(os.path.normpath(path))
    return rest


def vecnormalize_path(model_path: str) -> str:
    """Where the ``VecNormalize`` statistics of a saved model are looked for."""
    return model_path[: -len(".zip")] + "_vecnormalize.pkl"


def _scripted_options(spec: str, name: str, arguments: str) -> dict[str, float]:
    """The ``k=v`` arguments (comma-separated) of the scripted policy ``name`` in ``spec``, each
    a float; :class:`EvaluationError` for an unknown one or a value that is no number."""
    allowed = BASELINE_ARGUMENTS.get(name, ())
    if not allowed:
        raise EvaluationError(f"policy {spec!r}: {name} takes no arguments")
    options: dict[str, float] = {}
    for item in arguments.split(","):
        key, sep, raw = item.partition("=")
        if not sep or key not in allowed:
            raise EvaluationError(f"policy {spec!r}: unknown argument {item!r}; {name} takes "
                                  f"{', '.join(allowed)} (as {name}:margin=0.003)")
        try:
            options[key] = float(raw)
        except ValueError:
            raise EvaluationError(f"policy {spec!r}: {key} must be a number (m), got {raw!r}"
                                  ) from None
    return options


def resolve_policy(spec: str) -> PolicySource:
    """The :class:`PolicySource` of a ``--policy`` value; :class:`EvaluationError` if it names
    nothing usable (unknown name, bad argument, missing or damaged file)."""
    label = policy_label(spec)
    algo, target = split_policy_spec(spec)
    name, sep, arguments = target.partition(":")
    if name in BASELINES or name == ORACLE:
        options = _scripted_options(spec, name, arguments) if sep else {}
        return PolicySource(spec, label, baseline=name, options=options)
    if target.startswith(PRETRAINED):
        target = shipped_policy(target[len(PRETRAINED):]).model
    allowed = f"allowed: {', '.join(BASELINES)}, {ORACLE}, or {POLICY_FORMS}"
    if os.path.isdir(target):
        params = _zoo_params(target)
        if params is None:
            raise EvaluationError(
                f"policy folder {target!r} is no rl-zoo3 run folder (no <env>/args.yml or "
                f"config.yml inside); {allowed}"
            )
        found = [os.path.join(target, name) for name in
                 (os.path.basename(params) + ".zip", "best_model.zip")]
        found = [path for path in found if os.path.isfile(path)]
        if not found:
            raise EvaluationError(
                f"rl-zoo3 run folder {target!r} has no model ({os.path.basename(params)}.zip or "
                "best_model.zip)"
            )
        return _zoo_source(spec, label, found[0], algo, params)
    if not target.endswith(".zip"):
        raise EvaluationError(f"unknown policy {target!r}; {allowed}")
    if not os.path.isfile(target):
        raise EvaluationError(f"policy file not found: {target!r} ({allowed})")
    read_model_data(target)
    manifest, recorded_in = _manifest(target)
    params = None if recorded_in else _zoo_params(os.path.dirname(target))
    if params is not None:
        return _zoo_source(spec, label, target, algo, params)
    stats = vecnormalize_path(target)
    return PolicySource(spec, label, path=target, algo=algo,
                        algo_origin=f"the prefix {algo.lower()}:" if algo else None,
                        vecnormalize=stats if os.path.isfile(stats) else None,
                        env_id=manifest.get("env_id"), env_kwargs=manifest.get("env_kwargs", {}),
                        recorded_in=recorded_in)


def _zoo_params(run: str) -> str | None:
    """The parameter folder ``<run>/<env>`` of an rl-zoo3 run folder (the one subfolder with an
    ``args.yml`` or ``config.yml``), or None."""
    try:
        entries = sorted(os.scandir(run), key=lambda e: e.name)
    except OSError:
        return None
    found = [e.path for e in entries if e.is_dir() and any(
        os.path.isfile(os.path.join(e.path, f)) for f in ("args.yml", "config.yml"))]
    return found[0] if len(found) == 1 else None


def _read_zoo_yaml(path: str) -> dict[str, Any]:
    """An rl-zoo3 ``args.yml`` / ``config.yml`` (a dumped ``OrderedDict``), read without running
    arbitrary tags: only the ``OrderedDict`` and ``tuple`` ones are understood."""
    try:
        import yaml  # the 'train' extra
    except ImportError as err:
        raise MissingExtraError("train", f"reading the rl-zoo3 file {path!r}", err.name) from None

    class Loader(yaml.SafeLoader):
        pass

    def ordered_dict(loader: yaml.SafeLoader, node: yaml.Node) -> dict[str, Any]:
        (pairs,) = loader.construct_sequence(node, deep=True)
        return dict(pairs)

    def python_tuple(loader: yaml.SafeLoader, node: yaml.Node) -> tuple:
        return tuple(loader.construct_sequence(node, deep=True))

    Loader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
                           ordered_dict)
    Loader.add_constructor("tag:yaml.org,2002:python/tuple", python_tuple)
    try:
        with open(path) as f:
            data = yaml.load(f, Loader=Loader)  # a SafeLoader with the two tags above
    except (OSError, yaml.YAMLError, ValueError, TypeError) as err:
        raise EvaluationError(f"cannot read the rl-zoo3 file {path!r} ({' '.join(str(err).split())})"
                              ) from None
    if not isinstance(data, dict):
        raise EvaluationError(f"cannot read the rl-zoo3 file {path!r} (not a mapping)")
    return data


def _zoo_source(spec: str, label: str, model: str, algo: str | None, params: str) -> PolicySource:
    """The source of a model of an rl-zoo3 run whose parameter folder is ``params``: rl-zoo3's
    enjoy.py semantics (env kwargs of config.yml, overridden by those of args.yml; the statistics
    only when the hyperparameters normalise)."""
    read_model_data(model)
    args_path, config_path = (os.path.join(params, f) for f in ("args.yml", "config.yml"))
    args = _read_zoo_yaml(args_path) if os.path.isfile(args_path) else {}
    config = _read_zoo_yaml(config_path) if os.path.isfile(config_path) else {}
    env_kwargs = dict(config.get("env_kwargs") or {})
    env_kwargs.update(args.get("env_kwargs") or {})
    run_algo = str(args.get("algo", "")).upper() or None
    origin = f"the prefix {algo.lower()}:" if algo else None
    if algo is None and run_algo is not None:
        if run_algo not in ALGOS:
            raise EvaluationError(
                f"rl-zoo3 run {label!r} is of algorithm {run_algo}; evaluate loads "
                f"{', '.join(ALGOS)}"
            )
        algo, origin = run_algo, f"its {args_path}"
    stats = os.path.join(params, "vecnormalize.pkl")
    normalize = config.get("normalize", os.path.isfile(stats))
    normalized = normalize not in (False, None, "False", "false") and os.path.isfile(stats)
    return PolicySource(spec, label, path=model, algo=algo, algo_origin=origin,
                        vecnormalize=stats if normalized else None,
                        env_id=args.get("env"), env_kwargs=env_kwargs,
                        recorded_in=args_path if args else config_path)


def _manifest(model_path: str) -> tuple[dict[str, Any], str | None]:
    """The manifest of a model (``<stem>.json``, else ``manifest.json`` beside it) if one of
    these files records an env (``env_id`` and ``env_kwargs``), and its path; else ``({}, None)``."""
    folder = os.path.dirname(model_path)
    for path in (model_path[: -len(".zip")] + ".json", os.path.join(folder, "manifest.json")):
        try:
            with open(path) as f:
                manifest = json.load(f)
        except (OSError, ValueError):
            continue
        if (isinstance(manifest, dict) and isinstance(manifest.get("env_id"), str)
                and isinstance(manifest.get("env_kwargs"), dict)):
            return manifest, path
    return {}, None


def read_model_data(path: str) -> dict[str, Any]:
    """The ``data`` entry (JSON) of a saved Stable-Baselines3 model; :class:`EvaluationError`
    saying what is wrong with a file that is not one: not a zip, a truncated or damaged zip, or a
    zip without that entry."""
    with open(path, "rb") as f:
        magic = f.read(2)
    if magic != b"PK":
        raise EvaluationError(
            f"policy {path!r} is not a zip file: a Stable-Baselines3 model is the .zip that "
            "model.save() writes"
        )
    damaged = f"policy {path!r} is a truncated or damaged zip file"
    try:
        with zipfile.ZipFile(path) as zf:
            names, bad = zf.namelist(), zf.testzip()
            raw = zf.read("data") if "data" in names else None
    except (zipfile.BadZipFile, EOFError, OSError) as err:
        raise EvaluationError(f"{damaged} ({err}): download or save it again") from None
    if raw is None:
        raise EvaluationError(f"{damaged}, or no Stable-Baselines3 model (it has no 'data' entry)")
    if bad is not None:
        raise EvaluationError(f"{damaged} (entry {bad!r} fails its CRC check)")
    try:
        data = json.loads(raw)
    except ValueError as err:  # JSONDecodeError, UnicodeDecodeError
        raise EvaluationError(f"{damaged}: its 'data' entry is not JSON ({err})") from None
    if not isinstance(data, dict):
        raise EvaluationError(f"{damaged}: its 'data' entry is not a Stable-Baselines3 record")
    return data


def _algo_of_data(data: Mapping[str, Any]) -> str | None:
    module = str(data.get("policy_class", {}).get("__module__", ""))
    parts = module.split(".")
    if len(parts) >= 2 and parts[0] in ("stable_baselines3", "sb3_contrib") and parts[1] != "common":
        name = parts[1].upper()
        return name if name in ALGOS else None
    if "clip_range" in data:
        return "PPO"
    if "gae_lambda" in data:
        return "A2C"
    return None


def detect_algo(path: str) -> str | None:
    """The SB3 algorithm of a saved model, from its ``data`` (policy class module, or the
    hyperparameters PPO / A2C save); None if it cannot be told (or the file is no model)."""
    try:
        return _algo_of_data(read_model_data(path))
    except (EvaluationError, OSError):
        return None


def model_algo(source: PolicySource, algo: str | None) -> str:
    """The algorithm to load ``source``'s model with: the one its file records, which an
    ``ALGO:`` prefix or ``algo`` (``--algo``) must agree with, or theirs if the file does not
    tell. :class:`EvaluationError` on a disagreement or when nothing tells."""
    given, origin = ((source.algo, source.algo_origin) if source.algo else
                     ((algo.upper(), f"--algo {algo}") if algo else (None, None)))
    detected = _algo_of_data(read_model_data(source.path))
    if given and detected and given != detected:
        fix = ("" if origin.endswith("args.yml") else
               f": leave out {origin} (the algorithm is read from the file)")
        raise EvaluationError(
            f"policy {source.label!r} is a {detected} model, not {given} ({origin}){fix}"
        )
    if not (given or detected):
        raise EvaluationError(
            f"cannot tell the algorithm of {source.path!r}; give --algo, one of {', '.join(ALGOS)}"
        )
    return given or detected


class NormalizedPolicy:
    """``predict`` of a model trained under ``VecNormalize``, taking raw observations."""

    def __init__(self, model: Any, vec_normalize: Any) -> None:
        self.model, self.vec_normalize = model, vec_normalize
        self.observation_space = model.observation_space

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = self.vec_normalize.normalize_obs(observation)
        return self.model.predict(obs, state, episode_start, deterministic)


def make_policy(source: PolicySource | str, env: Any, algo: str | None,
                margin: float | None, scripted: Sequence[tuple[str, float | None]] = ()) -> Any:
    """The policy of ``source`` (or of a ``--policy`` value, resolved here) for ``env``: a
    baseline (its own ``margin`` argument, else ``margin`` in m, None: its default), the oracle
    (searching the scripted family and the baselines ``scripted``, (name, margin) pairs, of the
    evaluation) or a loaded SB3 model (algorithm:
    :func:`model_algo`), on CPU with one torch thread, behind its ``VecNormalize`` statistics if
    it has them. :class:`EvaluationError` if it cannot be loaded or its observation space is not
    the env's; :class:`~drrac_gym.errors.MissingExtraError` without Stable-Baselines3."""
    if isinstance(source, str):
        source = resolve_policy(source)
    if source.baseline is not None:
        if isinstance(env.observation_space, gym.spaces.Dict):
            raise EvaluationError(
                f"policy {source.label!r}: the scripted baselines read the flat observation, not "
                "a dict one: leave out --env-kwargs obs_mode='dict'"
            )
        if source.baseline == ORACLE:
            return OraclePolicy(env, scripted)
        return make_baseline(source.baseline, env, source.options.get("margin", margin))
    try:  # the 'train' extra
        import stable_baselines3
        import torch
        from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
    except ImportError as err:
        raise MissingExtraError(
            "train", f"the Stable-Baselines3 policy {source.label!r}", err.name
        ) from None

    torch.set_num_threads(1)
    name = model_algo(source, algo)
    cls = getattr(stable_baselines3, name)
    try:
        try:
            model = cls.load(source.path, device="cpu")
        except AssertionError:  # HerReplayBuffer models must be loaded with their (goal) env
            model = cls.load(source.path, env=DummyVecEnv([lambda: env]), device="cpu")
    except Exception as err:  # noqa: BLE001 (whatever SB3 or torch raise on a bad model)
        raise EvaluationError(
            f"policy {source.label!r}: cannot load {source.path!r} as {name} "
            f"({type(err).__name__}: {' '.join(str(err).split())})"
        ) from None
    for kind in ("observation", "action"):
        ours, theirs = getattr(model, f"{kind}_space"), getattr(env, f"{kind}_space")
        if ours != theirs:
            raise EvaluationError(
                f"policy {source.label!r}: model {kind} space {ours} does not match the env's "
                f"{theirs}"
            )
    if source.vecnormalize is not None:
        vec_normalize = VecNormalize.load(source.vecnormalize, DummyVecEnv([lambda: env]))
        vec_normalize.training = False
        return NormalizedPolicy(model, vec_normalize)
    return model
