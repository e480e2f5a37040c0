"""A finished sweep made public: the README's *Learned vs scripted* section
(:func:`readme_section`, written between its markers by :func:`update_readme`) and each learned
cell's best seed copied into the pretrained folder (:func:`ship_best_seeds`).

Both read only the sweep's folder (``aggregate.json``, ``improvement.json``, ``paired.json``,
``runs``), so ``drrac-gym sweep --aggregate-only --out docs/learned --readme README.md --ship
agents/pretrained`` regenerates them from the committed results.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Sequence
from typing import Any

from drrac_gym.errors import InvalidArgumentError
from drrac_gym.evaluation import summarize
from drrac_gym.sweep.report import best_seeds, sweep_cost
from drrac_gym.sweep.spec import env_name
from drrac_gym.sweep.store import collect
from drrac_gym.sweep.tables import NOTES, env_statistics

__all__ = ["BEGIN", "END", "SHOWN", "readme_section", "ship_best_seeds", "update_readme"]

BEGIN = "<!-- learned-vs-scripted:begin -->"
END = "<!-- learned-vs-scripted:end -->"
#: The metrics of the README's tables (every metric and baseline is in ``aggregate.md``).
SHOWN = ("success", "return", "cost", "fluctuation_count")


def _cost(results: Sequence[dict[str, Any]]) -> str:
    cost = sweep_cost(results)
    return (f"{cost.learned} training runs ({cost.steps:,} env steps) and "
            f"{len(cost.ok) - cost.learned} baseline evaluations, {cost.hours:.2f} CPU hours "
            "(each run on one CPU).")


def _load(out: str, name: str) -> list[dict[str, Any]]:
    with open(os.path.join(out, name)) as f:
        return json.load(f)


def readme_section(out: str) -> str:
    """The Markdown between :data:`BEGIN` and :data:`END`, from the sweep's ``aggregate.json``,
    ``improvement.json`` and ``paired.json``: the notes of :mod:`~drrac_gym.sweep.tables`, the
    cost, and per env on :data:`SHOWN` the paired differences with their generated sentences,
    the IQM table and the probability of improvement against each learned cell's best scripted
    baseline (:func:`~drrac_gym.sweep.tables.env_statistics`)."""
    rows, improvements, paired = (_load(out, name) for name in
                                  ("aggregate.json", "improvement.json", "paired.json"))
    rel = out.rstrip("/")
    lines = [BEGIN, "",
             (f"Generated from `{rel}/` by `drrac-gym sweep --aggregate-only --out {rel} --readme "
              f"README.md`; do not edit by hand. Metrics shown: {', '.join(SHOWN)}; the "
              "probability of improvement against each learned cell's best scripted baseline "
              f"only (`{rel}/aggregate.md` has every metric and baseline)."), ""]
    for note in NOTES:
        lines += [note, ""]
    lines += [f"Cost: {_cost(collect(out))}", ""]
    for env in dict.fromkeys(r["env"] for r in rows):
        lines += [f"### {env_name(env)}", ""]
        lines += env_statistics(rows, improvements, paired, env, SHOWN, level=4, best_only=True)
    return "\n".join([*lines, END])


def update_readme(path: str, section: str) -> None:
    """Replace the text from :data:`BEGIN` to :data:`END` in ``path`` by ``section``."""
    with open(path) as f:
        text = f.read()
    start, stop = text.find(BEGIN), text.find(END)
    if start < 0 or stop < start:
        raise InvalidArgumentError(f"--readme: {path!r} has no {BEGIN} … {END} block to replace")
    with open(path, "w") as f:
        f.write(text[:start] + section + text[stop + len(END):])


def _evaluation(run: dict[str, Any]) -> dict[str, Any]:
    """A manifest's ``evaluation`` (as ``drrac-gym train --final-eval-episodes`` writes it) from
    the sweep's held-out episodes of ``run``."""
    spec = run["spec"]
    rows = [{**e, "env": spec["env"], "controller": spec["controller"]} for e in run["episodes"]]
    stats = summarize(rows)["summary"]
    return {"episodes": len(rows), "seed": spec["eval_seed"],
            "summary": {r["metric"]: {k: r[k] for k in ("n", "mean", "ci_low", "ci_high")}
                        for r in stats}}


def ship_best_seeds(out: str, dest: str) -> list[str]:
    """Copy each learned cell's best seed (:func:`~drrac_gym.sweep.report.best_seeds`) into
    ``dest`` as ``<algo>_<env>_<controller>.zip`` with its ``_vecnormalize.pkl`` and its
    manifest (``.json``), the manifest gaining ``evaluation`` (the sweep's held-out episodes)
    and ``sweep``: the folder, the cell's seeds, the seed shipped and its mean held-out return.
    Returns the paths written."""
    results = collect(out)
    written = []
    for m in best_seeds(results):
        stem = os.path.join(dest, f"{m['policy']}_{env_name(m['env'])}_{m['controller']}")
        seeds = sorted(r["spec"]["seed"] for r in results if r.get("status") == "ok"
                       and (r["spec"]["env"], r["spec"]["controller"], r["spec"].get("algo"))
                       == (m["env"], m["controller"], m["policy"]))
        shutil.copyfile(os.path.join(m["folder"], "model.zip"), f"{stem}.zip")
        written.append(f"{stem}.zip")
        stats = os.path.join(m["folder"], "model_vecnormalize.pkl")
        if os.path.isfile(stats):
            shutil.copyfile(stats, f"{stem}_vecnormalize.pkl")
            written.append(f"{stem}_vecnormalize.pkl")
        with open(os.path.join(m["folder"], "manifest.json")) as f:
            manifest = json.load(f)
        run = next(r for r in results if r["folder"] == m["folder"])
        manifest["evaluation"] = _evaluation(run)
        manifest["sweep"] = {"folder": os.path.relpath(m["folder"], out), "seeds": seeds,
                             "shipped_seed": m["seed"], "selection": "best held-out success rate, then return",
                             "mean_return": m["score"]}
        with open(f"{stem}.json", "w") as f:
            json.dump(manifest, f, indent=1)
            f.write("\n")
        written.append(f"{stem}.json")
    return written
