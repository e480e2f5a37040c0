"""The outputs of a sweep, regenerated from its runs folder alone (:func:`aggregate`):
``runs.csv`` (one row per run), ``aggregate.json`` (the rows of
:func:`~drrac_gym.sweep.stats.aggregate_rows`), ``improvement.json`` (the rows of
:func:`~drrac_gym.sweep.stats.improvement_rows`), ``paired.json`` (the rows of
:func:`~drrac_gym.sweep.paired.paired_rows`, the headline), ``aggregate.md`` (their tables and
generated sentences, :mod:`drrac_gym.sweep.tables`; the cost, the failed runs and the best
seed of each learned cell) and the figures of :mod:`drrac_gym.sweep.figures`.

Nothing in the JSON files or the tables depends on wall time, host or the order the runs
finished in, and every bootstrap is seeded, so ``--aggregate-only`` writes the same files again
byte for byte and a sweep gives the same files on every backend (only the cost line of
``aggregate.md`` and the ``wall_s`` column of ``runs.csv`` differ).
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from tabulate import tabulate

from drrac_gym.errors import MissingExtraError
from drrac_gym.sweep.figures import write_figures
from drrac_gym.sweep.paired import paired_rows
from drrac_gym.sweep.spec import env_name
from drrac_gym.sweep.stats import (
    AGGREGATE_METRICS,
    aggregate_rows,
    cells,
    episode_matrix,
    improvement_rows,
)
from drrac_gym.sweep.store import collect, write_runs_csv
from drrac_gym.sweep.tables import NOTES, env_statistics

__all__ = ["SweepCost", "aggregate", "markdown", "best_seeds", "sweep_cost"]


class SweepCost(NamedTuple):
    """What a sweep's stored runs cost: finished and failed results, training runs among the
    finished, training steps, and run hours (the sum of the runs' wall times, each on one CPU)."""
    ok: list[dict[str, Any]]
    failed: list[dict[str, Any]]
    learned: int
    steps: int
    hours: float


def sweep_cost(results: Sequence[dict[str, Any]]) -> SweepCost:
    ok = [r for r in results if r.get("status") == "ok"]
    return SweepCost(ok=ok, failed=[r for r in results if r.get("status") != "ok"],
                     learned=sum(1 for r in ok if r["spec"].get("algo")),
                     steps=sum(int(r.get("timesteps") or 0) for r in ok),
                     hours=sum(float(r.get("wall_s") or 0.0) for r in results) / 3600)


def _cost(out: str, results: Sequence[dict[str, Any]]) -> list[str]:
    cost = sweep_cost(results)
    ok, failed, steps = cost.ok, cost.failed, cost.steps
    lines = [(f"Runs: {len(ok)} finished, {len(failed)} failed; training steps {steps:,}; "
             f"run time {cost.hours:.2f} CPU hours (each run on one CPU; wall time of the "
             "sweep is this divided by the workers)."), ""]
    if failed:
        lines += ["Failed runs:", ""]
        lines += [f"- `{os.path.relpath(r['folder'], out)}`: {r.get('error')}" for r in failed]
        lines.append("")
    return lines


def best_seeds(results: Sequence[dict[str, Any]], order: Sequence[str] = ("success", "return"),
               ) -> list[dict[str, Any]]:
    """Per learned cell, its best run: the highest mean of ``order``'s first metric over the
    held-out episodes, ties broken by the next (the benchmark's order, that of the best scripted
    baseline), the first seed of equal ones: ``env``, ``controller``, ``policy``, ``seed``,
    ``score`` (its mean return), ``folder`` — the policy to ship. Chosen on the held-out
    episodes, so its own figures there are optimistic: a claim about it needs other episodes."""
    out = []
    for (env, controller, policy), runs in cells(results).items():
        if runs[0]["spec"].get("algo") is None:
            continue
        means = []
        for metric in order:
            values, episodes = episode_matrix(runs, metric)
            means.append(values.mean(axis=1) if episodes else np.full(len(runs), -np.inf))
        k = max(range(len(runs)), key=lambda i: tuple(m[i] for m in means))
        values, _ = episode_matrix(runs, "return")
        out.append({"env": env, "controller": controller, "policy": policy,
                    "seed": runs[k]["spec"]["seed"], "score": float(values[k].mean()),
                    "folder": runs[k]["folder"]})
    return out


def markdown(rows: Sequence[dict[str, Any]], improvements: Sequence[dict[str, Any]],
             paired: Sequence[dict[str, Any]], results: Sequence[dict[str, Any]], out: str,
             metrics: Sequence[str] = AGGREGATE_METRICS) -> str:
    """``aggregate.md``: the notes of :mod:`~drrac_gym.sweep.tables`, the cost, then per env
    the paired differences with their sentences, the IQM table and the probability of
    improvement over every scripted baseline (:func:`~drrac_gym.sweep.tables.env_statistics`),
    and the best seeds."""
    lines = ["# Sweep results", ""]
    for note in NOTES:
        lines += [note, ""]
    lines += _cost(out, results)
    for env in dict.fromkeys(r["env"] for r in rows):
        lines += [f"## {env_name(env)}", ""]
        lines += env_statistics(rows, improvements, paired, env, metrics)
    best = best_seeds(results)
    if best:
        table = [(env_name(m["env"]), m["controller"], m["policy"], m["seed"], f"{m['score']:.4g}",
                  f"`{os.path.relpath(m['folder'], out)}`") for m in best]
        lines += ["## Best seeds", "", ("The run of each learned cell of the highest mean "
                  "held-out success rate, then return (the seeds `--ship` copies):"), "",
                  tabulate(table, headers=("env", "controller", "policy", "seed", "return",
                                           "folder"), tablefmt="github", disable_numparse=True),
                  ""]
    return "\n".join(lines)


def aggregate(out: str, reps: int = 2000, seed: int = 0, figures: bool = True) -> list[str]:
    """Regenerate ``runs.csv``, ``aggregate.json``, ``improvement.json``, ``paired.json``,
    ``aggregate.md`` and
    (``figures``) the PNGs in ``out`` from ``out/runs`` alone; ``reps`` bootstrap replications,
    bootstrap generator seeded with ``seed``. Returns the paths written."""
    try:  # the 'sweep' extra
        import rliable  # noqa: F401
    except ImportError as err:
        raise MissingExtraError("sweep", "the sweep statistics", err.name) from None
    results = collect(out)
    rows = aggregate_rows(results, reps=reps, seed=seed)
    improvements = improvement_rows(results, reps=reps, seed=seed)
    paired = paired_rows(results, reps=reps, seed=seed)
    paths = [write_runs_csv(out, results)]
    for name, payload in (("aggregate.json", rows), ("improvement.json", improvements),
                          ("paired.json", paired)):
        path = os.path.join(out, name)
        with open(path, "w") as f:
            json.dump(payload, f, indent=1)
            f.write("\n")
        paths.append(path)
    path = os.path.join(out, "aggregate.md")
    with open(path, "w") as f:
        f.write(markdown(rows, improvements, paired, results, out))
    paths.append(path)
    if figures:
        paths += write_figures(out, results, reps=reps)
    return paths
