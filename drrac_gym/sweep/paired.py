"""The headline comparison of a sweep: each learned cell against the best scripted baseline of
its (env, controller), as a paired mean difference on the same held-out episodes with a two-way
bootstrap 95 % interval, and the verdict that interval implies.

**Paired differences.** A learned cell has S training seeds, each evaluated on the same E
held-out episodes (reset seeds) as the baseline, a deterministic single run. On a metric the
differences are ``d[s, e] = learned[s, e] − baseline[e]`` (S × E), and the headline is their mean,
the learned policy's mean minus the baseline's on the same goals.

**Two-way (pigeonhole) bootstrap.** Its interval must cover both sources of chance: another draw
of training seeds and another draw of held-out goals. A replicate draws S seeds with replacement
and E episodes with replacement, *one* episode resample shared by all the resampled seeds, and
takes the mean of ``d[s*_i, e*_j]`` over the S × E crossed pairs (Owen 2007, "The pigeonhole
bootstrap", Ann. Appl. Stat. 1(2)). The factors are crossed, not nested: every seed plays the
same episodes, so an episode's effect (a hard goal is hard for every seed) is shared by all
seeds. Read literally, "resample the seeds, then the episodes within each seed" would draw a
fresh episode resample per seed; that averages the shared episode effect over S independent
draws, shrinks its variance by 1/S and under-covers (the tests measure it). The crossed
resample keeps it whole. The percentile interval of ``reps`` replicates is mildly conservative
for the residual (Owen: its variance is counted about three times rather than once) and a little
narrow for the seed effect when the seeds are few (a bootstrap of S values has (S − 1)/S of
their variance, and normal rather than Student quantiles). On crossed synthetic sweeps of
S = 10 seeds × E = 30 episodes it covers the true mean difference 95 % of the time when the
episode and residual parts dominate (seed, episode and residual standard deviations 0.5, 1,
1.5; the nested resample: 83 %), 92 % with equal ones, 89 % with equal ones and S = 5. In the
sweeps of ``docs/learned`` the episodes carry most of the variance of the mean difference (half
to all of it; the seeds up to 41 % in the 5-seed SAC cells).

With S = 1 (one shipped policy) the seed draw is trivial and it is the episode bootstrap: the
interval is then about that policy, not about its training algorithm.

Resampling is vectorised: the replicates' index arrays (reps × S seeds, reps × E episodes) are
turned into counts and the replicate means are ``w d vᵀ / (S E)``, exactly the mean of the
gathered reps × S × E array without building it. The generator is a seeded
:class:`numpy.random.Generator`, no global state.

**Verdicts.** Per metric: ``"better"`` when the 95 % interval lies entirely on the side of 0 that
is better for that metric (:data:`~drrac_gym.sweep.stats.HIGHER_IS_BETTER`: above 0 for
success and return, below 0 for cost, fluctuation and self-motion), ``"worse"`` when it lies
entirely on the other side, else ``"no difference"``. The interval always contains the mean
difference (the bootstrap distribution of a mean is centred on it; the interval is widened to
it if a percentile ever fell short), so a verdict's sign always agrees with the mean difference.
A cell's overall verdict is lexicographic over :data:`VERDICT_ORDER` (success, then return): the
first of these metrics whose interval excludes 0 decides; if neither does, ``"no difference"``.

The best scripted baseline is :func:`drrac_gym.evaluation.stats.best_scripted`'s rule (the
highest mean success rate, ties broken by the highest mean return), on the baselines' held-out
episodes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from drrac_gym.evaluation.stats import best_scripted
from drrac_gym.sweep.stats import (
    AGGREGATE_METRICS,
    HIGHER_IS_BETTER,
    baselines_of,
    cells,
    paired_values,
)

__all__ = ["CI_OVER", "VERDICT_ORDER", "best_baseline", "cell_verdict", "ci_over",
           "paired_interval", "paired_rows", "two_way_bootstrap", "verdict"]

#: The metrics whose verdicts decide a cell's overall verdict, in order (lexicographic).
VERDICT_ORDER = ("success", "return")
#: ``ci_over`` of a paired row of several seeds: its interval resamples both factors.
CI_OVER = "seeds x episodes"


def ci_over(n_seeds: int) -> str:
    """What a paired interval of ``n_seeds`` seeds resamples: :data:`CI_OVER`, or with one seed
    (the seed draw trivial) ``"episodes"``."""
    return CI_OVER if n_seeds > 1 else "episodes"


def two_way_bootstrap(d: np.ndarray, reps: int, rng: np.random.Generator) -> np.ndarray:
    """Means of ``reps`` pigeonhole-bootstrap replicates of ``d`` (S seeds × E episodes): per
    replicate, E episodes drawn with replacement (first, so with S = 1 this is exactly the
    episode bootstrap on the same generator) and S seeds drawn with replacement, the mean over
    all S × E (seed, episode) pairs of the draws. Returns shape (reps,)."""
    d = np.asarray(d, dtype=float)
    if d.ndim != 2 or 0 in d.shape:
        raise ValueError(f"d: expected a non-empty (seeds × episodes) matrix, got shape {d.shape}")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng: expected a numpy.random.Generator, got {type(rng).__name__}")
    n_seeds, n_episodes = d.shape
    episodes = rng.integers(0, n_episodes, (reps, n_episodes))
    seeds = rng.integers(0, n_seeds, (reps, n_seeds))
    offset = np.arange(reps)[:, None]
    v = np.bincount((episodes + n_episodes * offset).ravel(),
                    minlength=reps * n_episodes).reshape(reps, n_episodes)
    w = np.bincount((seeds + n_seeds * offset).ravel(),
                    minlength=reps * n_seeds).reshape(reps, n_seeds)
    return np.einsum("rs,se,re->r", w, d, v) / (n_seeds * n_episodes)


def paired_interval(d: np.ndarray, reps: int = 2000, seed: int = 0,
                    ) -> tuple[float, float | None, float | None]:
    """(mean, low, high) of the S × E differences ``d``: the mean and the 2.5 / 97.5 percentiles of
    :func:`two_way_bootstrap` (``reps`` replicates, generator seeded with ``seed``), widened to
    contain the mean. With fewer than 2 episodes there is no interval (None, None)."""
    d = np.asarray(d, dtype=float)
    mean = float(d.mean())
    if d.ndim != 2 or d.shape[1] < 2:
        return mean, None, None
    low, high = np.percentile(two_way_bootstrap(d, reps, np.random.default_rng(seed)), [2.5, 97.5])
    return mean, min(float(low), mean), max(float(high), mean)


def verdict(row: dict[str, Any]) -> str:
    """``"better"``, ``"worse"`` or ``"no difference"`` of a paired row (``ci_low``, ``ci_high``
    of learned − baseline; ``better``: ``"higher"`` or ``"lower"``): better when the interval
    excludes 0 on the side that is better, worse when on the other, else (or without an
    interval) no difference."""
    low, high = row["ci_low"], row["ci_high"]
    if low is None or low <= 0 <= high:
        return "no difference"
    return "better" if (low > 0) == (row["better"] == "higher") else "worse"


def cell_verdict(rows: Sequence[dict[str, Any]]) -> tuple[str, str | None]:
    """(verdict, deciding metric) of one learned cell from its paired rows: the first metric of
    :data:`VERDICT_ORDER` whose :func:`verdict` is not ``"no difference"`` decides; if none,
    ``("no difference", None)``."""
    by_metric = {r["metric"]: verdict(r) for r in rows}
    for metric in VERDICT_ORDER:
        if by_metric.get(metric, "no difference") != "no difference":
            return by_metric[metric], metric
    return "no difference", None


def best_baseline(baselines: dict[str, list[dict[str, Any]]], controller: str) -> str | None:
    """The best of ``baselines`` (name -> its runs, :func:`~drrac_gym.sweep.stats.baselines_of`)
    by :func:`~drrac_gym.evaluation.stats.best_scripted` on their held-out episodes."""
    rows = [{**episode, "controller": controller, "policy": name}
            for name, runs in baselines.items() for run in runs for episode in run["episodes"]]
    return best_scripted(rows, controller, list(baselines))


def paired_rows(results: Sequence[dict[str, Any]], metrics: Sequence[str] = AGGREGATE_METRICS,
                reps: int = 2000, seed: int = 0) -> list[dict[str, Any]]:
    """One row per learned cell × metric (the rows of ``paired.json``): ``env``, ``controller``,
    ``policy``, ``baseline`` (the cell's :func:`best_baseline`), ``metric``, ``better``
    (``"higher"``/``"lower"``), ``n_seeds``, ``n_episodes`` (the episodes both have values on),
    ``learned_mean``, ``baseline_mean``, ``mean_difference`` (learned − baseline), ``ci_low``,
    ``ci_high`` (its 95 % two-way bootstrap interval, :func:`paired_interval`; None with fewer
    than 2 episodes), ``ci_over`` (:func:`ci_over`; None without an interval), ``verdict``
    (this metric's) and the cell's ``cell_verdict`` and ``deciding_metric``
    (:func:`cell_verdict`). Each comparison's generator is seeded with ``seed``, so a cell's
    metrics share their resamples."""
    by_cell = cells(results)
    out = []
    for (env, controller, policy), runs in by_cell.items():
        if runs[0]["spec"].get("algo") is None:
            continue
        baselines = baselines_of(by_cell, env, controller)
        baseline = best_baseline(baselines, controller)
        if baseline is None:
            continue
        mine = []
        for metric in metrics:
            x, y = paired_values(runs, baselines[baseline], metric)
            if not y.size:
                continue
            mean, low, high = paired_interval(x - y[None, :], reps, seed)
            row = {"env": env, "controller": controller, "policy": policy,
                   "baseline": baseline, "metric": metric,
                   "better": "higher" if HIGHER_IS_BETTER.get(metric, True) else "lower",
                   "n_seeds": len(runs), "n_episodes": int(y.size),
                   "learned_mean": float(x.mean()), "baseline_mean": float(y.mean()),
                   "mean_difference": mean, "ci_low": low, "ci_high": high,
                   "ci_over": None if low is None else ci_over(len(runs))}
            mine.append(row | {"verdict": verdict(row)})
        overall, deciding = cell_verdict(mine)
        out += [row | {"cell_verdict": overall, "deciding_metric": deciding} for row in mine]
    return out
