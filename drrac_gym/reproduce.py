"""Re-run the paper's scenarios and check its claims (``drrac-gym reproduce``).

Each claim compares a measured quantity under DARAC and DRRAC with a criterion; the thresholds
sit an order of magnitude or more away from what the ideal simulation gives, so a claim fails
only when the behaviour changes, not when a digit does.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from drrac_gym import figures
from drrac_gym.scenarios import TWO_LINK_OUTSIDE, TWO_LINK_SINGULAR, ScenarioRun, run_scenario

#: Controllers compared in every scenario.
COMPARED = ("darac", "drrac")
#: Time after which the two-link tip has settled onto the boundary under both laws (s).
SETTLED_AFTER = 0.5


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, measured under both laws."""

    scenario: str
    claim: str
    quantity: str
    darac: float
    drrac: float
    criterion: str
    passed: bool


def two_link_summary(run: ScenarioRun) -> dict[str, float | None]:
    """The Fig. 3/4 quantities of one run: first singular contact (σ_min < 0.02), RMS of
    |v_minᵀq̇| and range of the tip error after :data:`SETTLED_AFTER`, final distance."""
    t, sigma_min = run.trace["time"], run.trace["sigma_min"]
    late = t >= SETTLED_AFTER
    contact = np.flatnonzero(sigma_min < 0.02)
    return {
        "first_singular_contact_s": float(t[contact[0]]) if contact.size else None,
        "degenerate_speed_rms_after_0.5s": float(np.sqrt(np.mean(run.trace["degenerate_speed"][late] ** 2))),
        "error_range_after_0.5s_m": float(np.ptp(run.error[late])),
        "final_distance_m": float(run.final_info["distance"]),
    }


def _claim(scenario: str, claim: str, quantity: str, values: dict[str, float], criterion: str,
           test: Callable[[float, float], bool]) -> Claim:
    return Claim(scenario, claim, quantity, values["darac"], values["drrac"], criterion,
                 bool(test(values["darac"], values["drrac"])))


def two_link_claims(duration: float | None = None, out_dir: str | None = None
                    ) -> tuple[list[Claim], dict[str, dict]]:
    """Run Figs. 3/4 and 5 under DARAC and DRRAC; return the claims and the Fig. 3/4 summaries.
    With ``out_dir``, also draw ``two_link_outside.png`` and ``two_link_singular.png``."""
    outside = {c: run_scenario(TWO_LINK_OUTSIDE, c, duration) for c in COMPARED}
    singular = {c: run_scenario(TWO_LINK_SINGULAR, c, duration) for c in COMPARED}
    if out_dir is not None:
        figures.fluctuation_figure(outside, os.path.join(out_dir, "two_link_outside.png"),
                                   TWO_LINK_OUTSIDE.description)
        figures.error_figure(singular, os.path.join(out_dir, "two_link_singular.png"),
                             TWO_LINK_SINGULAR.description)
    summary = {c: two_link_summary(r) for c, r in outside.items()}
    pick = lambda key: {c: summary[c][key] for c in COMPARED}
    name = TWO_LINK_OUTSIDE.name
    claims = [
        _claim(name, "both laws reach the singular point (0, 1) at about 0.25–0.3 s",
               "first σ_min < 0.02 (s)", pick("first_singular_contact_s"),
               "0.2 s ≤ t ≤ 0.35 s for both",
               lambda a, b: all(x is not None and 0.2 <= x <= 0.35 for x in (a, b))),
        _claim(name, "DARAC leaves v_minᵀq̇ undamped; DRRAC damps it to zero",
               "RMS |v_minᵀq̇| after 0.5 s (rad/s)", pick("degenerate_speed_rms_after_0.5s"),
               "DARAC > 1, DRRAC < 0.01", lambda a, b: a > 1.0 and b < 0.01),
        _claim(name, "DARAC fluctuates around the singular point; DRRAC does not",
               "range of the tip error after 0.5 s (m)", pick("error_range_after_0.5s_m"),
               "DARAC > 5e-4, DRRAC < 1e-5", lambda a, b: a > 5e-4 and b < 1e-5),
    ]
    final = {c: float(r.final_info["distance"]) for c, r in singular.items()}
    claims.append(_claim(
        TWO_LINK_SINGULAR.name, "for a target at the singular point DRRAC converges more slowly",
        "tip error at the end (m)", final, "DRRAC > 10 × DARAC and DRRAC < 1 cm",
        lambda a, b: b > 10.0 * a and b < 0.01))
    return claims, summary


#: Runs beyond the paper on the Fig. 3/4 scenario: (label, controller, env kwargs).
BEYOND_PAPER = (
    ("rac", "rac", {}),
    ("wampler_leifer", "wampler_leifer", {}),
    ("darac, torque held over Δt", "darac", {"torque_hold": "control"}),
    ("drrac, torque held over Δt", "drrac", {"torque_hold": "control"}),
)


def beyond_paper(duration: float | None = None, out_dir: str | None = None) -> list[tuple]:
    """The undamped law, Wampler–Leifer (C = K_D I) and a zero-order hold of torque on the
    Fig. 3/4 scenario — not in the paper. Rows: label, numerical failure, end time, RMS
    |v_minᵀq̇| after 0.5 s, tip error range after 0.5 s."""
    rows, runs = [], {}
    for label, controller, kwargs in BEYOND_PAPER:
        run = run_scenario(TWO_LINK_OUTSIDE, controller, duration, **kwargs)
        late = run.trace["time"] >= min(SETTLED_AFTER, run.trace["time"][-1])
        rows.append((label, run.final_info["numerical_failure"], float(run.trace["time"][-1]),
                     float(np.sqrt(np.mean(run.trace["degenerate_speed"][late] ** 2))),
                     float(np.ptp(run.error[late]))))
        if not kwargs:
            runs[controller] = run
    if out_dir is not None:
        figures.fluctuation_figure(
            runs, os.path.join(out_dir, "two_link_beyond_paper.png"),
            "beyond the paper: undamped RAC and Wampler–Leifer, " + TWO_LINK_OUTSIDE.description)
    return rows


def write_claims(claims: list[Claim], out_dir: str) -> None:
    """``claims.json`` and ``claims.md`` in ``out_dir``."""
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "claims.json"), "w") as f:
        json.dump([asdict(c) for c in claims], f, indent=2)
    with open(os.path.join(out_dir, "claims.md"), "w") as f:
        f.write(claims_table(claims, fmt="github") + "\n")


def claims_table(claims: list[Claim], fmt: str = "simple") -> str:
    from tabulate import tabulate

    rows = [(c.scenario, c.claim, c.quantity, f"{c.darac:.4g}", f"{c.drrac:.4g}", c.criterion,
             "PASS" if c.passed else "FAIL") for c in claims]
    return tabulate(rows, headers=("scenario", "claim", "quantity", "DARAC", "DRRAC",
                                   "criterion", "result"), tablefmt=fmt)


#: Scenario groups of ``drrac-gym reproduce``; ``--only`` picks among these names.
GROUPS = ("two_link", "beyond_paper")


def reproduce(out_dir: str, quick: bool = False, only: list[str] | None = None) -> int:
    """Run the scenario groups, print the tables, write figures and ``claims.{md,json}`` to
    ``out_dir``; return the exit code (1 if a claim fails, 2 for an unknown group)."""
    from tabulate import tabulate

    selected = list(GROUPS) if not only else list(only)
    unknown = sorted(set(selected) - set(GROUPS))
    if unknown:
        print(f"drrac-gym reproduce: unknown scenario group(s) {unknown}; allowed: "
              f"{', '.join(GROUPS)}", file=sys.stderr)
        return 2
    duration = 1.0 if quick else None
    os.makedirs(out_dir, exist_ok=True)
    claims: list[Claim] = []
    if "two_link" in selected:
        group_claims, summary = two_link_claims(duration, out_dir)
        claims += group_claims
        print(TWO_LINK_OUTSIDE.description + ":")
        print(tabulate([(c, *v.values()) for c, v in summary.items()],
                       headers=("controller", *next(iter(summary.values())).keys()),
                       floatfmt=".4g"), end="\n\n")
    if "beyond_paper" in selected:
        print("beyond the paper, " + TWO_LINK_OUTSIDE.description + ":")
        print(tabulate(beyond_paper(duration, out_dir),
                       headers=("run", "numerical failure", "end (s)",
                                "RMS |v_minᵀq̇| after 0.5 s", "error range after 0.5 s (m)"),
                       floatfmt=".4g"), end="\n\n")
    if claims:
        print(claims_table(claims))
    write_claims(claims, out_dir)
    print(f"\nwrote figures and claims.md / claims.json to {out_dir}")
    return 0 if all(c.passed for c in claims) else 1
