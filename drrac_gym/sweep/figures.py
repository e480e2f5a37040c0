"""The figures of a sweep, PNG, one pair per env (built on :class:`matplotlib.figure.Figure`, not
``pyplot``, so the user's backend is left alone):

* ``curves_<env>.png`` — learning curves: per metric (rows) and controller (columns), the IQM
  across seeds of each algorithm's learning-curve evaluations (``evaluations.csv``: the first
  ``curve_episodes`` held-out episodes, every ``eval_freq`` timesteps) with its 95 % band, and
  each scripted baseline's mean over the same episodes as a dashed line.
* ``profile_<env>.png`` — performance profiles: per metric and controller, the fraction of
  (seed, held-out episode) values above τ for each policy, with 95 % bands.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from drrac_gym.sweep.spec import env_name
from drrac_gym.sweep.stats import (
    AGGREGATE_METRICS,
    cells,
    episode_matrix,
    learning_curve,
    performance_profile,
)

__all__ = ["write_figures"]

_COLORS = {"goal": "tab:gray", "projected": "tab:olive", "detour": "tab:brown",
           "ppo": "tab:blue", "sac": "tab:red", "td3": "tab:green"}


def _color(policy: str) -> str:
    return _COLORS.get(policy, "tab:purple")


def _curve(folder: str, metric: str) -> dict[int, float]:
    """timesteps -> value of ``metric`` in a run's ``evaluations.csv`` (empty if none)."""
    try:
        with open(os.path.join(folder, "evaluations.csv")) as f:
            rows = list(csv.DictReader(f))
    except OSError:
        return {}
    return {int(r["timesteps"]): float(r[metric]) for r in rows if r.get(metric) not in (None, "")}


def _grid(envs_cells: dict, metrics: Sequence[str]) -> tuple[Figure, Any, list[str]]:
    controllers = list(dict.fromkeys(c for (_, c, _) in envs_cells))
    fig = Figure(figsize=(4.2 * len(controllers), 3.0 * len(metrics)), layout="constrained")
    axes = np.asarray(fig.subplots(len(metrics), len(controllers), squeeze=False))
    return fig, axes, controllers


def curves_figure(env: str, by_cell: dict, path: str, metrics: Sequence[str] = AGGREGATE_METRICS,
                  reps: int = 2000) -> str | None:
    """``curves_<env>.png`` (see the module docstring); None if no run has a learning curve."""
    mine = {k: v for k, v in by_cell.items() if k[0] == env}
    learned = {k: v for k, v in mine.items() if v[0]["spec"].get("algo")}
    if not learned:
        return None
    fig, axes, controllers = _grid(mine, metrics)
    for i, metric in enumerate(metrics):
        for j, controller in enumerate(controllers):
            ax = axes[i, j]
            for (_, c, policy), runs in learned.items():
                if c != controller:
                    continue
                steps, iqm, band = learning_curve([_curve(r["folder"], metric) for r in runs],
                                                  reps=reps)
                if not len(steps):
                    continue
                ax.plot(steps, iqm, color=_color(policy), label=f"{policy} (IQM, {len(runs)} seeds)")
                if band is not None:
                    ax.fill_between(steps, band[0], band[1], color=_color(policy), alpha=0.2)
                spec = runs[0]["spec"]
                seeds = [spec["eval_seed"] + k for k in range(spec["curve_episodes"])]
                for (_, cb, baseline), base in mine.items():
                    if cb == controller and not base[0]["spec"].get("algo"):
                        values, common = episode_matrix(base, metric, seeds)
                        if common:
                            ax.axhline(float(values.mean()), color=_color(baseline), ls="--",
                                       lw=1.0, label=baseline)
            ax.set_title(f"{controller}: {metric}", fontsize=9)
            ax.set_xlabel("timesteps")
            handles, labels = ax.get_legend_handles_labels()
            if handles:
                unique = dict(zip(labels, handles, strict=True))
                ax.legend(unique.values(), unique.keys(), fontsize=7)
    fig.suptitle(f"{env}: learning curves")
    fig.savefig(path, dpi=110)
    return path


def profile_figure(env: str, by_cell: dict, path: str, metrics: Sequence[str] = AGGREGATE_METRICS,
                   reps: int = 2000) -> str | None:
    """``profile_<env>.png`` (see the module docstring); None if the env has no cells."""
    mine = {k: v for k, v in by_cell.items() if k[0] == env}
    if not mine:
        return None
    fig, axes, controllers = _grid(mine, metrics)
    for i, metric in enumerate(metrics):
        for j, controller in enumerate(controllers):
            ax = axes[i, j]
            matrices = {}
            for (_, c, policy), runs in mine.items():
                if c == controller:
                    values, common = episode_matrix(runs, metric)
                    if common:
                        matrices[policy] = values
            if matrices:
                low = min(float(m.min()) for m in matrices.values())
                high = max(float(m.max()) for m in matrices.values())
                taus = np.linspace(low, high if high > low else low + 1.0, 81)
                profiles, bands = performance_profile(matrices, taus, reps=reps)
                for policy, profile in profiles.items():
                    ax.plot(taus, profile, color=_color(policy), label=policy)
                    ax.fill_between(taus, bands[policy][0], bands[policy][1],
                                    color=_color(policy), alpha=0.2)
                ax.legend(fontsize=7)
            ax.set_title(f"{controller}: {metric}", fontsize=9)
            ax.set_xlabel(f"{metric} τ")
            ax.set_ylabel("fraction of episodes > τ")
    fig.suptitle(f"{env}: performance profiles over seeds × held-out episodes")
    fig.savefig(path, dpi=110)
    return path


def write_figures(out: str, results: Sequence[dict[str, Any]], reps: int = 2000) -> list[str]:
    """The curves and profile PNGs of every env in ``results`` into ``out``; their paths."""
    by_cell = cells(results)
    paths = []
    for env in dict.fromkeys(k[0] for k in by_cell):
        name = env_name(env)
        for make, stem in ((curves_figure, "curves"), (profile_figure, "profile")):
            path = make(env, by_cell, os.path.join(out, f"{stem}_{name}.png"), reps=reps)
            if path is not None:
                paths.append(path)
    return paths
