"""Statistics of a sweep with ``rliable`` (Agarwal et al. 2021): interquartile mean (IQM), mean
and median with stratified-bootstrap 95 % intervals, probability of improvement with its tie,
win and loss shares, and the data of the learning curves and performance profiles. The headline
comparison, the paired difference against the best scripted baseline with its two-way
bootstrap interval and verdict, is :mod:`drrac_gym.sweep.paired`; this module is the secondary
statistics.

Scores. A *cell* is (env, controller, policy). Each run of a cell was evaluated on the same E
held-out episodes (reset seeds eval_seed … eval_seed + E − 1); its *score* on a metric is the
mean of that metric over those episodes (episodes where it is None left out). Metrics:
:data:`AGGREGATE_METRICS`.

* **Learned cells** (one run per training seed): IQM, mean and median of the per-seed scores
  (``rliable.metrics.aggregate_iqm`` / ``aggregate_mean`` / ``aggregate_median`` of an
  (n_seeds × 1) score matrix: one task, the cell), with 95 % percentile intervals from
  ``rliable.library.get_interval_estimates`` (stratified bootstrap over the seeds). With one
  seed there is no interval (None). ``ci_over = "seeds"``: how much the training seed moves
  the cell, on these fixed episodes.
* **Scripted baselines** are deterministic: every "seed" would repeat the same run, so a cell
  has one run and one score, the mean over the E episodes; IQM, mean and median are that score.
  Its interval is the bootstrap interval of the episode mean (the E episodes resampled:
  ``get_interval_estimates`` on an (E × 1) matrix), i.e. what a different draw of held-out
  goals would change. ``ci_over = "episodes"``.

  The two kinds of interval answer different questions (the seed-to-seed spread on the same
  goals, the goal-to-goal spread of one run), so a learned interval beside a baseline interval
  says nothing about their difference: that is the paired difference's job.

Probability of improvement (``rliable.metrics.probability_of_improvement``) of a learned cell
over a scripted baseline of the same env and controller, *paired on the episodes*: the held-out
episodes are the tasks, the learned cell's (n_seeds × E) per-episode values against the
baseline's (1 × E); per episode the Mann–Whitney probability that a seed does better than the
baseline (ties count ½), averaged over the episodes. With one baseline run this is
``win_share + tie_share / 2`` over the (seed, episode) pairs, so it is reported with those
shares: when most pairs tie (a policy that fluctuates exactly as often as the baseline on most
episodes), a probability below ½ can sit beside a mean difference in the learned policy's
favour. "Better" is higher for success and return, lower for cost, fluctuation and self-motion
(:data:`HIGHER_IS_BETTER`). Its interval comes from rliable's stratified independent bootstrap
(seeds resampled within each episode; the episodes are fixed, so it leaves out what another
draw of goals would change; ``ci_over = "seeds"``), None with one seed. It is descriptive: the
verdicts come from the paired difference.

The bootstrap resamples with NumPy's global generator (rliable draws from it); each call here
seeds it with ``seed`` and restores its state afterwards, so the statistics are reproducible.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np

__all__ = ["AGGREGATE_METRICS", "HIGHER_IS_BETTER", "aggregate_rows", "baselines_of", "cells",
           "episode_matrix", "fast_improvement", "improvement_rows", "iqm_per_timestep",
           "learning_curve", "paired_values", "performance_profile", "shares"]

#: Metrics aggregated: the v1 settled success (0/1 per episode), the return, the cost (the
#: episode's degenerate joint travel, rad) and the fluctuation / self-motion metrics.
AGGREGATE_METRICS = ("success", "return", "cost", "fluctuation_count", "self_motion")
#: Direction of "better" per metric.
HIGHER_IS_BETTER = {"success": True, "return": True, "cost": False, "fluctuation_count": False,
                    "self_motion": False}


@contextmanager
def _seeded(seed: int) -> Iterator[None]:
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


def _interval(scores: Any, func: Callable[..., np.ndarray], reps: int, seed: int) -> np.ndarray:
    """The 95 % percentile interval (2 × k) of ``func`` by rliable's stratified bootstrap."""
    from rliable import library as rly  # the 'sweep' extra

    with _seeded(seed):
        _, intervals = rly.get_interval_estimates({"x": scores}, func, reps=reps,
                                                  confidence_interval_size=0.95)
    return np.asarray(intervals["x"], dtype=float)


def _aggregates(scores: np.ndarray) -> np.ndarray:
    from rliable import metrics  # the 'sweep' extra

    return np.array([metrics.aggregate_iqm(scores), metrics.aggregate_mean(scores),
                     metrics.aggregate_median(scores)])


def cells(results: Sequence[dict[str, Any]]) -> dict[tuple[str, str, str], list[dict[str, Any]]]:
    """The finished (``status == "ok"``) results by (env, controller, policy), in order."""
    out: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for result in results:
        if result.get("status") == "ok" and result.get("episodes"):
            spec = result["spec"]
            key = (spec["env"], spec["controller"], spec.get("algo") or spec["baseline"])
            out.setdefault(key, []).append(result)
    return out


def episode_matrix(runs: Sequence[dict[str, Any]], metric: str,
                   seeds: Sequence[int] | None = None) -> tuple[np.ndarray, list[int]]:
    """(n_runs × E') values of ``metric`` on the episodes (reset seeds) every run has a value on
    (and, if given, among ``seeds``), and those reset seeds in order."""
    tables = [{int(e["seed"]): e.get(metric) for e in run["episodes"]} for run in runs]
    common = sorted(set.intersection(*({s for s, v in t.items() if v is not None}
                                       for t in tables)))
    if seeds is not None:
        common = [s for s in common if s in set(seeds)]
    return np.array([[float(t[s]) for s in common] for t in tables]).reshape(len(runs), -1), common


def _row(key: tuple[str, str, str], kind: str, metric: str, n: int, n_episodes: int,
         point: np.ndarray, ci: np.ndarray | None, over: str | None) -> dict[str, Any]:
    env, controller, policy = key
    row = {"env": env, "controller": controller, "policy": policy, "kind": kind,
           "metric": metric, "n_seeds": n, "n_episodes": n_episodes,
           "iqm": float(point[0]), "mean": float(point[1]), "median": float(point[2])}
    for k, name in enumerate(("", "mean_", "median_")):
        row[f"{name}ci_low"] = None if ci is None else float(ci[0, k])
        row[f"{name}ci_high"] = None if ci is None else float(ci[1, k])
    row["ci_over"] = over
    return row


def aggregate_rows(results: Sequence[dict[str, Any]], metrics: Sequence[str] = AGGREGATE_METRICS,
                   reps: int = 2000, seed: int = 0) -> list[dict[str, Any]]:
    """One row per cell × metric: ``env``, ``controller``, ``policy``, ``kind`` (learned /
    scripted), ``metric``, ``n_seeds``, ``n_episodes``, ``iqm``, ``mean``, ``median``,
    ``ci_low`` / ``ci_high`` (95 % interval of the IQM), ``mean_ci_*``, ``median_ci_*`` and
    ``ci_over`` (see the module docstring)."""
    from rliable import metrics as rl_metrics  # the 'sweep' extra

    rows = []
    for key, runs in cells(results).items():
        learned = runs[0]["spec"].get("algo") is not None
        for metric in metrics:
            values, episodes = episode_matrix(runs, metric)
            if not episodes:
                continue
            if learned:
                scores = values.mean(axis=1).reshape(-1, 1)
                point = _aggregates(scores)
                ci = _interval(scores, _aggregates, reps, seed) if len(runs) > 1 else None
                rows.append(_row(key, "learned", metric, len(runs), len(episodes), point, ci,
                                 "seeds" if ci is not None else None))
            else:
                per_episode = values[0].reshape(-1, 1)
                point = np.repeat(rl_metrics.aggregate_mean(per_episode), 3)
                ci = (_interval(per_episode, lambda s: np.repeat(rl_metrics.aggregate_mean(s), 3),
                                reps, seed) if len(episodes) > 1 else None)
                rows.append(_row(key, "scripted", metric, 1, len(episodes), point, ci,
                                 "episodes" if ci is not None else None))
    return rows


def fast_improvement(scores_x: np.ndarray, scores_y: np.ndarray) -> float:
    """``rliable.metrics.probability_of_improvement`` (same value: the Mann–Whitney U statistic
    over the runs of each task, divided by the pairs, averaged over tasks), vectorised for the
    bootstrap. Shapes (n_x × tasks) and (n_y × tasks)."""
    x, y = scores_x[:, None, :], scores_y[None, :, :]
    per_task = (x > y).mean(axis=(0, 1)) + 0.5 * (x == y).mean(axis=(0, 1))
    return float(np.mean(per_task))


def baselines_of(by_cell: dict[tuple[str, str, str], list[dict[str, Any]]], env: str,
                 controller: str) -> dict[str, list[dict[str, Any]]]:
    """The scripted cells of (``env``, ``controller``) in ``by_cell`` (:func:`cells`): baseline
    name -> its runs (one), in order."""
    return {policy: runs for (e, c, policy), runs in by_cell.items()
            if (e, c) == (env, controller) and runs[0]["spec"].get("algo") is None}


def paired_values(runs: Sequence[dict[str, Any]], base: Sequence[dict[str, Any]], metric: str,
                  ) -> tuple[np.ndarray, np.ndarray]:
    """A learned cell's runs against a baseline's run on the episodes (reset seeds) all of them
    have a value of ``metric`` on: the learned (n_seeds × E) and the baseline's (E,) values,
    columns in reset-seed order (E = 0 if there are none)."""
    _, ours = episode_matrix(runs, metric)
    y, common = episode_matrix(base, metric, ours)
    x, _ = episode_matrix(runs, metric, common)
    return x, y[0] if len(y) else np.zeros(0)


def shares(x: np.ndarray, y: np.ndarray, higher_is_better: bool) -> tuple[float, float, float]:
    """(win, tie, loss) shares of the (seed, episode) pairs of ``x`` (n_seeds × E) against ``y``
    (E,): the fraction where the learned value is better, equal, worse. Their sum is 1 and the
    probability of improvement over a single baseline run is ``win + tie / 2``."""
    diff = (x - y[None, :]) * (1.0 if higher_is_better else -1.0)
    return float(np.mean(diff > 0)), float(np.mean(diff == 0)), float(np.mean(diff < 0))


def improvement_rows(results: Sequence[dict[str, Any]], metrics: Sequence[str] = AGGREGATE_METRICS,
                     reps: int = 2000, seed: int = 0) -> list[dict[str, Any]]:
    """Probability of improvement of every learned cell over every scripted baseline of its env
    and controller, per metric: ``env``, ``controller``, ``policy``, ``baseline``, ``metric``,
    ``better`` (``"higher"``/``"lower"``), ``n_seeds``, ``n_episodes``, ``probability``,
    ``ci_low``, ``ci_high`` (its 95 % interval over the seeds, None with one seed), ``ci_over``
    (``"seeds"`` or None) and :func:`shares` as ``win_share``, ``tie_share``, ``loss_share``."""
    from rliable import library as rly  # the 'sweep' extra
    from rliable import metrics as rl_metrics

    by_cell = cells(results)
    rows = []
    for (env, controller, policy), runs in by_cell.items():
        if runs[0]["spec"].get("algo") is None:
            continue
        for baseline, base in baselines_of(by_cell, env, controller).items():
            for metric in metrics:
                x, y = paired_values(runs, base, metric)
                if not y.size:
                    continue
                higher = HIGHER_IS_BETTER.get(metric, True)
                sign = 1.0 if higher else -1.0
                point = float(rl_metrics.probability_of_improvement(sign * x, sign * y[None, :]))
                ci = None
                if len(runs) > 1:
                    with _seeded(seed):
                        _, cis = rly.get_interval_estimates(
                            {"x": [sign * x, sign * y[None, :]]},
                            lambda a, b: np.array([fast_improvement(a, b)]), reps=reps)
                    ci = np.asarray(cis["x"], dtype=float).ravel()
                win, tie, loss = shares(x, y, higher)
                rows.append({"env": env, "controller": controller, "policy": policy,
                             "baseline": baseline, "metric": metric,
                             "better": "higher" if higher else "lower",
                             "n_seeds": len(runs), "n_episodes": int(y.size),
                             "probability": point,
                             "ci_low": None if ci is None else float(ci[0]),
                             "ci_high": None if ci is None else float(ci[1]),
                             "ci_over": None if ci is None else "seeds",
                             "win_share": win, "tie_share": tie, "loss_share": loss})
    return rows


def learning_curve(curves: Sequence[dict[int, float]], reps: int = 2000, seed: int = 0,
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """IQM across runs of a learning curve at the timesteps every run evaluated at, with its 95 %
    interval per timestep (rliable's stratified bootstrap of an (n_runs × 1 × T) matrix; None
    with one run). ``curves``: per run, timesteps -> value. Returns (timesteps (T,), IQM (T,),
    interval (2 × T) or None)."""
    from rliable import metrics as rl_metrics  # the 'sweep' extra

    steps = sorted(set.intersection(*(set(c) for c in curves))) if curves else []
    if not steps:
        return np.zeros(0), np.zeros(0), None
    scores = np.array([[c[t] for t in steps] for c in curves])[:, None, :]
    point = np.array([rl_metrics.aggregate_iqm(scores[:, :, t]) for t in range(len(steps))])
    band = _interval(scores, iqm_per_timestep, reps, seed) if len(curves) > 1 else None
    return np.asarray(steps), point, band


def iqm_per_timestep(scores: np.ndarray) -> np.ndarray:
    """``rliable.metrics.aggregate_iqm`` of ``scores[:, :, t]`` for every t (the 25 % trimmed
    mean of ``scipy.stats.trim_mean``), vectorised over t for the bootstrap. Shape
    (runs × tasks × T) -> (T,)."""
    flat = np.sort(scores.reshape(-1, scores.shape[-1]), axis=0)
    cut = int(0.25 * flat.shape[0])
    return flat[cut:flat.shape[0] - cut].mean(axis=0)


def _score_distribution(scores: np.ndarray, taus: np.ndarray) -> np.ndarray:
    """Fraction of the entries of ``scores`` above each τ: rliable's ``score_distributions``
    (the default profile of ``create_performance_profile``), vectorised."""
    return (np.asarray(scores).reshape(-1, 1) > np.asarray(taus).reshape(1, -1)).mean(axis=0)


def performance_profile(matrices: dict[str, np.ndarray], taus: np.ndarray, reps: int = 2000,
                        seed: int = 0) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Score distributions (fraction of run × episode values above each τ) of each policy's
    (n_runs × E) per-episode matrix, with 95 % bands (``rliable.library.
    create_performance_profile``: runs resampled within each episode)."""
    from rliable import library as rly  # the 'sweep' extra

    with _seeded(seed):
        return rly.create_performance_profile(matrices, taus, reps=reps,
                                              custom_profile_func=_score_distribution)
