"""The outputs of an evaluation: ``episodes.csv``, ``summary.csv``, ``summary.json`` and
``summary.md``, and the controller × policy tables printed in the terminal."""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Sequence
from typing import Any

from tabulate import tabulate

from drrac_gym.evaluation.config import EvalConfig

#: Metrics shown in the printed / markdown table (all are in the CSV and JSON files).
TABLE_METRICS = (
    "success",
    "return",
    "cost",
    "fluctuation_count",
    "self_motion",
    "excess_distance",
    "success_time",
    "numerical_failure",
)


def _fmt(rec: dict[str, Any]) -> str:
    if rec["mean"] is None:
        return "–"
    if rec["ci_low"] is None:
        return f"{rec['mean']:.3g}"
    half = 0.5 * (rec["ci_high"] - rec["ci_low"])
    return f"{rec['mean']:.3g} ± {half:.2g}"


def format_table(
    stats: dict[str, Any], fmt: str = "simple", metrics: Sequence[str] = TABLE_METRICS,
    kind: str = "summary",
) -> str:
    """The controller × policy table (mean ± 95 % half-width) of ``stats[kind]`` (``"summary"``
    or ``"paired"``), via tabulate."""
    cells: dict[tuple[str, str], dict[str, str]] = {}
    for rec in stats[kind]:
        if rec["metric"] in metrics:
            cells.setdefault((rec["controller"], rec["policy"]), {})[rec["metric"]] = _fmt(rec)
    rows = [(c, p if kind == "summary" else f"{p} − {stats['reference'][c]}",
             *[v.get(m, "–") for m in metrics]) for (c, p), v in cells.items()]
    return tabulate(rows, headers=("controller", "policy", *metrics), tablefmt=fmt,
                    disable_numparse=True)


def csv_value(v: Any) -> Any:
    """A value as ``episodes.csv`` holds it (None as empty, floats by ``repr``)."""
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return v


def _write_csv(path: str, records: Sequence[dict[str, Any]]) -> None:
    fields = list(dict.fromkeys(k for r in records for k in r))
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        for r in records:
            writer.writerow({k: csv_value(r.get(k)) for k in fields})


def write_outputs(
    rows: Sequence[dict[str, Any]], stats: dict[str, Any], out_dir: str,
    config: EvalConfig | None = None,
) -> list[str]:
    """Write episodes.csv, summary.csv, summary.json and summary.md; return their paths."""
    os.makedirs(out_dir, exist_ok=True)
    paths = [os.path.join(out_dir, n)
             for n in ("episodes.csv", "summary.csv", "summary.json", "summary.md")]
    _write_csv(paths[0], rows)
    summary_rows = [{"kind": "mean", "reference": "", **r} for r in stats["summary"]]
    summary_rows += [{"kind": "paired_difference", **r} for r in stats["paired"]]
    order = ("kind", "controller", "policy", "reference", "metric", "n", "mean", "std",
             "ci_low", "ci_high")
    _write_csv(paths[1], [{k: r.get(k) for k in order} for r in summary_rows])
    payload = {"config": None if config is None else config.record(), "confidence": 0.95, **stats}
    with open(paths[2], "w") as f:
        json.dump(payload, f, indent=2, default=str)
        f.write("\n")
    with open(paths[3], "w") as f:
        f.write(markdown_report(stats, config))
    return paths


def reference_text(stats: dict[str, Any]) -> str:
    """Which policy each controller's paired differences are against, in words."""
    return ", ".join(f"`{ref}` ({c})" for c, ref in stats["reference"].items())


def markdown_report(stats: dict[str, Any], config: EvalConfig | None = None) -> str:
    lines = []
    if config is not None:
        title = (f"# {config.env_id}: {config.episodes} paired episodes per controller × policy "
                 f"(reset seeds {config.seed}…{config.seed + config.episodes - 1})")
        lines += [title, ""]
    lines += ["Mean ± 95 % t-interval half-width.", "", format_table(stats, "github"), ""]
    if stats["paired"]:
        lines += [f"Paired differences against {reference_text(stats)} (same episodes).", "",
                  format_table(stats, "github", kind="paired"), ""]
    return "\n".join(lines)
