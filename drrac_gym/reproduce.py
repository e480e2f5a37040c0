"""Re-run the paper's scenarios and check its claims (``drrac-gym reproduce``).

Each claim compares a measured quantity under DARAC and DRRAC with a criterion; the thresholds
sit an order of magnitude or more away from what the ideal simulation gives, so a claim fails
only when the behaviour changes, not when a digit does.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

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


def two_link_claims(duration: float | None = None) -> tuple[list[Claim], dict[str, dict]]:
    """Run Figs. 3/4 and 5 under DARAC and DRRAC; return the claims and the summaries."""
    outside = {c: run_scenario(TWO_LINK_OUTSIDE, c, duration) for c in COMPARED}
    singular = {c: run_scenario(TWO_LINK_SINGULAR, c, duration) for c in COMPARED}
    summary = {c: two_link_summary(r) for c, r in outside.items()}
    pick = lambda key: {c: summary[c][key] for c in COMPARED}  # noqa: E731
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
