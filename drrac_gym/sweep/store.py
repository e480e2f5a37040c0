"""The runs folder of a sweep: storing a run's payload (:func:`store_payload`), reading every
stored result back (:func:`collect`, from the folder alone) and ``runs.csv``
(:func:`write_runs_csv`, one row per run)."""

from __future__ import annotations

import csv
import glob
import json
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from drrac_gym.baselines import BASELINES
from drrac_gym.metrics import METRIC_NAMES
from drrac_gym.sweep.spec import RESULT_FILE, RunSpec, run_dir

__all__ = ["collect", "episode_means", "store_payload", "write_runs_csv"]

#: Columns of runs.csv before the per-run means of the return and of every metric.
RUN_COLUMNS = ("env", "controller", "policy", "kind", "algo", "seed", "status", "error",
               "timesteps", "wall_s", "episodes")


def _write_csv(path: str, rows: Sequence[dict[str, Any]], fields: Sequence[str] | None = None,
               ) -> None:
    fields = list(fields or dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if row.get(k) is None else
                             (repr(row[k]) if isinstance(row[k], float) else row[k])
                             for k in fields})


def store_payload(out: str, spec: RunSpec, payload: dict[str, Any]) -> str:
    """Write a run's files, its ``episodes.csv`` and then its ``result.json`` (atomically, last:
    its presence marks the run as stored) into its folder; returns the folder."""
    folder = run_dir(out, spec)
    os.makedirs(folder, exist_ok=True)
    for name, data in payload.get("files", {}).items():
        with open(os.path.join(folder, name), "wb") as f:
            f.write(data)
    if payload.get("episodes"):
        _write_csv(os.path.join(folder, "episodes.csv"), payload["episodes"])
    result = {k: v for k, v in payload.items() if k != "files"}
    result["files"] = sorted(payload.get("files", {}))
    tmp = os.path.join(folder, RESULT_FILE + ".tmp")
    with open(tmp, "w") as f:
        json.dump(result, f, indent=1, default=str)
        f.write("\n")
    os.replace(tmp, os.path.join(folder, RESULT_FILE))
    return folder


def _order(result: dict[str, Any]) -> tuple:
    spec = result["spec"]
    learned = spec.get("algo") is not None
    policy = spec.get("algo") or spec.get("baseline")
    rank = list(BASELINES).index(policy) if policy in BASELINES else len(BASELINES)
    return (spec["env"], spec["controller"], learned, rank, policy, spec.get("seed") or 0)


def collect(out: str) -> list[dict[str, Any]]:
    """Every stored result under ``out/runs`` (ok and failed), each with ``folder`` (its
    path) added; sorted by env, controller, scripted before learned, policy and seed (so the
    order does not depend on the order the runs finished in)."""
    results = []
    pattern = os.path.join(glob.escape(out), "runs", "**", RESULT_FILE)
    for path in glob.glob(pattern, recursive=True):
        try:
            with open(path) as f:
                result = json.load(f)
        except (OSError, ValueError):
            continue
        if isinstance(result, dict) and isinstance(result.get("spec"), dict):
            result["folder"] = os.path.dirname(path)
            results.append(result)
    return sorted(results, key=_order)


def episode_means(episodes: Sequence[dict[str, Any]]) -> dict[str, float | None]:
    """Mean over the episodes of the return and of every metric of
    :data:`~drrac_gym.metrics.METRIC_NAMES` (None values left out; None if all are)."""
    means: dict[str, float | None] = {}
    for key in ("return", *METRIC_NAMES):
        values = [float(e[key]) for e in episodes if e.get(key) is not None]
        means[key] = float(np.mean(values)) if values else None
    return means


def write_runs_csv(out: str, results: Sequence[dict[str, Any]]) -> str:
    """``out/runs.csv``: one row per run (:data:`RUN_COLUMNS`, then the means over its held-out
    episodes of the return and of every metric); returns its path."""
    rows = []
    for result in results:
        spec = result["spec"]
        learned = spec.get("algo") is not None
        row = {"env": spec["env"], "controller": spec["controller"],
               "policy": spec.get("algo") or spec.get("baseline"),
               "kind": "learned" if learned else "scripted", "algo": spec.get("algo"),
               "seed": spec.get("seed"), "status": result.get("status"),
               "error": result.get("error"), "timesteps": result.get("timesteps"),
               "wall_s": result.get("wall_s"), "episodes": len(result.get("episodes") or [])}
        row.update(episode_means(result.get("episodes") or [{}]))
        rows.append(row)
    path = os.path.join(out, "runs.csv")
    _write_csv(path, rows, (*RUN_COLUMNS, "return", *METRIC_NAMES))
    return path
