"""One run of a sweep, as a pure function of its :class:`~drrac_gym.sweep.spec.RunSpec`:
:func:`execute` trains (the code of ``drrac-gym train``, called in-process) and evaluates the
final model on the held-out reset seeds, or evaluates a scripted baseline, in a temporary
folder, and returns everything as a :class:`dict` (the *payload*): the result and the bytes of
the files worth keeping. Nothing is written outside the temporary folder, so the same function
runs in this process, in a worker process, or as a Ray task on another machine; the caller
stores the payload (:func:`drrac_gym.sweep.store.store_payload`).

A run is deterministic: SB3 seeds its generators with the run's seed, the training envs are
seeded seed + i, every evaluation episode i starts from ``reset(seed=eval_seed + i)``, and torch
runs with one thread. Any exception is caught and returned as a failed payload with its message
(one line) and traceback.
"""

from __future__ import annotations

import argparse
import os
import socket
import tempfile
import time
import traceback
from typing import Any

from drrac_gym.agents.arguments import add_arguments
from drrac_gym.agents.train import train
from drrac_gym.evaluation import EvalConfig, evaluate
from drrac_gym.sweep.spec import RunSpec, SweepError

__all__ = ["KEPT_FILES", "execute", "failed_payload", "train_namespace", "train_parser"]

#: Files of a training run's folder kept in the sweep (model, statistics, provenance, curve).
KEPT_FILES = ("model.zip", "model_vecnormalize.pkl", "manifest.json", "evaluations.csv")


class _TrainArgsParser(argparse.ArgumentParser):
    def error(self, message: str):  # type: ignore[override]
        raise SweepError(f"--train-args: {message}")


def train_parser() -> argparse.ArgumentParser:
    """The ``drrac-gym train`` parser; a bad argument raises :class:`SweepError`."""
    parser = _TrainArgsParser(prog="drrac-gym sweep --train-args")
    add_arguments(parser)
    return parser


def train_namespace(spec: RunSpec, out: str) -> argparse.Namespace:
    """The ``drrac-gym train`` arguments of a training run: its ``train_args`` (else the parser's
    defaults), with the run's
    env, controller, algorithm, seed, timesteps, envs and hyperparameters; the learning curve
    every ``eval_freq`` timesteps on the first ``curve_episodes`` held-out seeds; the final model
    kept (``--keep final``), no checkpoints, no final evaluation in the manifest (the sweep's own
    follows), no progress bar, one torch thread and one physics thread."""
    args = train_parser().parse_args(list(spec.train_args))
    args.algo, args.env, args.controller = spec.algo, spec.env, spec.controller
    args.env_kwargs = [f"{k}={v!r}" for k, v in spec.env_kwargs.items()]
    args.seed, args.timesteps, args.n_envs = spec.seed, spec.timesteps, spec.n_envs
    args.hyperparams = list(spec.hyperparams)
    args.out = out
    args.eval_freq, args.eval_episodes = spec.eval_freq, spec.curve_episodes
    args.eval_seed = spec.eval_seed
    args.final_eval_episodes, args.checkpoint_freq, args.keep = 0, 0, "final"
    args.progress, args.verbose, args.threads = False, 0, 1
    args.vec_threads = 1  # one CPU per run: the physics of the batched env on one thread too
    return args


def _evaluate(spec: RunSpec, policy: str) -> list[dict[str, Any]]:
    """The held-out episode rows of ``policy`` (a baseline name or ``LABEL=ALGO:path.zip``)."""
    config = EvalConfig(env_id=spec.env, controllers=(spec.controller,), policies=(policy,),
                        episodes=spec.eval_episodes, seed=spec.eval_seed,
                        env_kwargs=dict(spec.env_kwargs))
    return evaluate(config)


def _train_and_evaluate(spec: RunSpec, folder: str) -> tuple[list[dict[str, Any]], int]:
    manifest = train(train_namespace(spec, folder))
    model = os.path.join(folder, "model.zip")
    return _evaluate(spec, f"{spec.algo}={spec.algo}:{model}"), int(manifest["timesteps"])


def _one_line(err: BaseException) -> str:
    text = " ".join(str(err).split())
    return f"{type(err).__name__}: {text}" if text else type(err).__name__


def execute(spec: RunSpec) -> dict[str, Any]:
    """Run ``spec`` and return its payload: ``spec`` (its settings), ``status`` (``"ok"`` or
    ``"failed"``), ``error`` (one line, or None), ``traceback``, ``wall_s`` (s, the whole run),
    ``timesteps`` (trained, None for a baseline), ``episodes`` (one row per held-out episode:
    seed, return and every metric), ``host`` and ``files`` (name -> bytes, training runs)."""
    import torch  # the 'train' extra

    torch.set_num_threads(1)
    start = time.time()
    payload: dict[str, Any] = {"spec": spec.settings(), "status": "ok", "error": None,
                               "traceback": None, "timesteps": None, "episodes": [],
                               "host": socket.gethostname(), "files": {}}
    with tempfile.TemporaryDirectory(prefix="drrac-sweep-") as folder:
        try:
            if spec.learned:
                rows, payload["timesteps"] = _train_and_evaluate(spec, folder)
            else:
                rows = _evaluate(spec, str(spec.baseline))
            payload["episodes"] = [{k: v for k, v in row.items() if k not in ("env", "controller")}
                                   for row in rows]
        except Exception as err:  # noqa: BLE001 (a failed run is recorded, not raised)
            payload.update(status="failed", error=_one_line(err), traceback=traceback.format_exc())
        for name in KEPT_FILES if spec.learned else ():
            path = os.path.join(folder, name)
            if os.path.isfile(path):
                with open(path, "rb") as f:
                    payload["files"][name] = f.read()
    payload["wall_s"] = round(time.time() - start, 2)
    return payload


def failed_payload(spec: RunSpec, error: str) -> dict[str, Any]:
    """The payload of a run that ended without returning one (its worker died, Ray lost it)."""
    return {"spec": spec.settings(), "status": "failed", "error": error, "traceback": None,
            "timesteps": None, "episodes": [], "host": None, "files": {}, "wall_s": None}
