"""The Markdown tables and generated sentences of a sweep's statistics, shared by ``aggregate.md``
(:mod:`drrac_gym.sweep.report`) and the README block (:mod:`drrac_gym.sweep.publish`): the
paired-difference table that leads (:func:`paired_table`, :func:`paired_sentences`), the IQM
table with the population of each interval named (:func:`iqm_table`) and the probability of
improvement with its win / tie / loss shares (:func:`improvement_table`). Every verdict and
sentence about a result is generated from an interval of the rows."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from tabulate import tabulate

from drrac_gym.sweep.paired import VERDICT_ORDER

__all__ = ["IMPROVEMENT_NOTE", "IQM_NOTE", "NOTES", "PAIRED_NOTE", "env_statistics",
           "improvement_table", "iqm_table", "number", "paired_sentences", "paired_table"]

PAIRED_NOTE = (
    "Per learned cell: the paired mean difference learned − best scripted baseline of the same "
    "env and controller (best: the highest mean success rate, ties broken by the highest mean "
    "return), on the same held-out episodes, with its 95 % interval from a two-way bootstrap "
    "(training seeds and episodes resampled together, one episode draw shared by all seeds: "
    "`drrac_gym.sweep.paired`). A metric's difference is **better** or **worse** when its "
    "interval excludes 0 (for cost, fluctuation and self-motion lower is better), else no "
    "verdict is written. The cell's verdict is the first of success, then return, whose "
    "interval excludes 0; if neither does, no difference.")
IQM_NOTE = (
    "Secondary: per cell, the IQM of the per-seed scores (each run's mean over the held-out "
    "episodes) with a 95 % interval over what the *interval over* column names: for learned "
    "cells the training seeds (rliable's stratified bootstrap, the episodes fixed), for the "
    "deterministic scripted baselines the episodes. The two answer different questions and are "
    "not comparable with each other: the paired differences above are the comparison.")
IMPROVEMENT_NOTE = (
    "Probability of improvement (rliable, paired on the held-out episodes; ties count ½) with its "
    "95 % interval over the seeds (the episodes fixed), and the shares of (seed, episode) pairs "
    "won, tied and lost by the learned policy. Descriptive: with most pairs tied, a probability "
    "below ½ can sit beside a mean difference in the learned policy's favour; the verdicts come "
    "from the paired differences.")


def number(x: float | None) -> str:
    """``x`` to 3 significant digits (``"–"`` for None, no ``-0``)."""
    return "–" if x is None else f"{x + 0.0:.3g}"


def _with_interval(value: float, low: float | None, high: float | None) -> str:
    text = number(value)
    return text if low is None else f"{text} [{number(low)}, {number(high)}]"


def _table(rows: Sequence[Sequence[Any]], headers: Sequence[str]) -> str:
    return tabulate(rows, headers=headers, tablefmt="github", disable_numparse=True)


def _cells(paired: Sequence[dict[str, Any]], env: str) -> dict[tuple, dict[str, dict[str, Any]]]:
    out: dict[tuple, dict[str, dict[str, Any]]] = {}
    for r in paired:
        if r["env"] == env:
            key = (r["controller"], r["policy"], r["n_seeds"], r["baseline"])
            out.setdefault(key, {})[r["metric"]] = r
    return out


def _overall(mine: dict[str, dict[str, Any]]) -> str:
    first = next(iter(mine.values()))
    verdict, metric = first["cell_verdict"], first["deciding_metric"]
    return verdict if metric is None else f"{verdict} ({metric})"


def paired_table(paired: Sequence[dict[str, Any]], env: str, metrics: Sequence[str]) -> str:
    """The paired rows (:func:`~drrac_gym.sweep.paired.paired_rows`) of ``env``: per learned
    cell, its baseline, the mean difference [95 % interval] of each of ``metrics`` with its
    verdict (bold, when the interval excludes 0) and the cell's verdict."""
    table = []
    for (controller, policy, n, baseline), mine in _cells(paired, env).items():
        values = []
        for m in metrics:
            r = mine.get(m)
            text = "–" if r is None else _with_interval(r["mean_difference"], r["ci_low"],
                                                        r["ci_high"])
            if r is not None and r["verdict"] != "no difference":
                text += f" **{r['verdict']}**"
            values.append(text)
        table.append((controller, policy, n, baseline, *values, _overall(mine)))
    return _table(table, ("controller", "learned", "seeds", "vs best scripted",
                          *[f"Δ {m}" for m in metrics], "verdict"))


def _clause(r: dict[str, Any]) -> str:
    return f"Δ {r['metric']} {_with_interval(r['mean_difference'], r['ci_low'], r['ci_high'])}"


def paired_sentences(paired: Sequence[dict[str, Any]], env: str) -> list[str]:
    """One generated sentence per learned cell of ``env``: its verdict against its baseline and
    the differences [95 % intervals] of :data:`~drrac_gym.sweep.paired.VERDICT_ORDER` behind it
    (those before the deciding metric, whose intervals contain 0, named as no difference)."""
    lines = []
    for (controller, policy, n, baseline), mine in _cells(paired, env).items():
        shown = [mine[m] for m in VERDICT_ORDER if m in mine]
        deciding = next(iter(mine.values()))["deciding_metric"]
        head = f"- `{policy}` under {controller} ({n} seed{'s' if n != 1 else ''}) "
        if deciding is None:
            lines.append(head + f"shows no difference from `{baseline}`: "
                         + ", ".join(_clause(r) for r in shown) + ", no interval excludes 0.")
            continue
        before = shown[:[r["metric"] for r in shown].index(deciding)]
        text = head + f"is {mine[deciding]['verdict']} than `{baseline}`: {_clause(mine[deciding])}"
        if before:
            text += "; no difference in " + ", ".join(_clause(r) for r in before)
        lines.append(text + ".")
    return lines


def iqm_table(rows: Sequence[dict[str, Any]], env: str, metrics: Sequence[str]) -> str:
    """The aggregate rows of ``env``: per controller × policy, seeds, what the intervals are over,
    and the IQM [95 % interval] of each of ``metrics``."""
    cells: dict[tuple[str, str], dict[str, Any]] = {}
    for r in rows:
        if r["env"] == env and r["metric"] in metrics:
            entry = cells.setdefault((r["controller"], r["policy"]),
                                     {"n": r["n_seeds"], "over": r["ci_over"] or "–"})
            entry[r["metric"]] = _with_interval(r["iqm"], r["ci_low"], r["ci_high"])
    table = [(c, p, v["n"], v["over"], *[v.get(m, "–") for m in metrics])
             for (c, p), v in cells.items()]
    return _table(table, ("controller", "policy", "seeds", "interval over", *metrics))


def improvement_table(improvements: Sequence[dict[str, Any]], env: str) -> str:
    """The probability-of-improvement rows ``improvements`` of ``env``, one line per learned
    cell × baseline × metric: the probability [95 % interval] and the win / tie / loss shares."""
    table = [(r["controller"], r["policy"], r["baseline"], f"{r['metric']} {r['better']}",
              _with_interval(r["probability"], r["ci_low"], r["ci_high"]),
              f"{r['win_share']:.2f}", f"{r['tie_share']:.2f}", f"{r['loss_share']:.2f}")
             for r in improvements if r["env"] == env]
    return _table(table, ("controller", "learned", "baseline", "better is", "P(improvement)",
                          "won", "tied", "lost"))


#: The notes that explain the three tables, in the order :func:`env_statistics` writes them.
NOTES = (PAIRED_NOTE, IQM_NOTE, IMPROVEMENT_NOTE)


def env_statistics(rows: Sequence[dict[str, Any]], improvements: Sequence[dict[str, Any]],
                   paired: Sequence[dict[str, Any]], env: str, metrics: Sequence[str],
                   level: int = 3, best_only: bool = False) -> list[str]:
    """The Markdown lines of ``env``'s statistics under headings of ``level``: the paired table
    and its sentences (if ``env`` has learned cells), the IQM table, the probability of
    improvement (with ``best_only`` only against each cell's paired baseline), each on those of
    ``metrics`` that ``env`` has aggregate rows of."""
    hashes = "#" * level
    metrics = [m for m in metrics if any(r["env"] == env and r["metric"] == m for r in rows)]
    lines = []
    mine = [r for r in paired if r["env"] == env and r["metric"] in metrics]
    if mine:
        lines += [f"{hashes} Learned − best scripted baseline", "",
                  paired_table(mine, env, metrics), "", *paired_sentences(paired, env), ""]
    lines += [f"{hashes} IQM across seeds", "", iqm_table(rows, env, metrics), ""]
    best = {(r["env"], r["controller"], r["policy"], r["baseline"]) for r in paired}
    shown = [r for r in improvements if r["env"] == env and r["metric"] in metrics and (
        not best_only or (r["env"], r["controller"], r["policy"], r["baseline"]) in best)]
    if shown:
        lines += [f"{hashes} Probability of improvement", "", improvement_table(shown, env), ""]
    return lines
