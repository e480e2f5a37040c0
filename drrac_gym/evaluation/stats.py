"""Statistics of the episode rows: mean, standard deviation and 95 % Student-t interval per
controller × policy × metric, and of the paired differences against a reference policy."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from drrac_gym import validation as check
from drrac_gym.metrics import METRIC_NAMES

#: Metrics summarised: every episode metric and the return.

SUMMARY_METRICS = (*METRIC_NAMES, "return")

_T975 = (12.706204736, 4.302652730, 3.182446305, 2.776445105, 2.570581836, 2.446911851,
         2.364624252, 2.306004135, 2.262157163, 2.228138852, 2.200985160, 2.178812830,
         2.160368656, 2.144786688, 2.131449546, 2.119905299, 2.109815578, 2.100922040,
         2.093024054, 2.085963447, 2.079613845, 2.073873068, 2.068657610, 2.063898562,
         2.059538553, 2.055529439, 2.051830516, 2.048407142, 2.045229642, 2.042272456)


def t_quantile_975(df: int) -> float:
    """0.975 quantile of Student's t with ``df`` degrees of freedom (exact table to 30, then the
    Cornish–Fisher expansion, error < 1e-6)."""
    df = check.positive_int("df", df)
    if df <= len(_T975):
        return _T975[df - 1]
    z, v = 1.959963984540054, float(df)
    return (z + (z**3 + z) / (4 * v) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * v**2)
            + (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / (384 * v**3)
            + (79 * z**9 + 776 * z**7 + 1482 * z**5 - 1920 * z**3 - 945 * z) / (92160 * v**4))


def _stats(values: Sequence[float]) -> dict[str, Any]:
    x = np.asarray(values, dtype=float)
    n = int(x.size)
    if n == 0:
        return {"n": 0, "mean": None, "std": None, "ci_low": None, "ci_high": None}
    mean = float(np.mean(x))
    if n == 1:
        return {"n": 1, "mean": mean, "std": None, "ci_low": None, "ci_high": None}
    std = float(np.std(x, ddof=1))
    half = t_quantile_975(n - 1) * std / math.sqrt(n)
    return {"n": n, "mean": mean, "std": std, "ci_low": mean - half, "ci_high": mean + half}


def _value(v: Any) -> float | None:
    if v is None:
        return None
    return float(v)


#: How the best scripted baseline is chosen: the highest mean of the first metric, ties broken
#: by the next (lexicographic): the settled success rate, then the return.
BEST_SCRIPTED_BY = ("success", "return")


def best_scripted(rows: Sequence[dict[str, Any]], controller: str, scripted: Sequence[str]
                  ) -> str | None:
    """The label among ``scripted`` (the scripted baselines' labels) that is best under
    ``controller`` by :data:`BEST_SCRIPTED_BY`: the highest mean success rate, of equal ones the
    highest mean return, of equal ones the first. A metric with no value on a label's rows ranks
    it lowest on that metric. None if none of the labels has rows."""
    keys: dict[str, tuple[float, ...]] = {}
    for label in scripted:
        mine = [r for r in rows if r["controller"] == controller and r["policy"] == label]
        if mine:
            keys[label] = tuple(_mean(mine, m) for m in BEST_SCRIPTED_BY)
    return max(keys, key=keys.__getitem__) if keys else None


def _mean(rows: Sequence[dict[str, Any]], metric: str) -> float:
    values = [float(v) for v in (r.get(metric) for r in rows) if v is not None]
    return float(np.mean(values)) if values else -math.inf


def summarize(rows: Sequence[dict[str, Any]], reference: str | None = None,
              scripted: Sequence[str] = ()) -> dict[str, Any]:
    """Statistics of the episode rows: ``{"summary": [...], "paired": [...], "reference": {...}}``.

    ``summary``: one record per controller × policy × metric (:data:`SUMMARY_METRICS`) with n,
    mean, std and the 95 % t-interval. ``paired``: per controller, each policy other than the
    reference against it, the same statistics of the per-episode differences policy − reference
    over the episodes where both values exist (the same reset seeds). ``reference`` maps each
    controller to its reference policy: ``reference`` if given, else the best scripted baseline
    under that controller (:func:`best_scripted` over the labels ``scripted``: success rate,
    then return), else the first policy.
    """
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    groups: dict[tuple[str, str], dict[int, dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["controller"], r["policy"]), {})[r["episode"]] = r
    summary, paired, references = [], [], {}
    for c in controllers:
        ref = reference or best_scripted(rows, c, scripted) or policies[0]
        references[c] = ref
        for p in policies:
            g = groups.get((c, p), {})
            for m in SUMMARY_METRICS:
                vals = [_value(r.get(m)) for r in g.values()]
                rec = {"controller": c, "policy": p, "metric": m}
                rec.update(_stats([v for v in vals if v is not None]))
                summary.append(rec)
        base = groups.get((c, ref), {})
        for p in policies:
            if p == ref:
                continue
            g = groups.get((c, p), {})
            for m in SUMMARY_METRICS:
                diffs = []
                for ep in sorted(set(g) & set(base)):
                    a, b = _value(g[ep].get(m)), _value(base[ep].get(m))
                    if a is not None and b is not None:
                        diffs.append(a - b)
                rec = {"controller": c, "policy": p, "reference": ref, "metric": m}
                rec.update(_stats(diffs))
                paired.append(rec)
    return {"reference": references, "summary": summary, "paired": paired}
