"""Re-run the paper's scenarios and check its claims (``drrac-gym reproduce``).

The work is split into scenario *groups* (:data:`SCENARIO_GROUPS`, picked with ``--only``). A
:class:`Group` lists the runs it needs as :class:`RunSpec` s (scenario, controller, env kwargs)
and an ``analyse`` function that turns the finished runs into claims, printed tables and
figures. Every run goes through :func:`simulate`, so a hook that needs each run (e.g. frames for
a video) has one place to attach to.

Each claim compares a measured quantity under DARAC and DRRAC with a criterion; the thresholds
sit several times (mostly orders of magnitude) away from what the simulation gives, so a claim
fails only when the behaviour changes, not when a digit does.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
from tabulate import tabulate

from drrac_gym import figures
from drrac_gym.control import SINGULAR_BAND
from drrac_gym.control.torque import TORQUE_MODES
from drrac_gym.metrics import episode_metrics
from drrac_gym.robots.base import V1_TORQUE_MODE
from drrac_gym.robots.panda import PandaRobot
from drrac_gym.robots.panda.params import QLIM as PANDA_QLIM
from drrac_gym.robots.panda.params import QREADY
from drrac_gym.robots.puma560 import QLIM, Puma560WristWorkspace
from drrac_gym.scenarios import (
    PANDA_NULLSPACE_DRIFT,
    PANDA_POSE_BOUNDARY,
    PUMA_EXP1,
    PUMA_EXP1_RIGHT_ARM,
    PUMA_EXP2,
    PUMA_EXP3,
    PUMA_EXP3_THETA,
    PUMA_ONE_SAMPLE,
    TWO_LINK_OUTSIDE,
    TWO_LINK_SINGULAR,
    Scenario,
    ScenarioRun,
    run_scenario,
)
from drrac_gym.video import COMPARED, MIN_DURATION, check_available, record_scenario

#: Time after which the two-link tip has settled onto the boundary under both laws (s).
SETTLED_AFTER = 0.5
#: Simulated time of the two-link runs with ``--quick`` (s). The PUMA runs keep their full
#: duration: they take well under a second each and their convergence claims need it.
QUICK_DURATION = 1.0


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, measured under both laws."""

    scenario: str
    claim: str
    quantity: str
    darac: float | None
    drrac: float | None
    criterion: str
    passed: bool


@dataclass(frozen=True)
class RunSpec:
    """One simulation a group needs: ``scenario`` under ``controller`` with ``env_kwargs``.

    ``label`` names the run inside its scenario (default: the controller); ``quick`` says
    whether ``--quick`` shortens it to :data:`QUICK_DURATION`.
    """

    scenario: Scenario
    controller: str
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""
    quick: bool = False

    @property
    def key(self) -> tuple[str, str]:
        """(scenario name, label) under which :func:`reproduce` hands the run to ``analyse``."""
        return self.scenario.name, self.label or self.controller


@dataclass
class GroupResult:
    """What a group's ``analyse`` returns: its claims, printable tables and figure paths."""

    claims: list[Claim] = field(default_factory=list)
    tables: list[str] = field(default_factory=list)
    figures: list[str] = field(default_factory=list)


Runs = dict[tuple[str, str], ScenarioRun]


@dataclass(frozen=True)
class Group:
    """A scenario group of ``drrac-gym reproduce``: its runs and how to analyse them."""

    name: str
    specs: tuple[RunSpec, ...]
    analyse: Callable[[Runs, str], GroupResult]


def simulate(spec: RunSpec, quick: bool = False) -> ScenarioRun:
    """Run one :class:`RunSpec` (shortened to :data:`QUICK_DURATION` if ``quick`` and the spec
    allows it)."""
    duration = QUICK_DURATION if quick and spec.quick else None
    return run_scenario(spec.scenario, spec.controller, duration, **spec.env_kwargs)


def _compared(scenario: Scenario, quick: bool = False) -> tuple[RunSpec, ...]:
    return tuple(RunSpec(scenario, law, quick=quick) for law in COMPARED)


def _laws(runs: Runs, scenario: Scenario) -> dict[str, ScenarioRun]:
    return {law: runs[scenario.name, law] for law in COMPARED}


def _claim(scenario: str, claim: str, quantity: str, values: dict[str, float], criterion: str,
           test: Callable[[float, float], bool]) -> Claim:
    return Claim(scenario, claim, quantity, values["darac"], values["drrac"], criterion,
                 bool(test(values["darac"], values["drrac"])))


def _table(title: str, rows: list[tuple], headers: tuple[str, ...]) -> str:
    return f"{title}:\n" + tabulate(rows, headers=headers, floatfmt=".4g")


def _late(run: ScenarioRun, after: float) -> np.ndarray:
    """Mask of the ticks from ``after`` s on (the last tick if the run is shorter)."""
    return run.trace["time"] >= min(after, run.trace["time"][-1])


def _late_rms(run: ScenarioRun, key: str, after: float) -> float:
    return float(np.sqrt(np.mean(run.trace[key][_late(run, after)] ** 2)))


# ---------------------------------------------------------------------- two-link (section 3.3)
def two_link_summary(run: ScenarioRun) -> dict[str, float | None]:
    """The Fig. 3/4 quantities of one run: first singular contact (σ_min < 0.02), RMS of
    |v_minᵀq̇| and range of the tip error after :data:`SETTLED_AFTER`, final distance."""
    late = _late(run, SETTLED_AFTER)
    return {
        "first_singular_contact_s": run.first_time(run.trace["sigma_min"] < SINGULAR_BAND),
        "degenerate_speed_rms_after_0.5s": _late_rms(run, "degenerate_speed", SETTLED_AFTER),
        "error_range_after_0.5s_m": float(np.ptp(run.error[late])),
        "final_distance_m": float(run.final_info["distance"]),
    }


def two_link_claims(runs: Runs, out_dir: str) -> GroupResult:
    """Figs. 3/4 and 5 under DARAC and DRRAC: claims, the Fig. 3/4 summary table, and
    ``two_link_outside.png`` / ``two_link_singular.png``."""
    outside, singular = _laws(runs, TWO_LINK_OUTSIDE), _laws(runs, TWO_LINK_SINGULAR)
    result = GroupResult(figures=[
        figures.fluctuation_figure(outside, os.path.join(out_dir, "two_link_outside.png"),
                                   TWO_LINK_OUTSIDE.description),
        figures.error_figure(singular, os.path.join(out_dir, "two_link_singular.png"),
                             TWO_LINK_SINGULAR.description),
    ])
    summary = {c: two_link_summary(r) for c, r in outside.items()}
    result.tables.append(_table(TWO_LINK_OUTSIDE.description,
                                [(c, *v.values()) for c, v in summary.items()],
                                ("controller", *summary["darac"].keys())))
    result.claims += fig34_claims(summary, TWO_LINK_OUTSIDE.name)
    result.claims.append(_claim(
        TWO_LINK_SINGULAR.name, "for a target at the singular point DRRAC converges more slowly",
        "tip error at the end (m)", {c: float(r.final_info["distance"]) for c, r in singular.items()},
        "DRRAC > 10 × DARAC and DRRAC < 1 cm", lambda a, b: b > 10.0 * a and b < 0.01))
    return result


def fig34_claims(summary: dict[str, dict[str, float | None]], name: str) -> list[Claim]:
    """The Fig. 3/4 claims from :func:`two_link_summary` of each law's run of ``name``."""
    pick = lambda key: {c: summary[c][key] for c in COMPARED}
    return [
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


#: Runs beyond the paper on the Fig. 3/4 scenario: (label, controller, env kwargs).
BEYOND_PAPER = (
    ("rac", "rac", {}),
    ("wampler_leifer", "wampler_leifer", {}),
    ("darac, torque held over Δt", "darac", {"torque_hold": "control"}),
    ("drrac, torque held over Δt", "drrac", {"torque_hold": "control"}),
)


def beyond_paper(runs: Runs, out_dir: str) -> GroupResult:
    """The undamped law, Wampler–Leifer (C = K_D I) and a zero-order hold of torque on the
    Fig. 3/4 scenario — not in the paper. Table rows: label, numerical failure, end time, RMS
    |v_minᵀq̇| and tip error range after 0.5 s; figure ``two_link_beyond_paper.png``."""
    rows = []
    for label, _, _ in BEYOND_PAPER:
        run = runs[TWO_LINK_OUTSIDE.name, label]
        late = _late(run, SETTLED_AFTER)
        rows.append((label, run.final_info["numerical_failure"], float(run.trace["time"][-1]),
                     _late_rms(run, "degenerate_speed", SETTLED_AFTER),
                     float(np.ptp(run.error[late]))))
    undamped = {c: runs[TWO_LINK_OUTSIDE.name, c] for c in ("rac", "wampler_leifer")}
    return GroupResult(
        tables=[_table("beyond the paper, " + TWO_LINK_OUTSIDE.description, rows,
                       ("run", "numerical failure", "end (s)", "RMS |v_minᵀq̇| after 0.5 s",
                        "error range after 0.5 s (m)"))],
        figures=[figures.fluctuation_figure(
            undamped, os.path.join(out_dir, "two_link_beyond_paper.png"),
            "beyond the paper: undamped RAC and Wampler–Leifer, " + TWO_LINK_OUTSIDE.description)],
    )


# ---------------------------------------------------------------------- PUMA 560 (section 5)
_WORKSPACE = Puma560WristWorkspace()


def run_metrics(run: ScenarioRun, workspace: Any, joint_range: np.ndarray,
                ticks: slice | None = None) -> dict[str, Any]:
    """:func:`~drrac_gym.metrics.episode_metrics` of a 3-D arm's run (goal: the target's
    position, its distance to ``workspace``; the pose target's orientation too; the limits of
    ``joint_range`` counted), over the ticks ``ticks`` of the trace if given, else the whole run."""
    goal = np.asarray(run.scenario.target[:3])
    quat = np.asarray(run.scenario.target[3:]) if len(run.scenario.target) == 7 else None
    trace = run.trace if ticks is None else {k: v[ticks] for k, v in run.trace.items()}
    return episode_metrics(trace, goal, workspace.distance(goal),
                           control_period=run.control_period, joint_range=joint_range,
                           goal_quat=quat)


def puma_metrics(run: ScenarioRun, ticks: slice | None = None) -> dict[str, Any]:
    """:func:`run_metrics` of a PUMA run (its wrist-centre workspace and joint ranges)."""
    return run_metrics(run, _WORKSPACE, QLIM, ticks)


def puma_position_summary(run: ScenarioRun) -> dict[str, float | None]:
    """Experiments 1/2 in numbers: first σ_min < 0.02, oscillations of the error, settling time
    (within 2 mm of the best reachable distance), final error, RMS |v_minᵀq̇| after 6 s, final
    joint speed, first joint-limit contact."""
    m = puma_metrics(run)
    return {
        "first_singular_contact_s": run.first_time(run.trace["sigma_min"] < SINGULAR_BAND),
        "fluctuations": m["fluctuation_count"],
        "settling_time_s": m["settling_time"],
        "final_error_m": m["final_distance"],
        "degenerate_speed_rms_after_6s": _late_rms(run, "degenerate_speed", 6.0),
        "final_joint_speed": m["final_joint_speed"],
        "joint_limit_s": run.first_time(run.trace["joint_limit"].any(axis=1)),
    }


def _position_group(runs: Runs, out_dir: str, scenarios: tuple[Scenario, ...]
                    ) -> tuple[GroupResult, dict[str, dict[str, float | None]]]:
    """Figures and summary tables of PUMA position scenarios; the first scenario's summary."""
    result, first = GroupResult(), None
    for sc in scenarios:
        laws = _laws(runs, sc)
        result.figures.append(figures.puma_path_figure(
            laws, os.path.join(out_dir, f"{sc.name}.png"), sc.description))
        summary = {c: puma_position_summary(r) for c, r in laws.items()}
        result.tables.append(_table(sc.description, [(c, *v.values()) for c, v in summary.items()],
                                    ("controller", *summary["darac"].keys())))
        first = first or summary
    return result, first


def puma_exp1(runs: Runs, out_dir: str) -> GroupResult:
    """Experiment 1 (paper Figs. 6, 7): a straight path across the unreachable cylinder; and,
    beyond the paper, the same from the right arm (figures ``puma_exp1*.png``)."""
    result, s = _position_group(runs, out_dir, (PUMA_EXP1, PUMA_EXP1_RIGHT_ARM))
    pick = lambda key: {c: s[c][key] for c in COMPARED}
    name = PUMA_EXP1.name
    result.claims += [
        _claim(name, "both touch the singular circle on the way",
               "first σ_min < 0.02 (s)", pick("first_singular_contact_s"), "t < 3 s for both",
               lambda a, b: all(x is not None and x < 3.0 for x in (a, b))),
        _claim(name, "both converge to zero error", "position error at 12 s (m)",
               pick("final_error_m"), "< 1e-4 for both", lambda a, b: max(a, b) < 1e-4),
        _claim(name, "DARAC converges faster than DRRAC", "settling time, within 2 mm (s)",
               pick("settling_time_s"), "DARAC < DRRAC",
               lambda a, b: a is not None and b is not None and a < b),
        _claim(name, "DARAC fluctuates around the singular circle; DRRAC at most once, slightly",
               "oscillations of the position error (≥ 0.2 mm)", pick("fluctuations"),
               "DARAC ≥ 2, DRRAC ≤ 1", lambda a, b: a >= 2 and b <= 1),
    ]
    return result


def puma_exp2(runs: Runs, out_dir: str) -> GroupResult:
    """Experiment 2 (paper Figs. 8, 9): the target inside the unreachable cylinder."""
    result, s = _position_group(runs, out_dir, (PUMA_EXP2,))
    result.claims += exp2_claims(_laws(runs, PUMA_EXP2), s, PUMA_EXP2.name)
    return result


def exp2_claims(laws: dict[str, ScenarioRun], s: dict[str, dict[str, float | None]], name: str
                ) -> list[Claim]:
    """Experiment 2's claims from each law's run and :func:`puma_position_summary`."""
    pick = lambda key: {c: s[c][key] for c in COMPARED}
    nearest = _WORKSPACE.project(np.asarray(PUMA_EXP2.target))
    return [
        _claim(name, "DARAC fluctuates at the boundary; DRRAC slides along it without fluctuation",
               "oscillations of the position error (≥ 0.2 mm)", pick("fluctuations"),
               "DARAC ≥ 3, DRRAC = 0", lambda a, b: a >= 3 and b == 0),
        _claim(name, "DARAC's joint rate along the degenerate direction is never damped",
               "RMS |v_minᵀq̇| after 6 s (rad/s)", pick("degenerate_speed_rms_after_6s"),
               "DARAC > 0.1, DRRAC < 0.02", lambda a, b: a > 0.1 and b < 0.02),
        _claim(name, "DRRAC converges to the singular point nearest the target",
               "final distance to that point (m)",
               {c: float(np.linalg.norm(r.trace["ee"][-1] - nearest)) for c, r in laws.items()},
               "DRRAC < 2e-3", lambda a, b: b < 2e-3),
    ]


#: Figs. 3/4 and experiment 2 on the v1 envs: the same starts, targets, gains and (PUMA) the
#: paper's 0.1 m/s, with the motors' torque limits the only change (no speed limit on the
#: two-link arm, as in the paper), under each ``torque_mode`` at 0.5, 1 and 2 times the limits;
#: and Figs. 3/4 under each mode at the speed limits of :data:`SPEEDS`.
LIMIT_SCALES = (0.5, 1.0, 2.0)
SPEEDS = (None, 1.0, 0.5, 0.25)
_TWO_LINK_V1 = replace(TWO_LINK_OUTSIDE, name="two_link_outside_v1",
                       env_id="drrac_gym/TwoLink-v1", env_kwargs={"max_speed": None},
                       description=TWO_LINK_OUTSIDE.description + ", torques limited (v1)")
_PUMA_EXP2_V1 = replace(PUMA_EXP2, name="puma_exp2_v1", env_id="drrac_gym/Puma560Position-v1",
                        description=PUMA_EXP2.description + ", torques limited (v1)")


def _variant(scenario: Scenario, mode: str, scale: float = 1.0,
             speed: float | None | str = "keep") -> Scenario:
    """``scenario`` under ``torque_mode=mode`` at ``scale`` times the limits (and a speed limit:
    the run then lasts until 1 s after a straight path to the boundary would end)."""
    kwargs, duration = {**scenario.env_kwargs, "torque_mode": mode}, scenario.duration
    suffix = f"{mode}_x{scale:g}"
    if speed != "keep":
        kwargs["max_speed"] = speed
        suffix += f"_vmax{speed}"
        if speed is not None:
            duration = max(duration, 1.0 + 0.4 / speed + 1.0)
    return replace(scenario, name=f"{scenario.name}_{suffix}", env_kwargs=kwargs,
                   limit_scale=scale, duration=duration)


TORQUE_STUDY = {(sc.name, mode, scale): _variant(sc, mode, scale)
                for sc in (_TWO_LINK_V1, _PUMA_EXP2_V1) for mode in TORQUE_MODES
                for scale in LIMIT_SCALES}
SPEED_STUDY = {(mode, speed): _variant(_TWO_LINK_V1, mode, 1.0, speed)
               for mode in TORQUE_MODES for speed in SPEEDS}


def _rests(runs: Runs, scenario: Scenario) -> list[Claim]:
    """Figs. 3/4 over the run's last second (issue 28's criteria): RMS |v_minᵀq̇| (DARAC > 1,
    DRRAC < 0.01 rad/s) and the range of the tip error (DRRAC < 1e-5 m)."""
    laws = _laws(runs, scenario)
    last = {c: slice(-round(1.0 / r.control_period), None) for c, r in laws.items()}
    rms = {c: float(np.sqrt(np.mean(r.trace["degenerate_speed"][last[c]] ** 2)))
           for c, r in laws.items()}
    spread = {c: float(np.ptp(r.error[last[c]])) for c, r in laws.items()}
    return [_claim(scenario.name, "DRRAC comes to rest at the boundary; DARAC swings",
                   "RMS |v_minᵀq̇| over the last second (rad/s)", rms,
                   "DARAC > 1, DRRAC < 0.01", lambda a, b: a > 1.0 and b < 0.01),
            _claim(scenario.name, "DRRAC's tip stays put", "range of the tip error over the "
                   "last second (m)", spread, "DRRAC < 1e-5", lambda a, b: b < 1e-5)]


def _claims_of(runs: Runs, scenario: Scenario, base: Scenario) -> list[Claim]:
    laws = _laws(runs, scenario)
    if base is _TWO_LINK_V1:
        return _rests(runs, scenario)
    return exp2_claims(laws, {c: puma_position_summary(r) for c, r in laws.items()},
                       scenario.name)


def torque_limits(runs: Runs, out_dir: str) -> GroupResult:
    """Which of the paper's claims survive the motors' torque limits under each torque handling
    (docs/actuator-limits.md): whether DRRAC rests at the Figs. 3/4 boundary (:func:`_rests`)
    and the experiment 2 claims, on the v1 runs at 0.5, 1 and 2 times the limits; the Figs. 3/4
    rest at the speed limits of :data:`SPEEDS`; as tables (not the paper's claims under its own setting, so they do not decide the exit code);
    the share of ticks with a saturated joint, the peak torque and the fallbacks; a figure of
    |v_minᵀq̇| under each mode."""
    rows, saturation = [], []
    for (name, mode, scale), scenario in TORQUE_STUDY.items():
        base = _TWO_LINK_V1 if name == _TWO_LINK_V1.name else _PUMA_EXP2_V1
        for c in _claims_of(runs, scenario, base):
            rows.append((name, mode, f"{scale:g}×", c.quantity, c.darac, c.drrac, c.criterion,
                         "holds" if c.passed else "does not hold"))
        for law, r in _laws(runs, scenario).items():
            fallback = r.trace.get("torque_fallback")
            saturation.append((name, mode, f"{scale:g}×", law,
                               float(np.mean(r.trace["saturated"].any(axis=1))),
                               float(np.max(np.abs(r.trace["torque"]))),
                               0 if fallback is None else int(fallback.sum())))
    speed_rows = []
    for (mode, speed), scenario in SPEED_STUDY.items():
        for c in _claims_of(runs, scenario, _TWO_LINK_V1):
            speed_rows.append((mode, "none" if speed is None else f"{speed:g}", c.quantity,
                               c.darac, c.drrac, "holds" if c.passed else "does not hold"))
    by_mode = {mode: _laws(runs, TORQUE_STUDY[_TWO_LINK_V1.name, mode, 1.0])
               for mode in TORQUE_MODES}
    return GroupResult(
        tables=[_table("the paper's claims under the motors' torque limits (v1), by torque_mode "
                       "and limit scale", rows, ("scenario", "torque_mode", "limits",
                                                 "quantity", "DARAC", "DRRAC", "criterion",
                                                 "v1")),
                _table("Figs. 3/4 on TwoLink-v1 by speed limit V_max (m/s)", speed_rows,
                       ("torque_mode", "V_max", "quantity", "DARAC", "DRRAC", "claim")),
                _table("torque saturation", saturation,
                       ("scenario", "torque_mode", "limits", "controller",
                        "share of ticks saturated", "peak |τ| (N m)", "fallback ticks"))],
        figures=[figures.torque_mode_figure(by_mode, os.path.join(out_dir, "torque_modes.png"),
                                            _TWO_LINK_V1.description),
                 figures.puma_path_figure(_laws(runs, TORQUE_STUDY[_PUMA_EXP2_V1.name,
                                                                    V1_TORQUE_MODE, 1.0]),
                                          os.path.join(out_dir, "puma_exp2_v1.png"),
                                          _PUMA_EXP2_V1.description)],
    )


#: Length of the two late windows of experiment 3 (s): the last second of the run and the second
#: before it (the same number of ticks each), after DARAC's counter-rotation has settled (q5 ≈ 0
#: from 1.5 s) and after DRRAC's wrist direction has entered the singular band (3.6–3.7 s).
#: Self-motion growing linearly adds as much in each window; self-motion that stays bounded
#: (joints coming to rest) adds less in the second.
SELF_MOTION_WINDOW = 1.0


def wrist_summary(run: ScenarioRun, after: float = 3.0) -> dict[str, float | None]:
    """Experiment 3 in numbers: first |q5| < 0.01 rad, |q5| at the end, and after ``after`` s
    the mean |q̇4| and the counter-rotation mismatch mean|q̇4 + q̇6| / mean(|q̇4| + |q̇6|)
    (0 when joints 4 and 6 turn at the same speed in opposite directions); the final position
    error; ``self_motion`` over the run, and the ratio of the self-motion accumulated over the
    last :data:`SELF_MOTION_WINDOW` s of the run to that over the window before (1 for a
    constant rate, < 1 for a decaying one; 0.0 if there is none in either, inf if only in the
    last)."""
    q, qd = run.trace["qpos"], run.trace["qvel"]
    late = _late(run, after)
    T, w = len(q), round(SELF_MOTION_WINDOW / run.control_period)
    first = puma_metrics(run, slice(max(T - 2 * w, 0), max(T - w, 0)))["self_motion"]
    second = puma_metrics(run, slice(max(T - w, 0), T))["self_motion"]
    return {
        "first_q5_below_0.01_s": run.first_time(np.abs(q[:, 4]) < 0.01),
        "final_abs_q5_rad": float(abs(q[-1, 4])),
        "mean_abs_qd4_after_3s": float(np.mean(np.abs(qd[late, 3]))),
        "counter_rotation_mismatch_after_3s": float(
            np.mean(np.abs(qd[late, 3] + qd[late, 5]))
            / np.mean(np.abs(qd[late, 3]) + np.abs(qd[late, 5]))),
        "final_error_m": float(run.error[-1]),
        "self_motion_rad": puma_metrics(run)["self_motion"],
        "self_motion_growth": (second / first if first > 0.0
                               else 0.0 if second == 0.0 else float("inf")),
    }


def wrist_claims(runs: Runs, scenario: Scenario, out_dir: str) -> GroupResult:
    """Figure, table and claims of experiment 3 under one orientation error (``scenario``).

    The criteria are the same for every form, so they compare the laws rather than fix DARAC's
    counter-rotation rate, which depends on the form (it is set by the orientation transient
    while the wrist passes q5 = 0). Self-motion growth (:func:`wrist_summary`): a rate decaying
    exponentially with time constant τ gives the ratio exp(−1 s/τ), so DARAC's 0.9–1.1 rejects
    any decay faster than τ ≈ 9.5 s (its v_min rate is not damped at all), and DRRAC's < 0.75
    asks for τ < 3.5 s."""
    laws = _laws(runs, scenario)
    result = GroupResult(figures=[figures.puma_wrist_figure(
        laws, os.path.join(out_dir, f"{scenario.name}.png"), scenario.description)])
    s = {c: wrist_summary(r) for c, r in laws.items()}
    result.tables.append(_table(scenario.description, [(c, *v.values()) for c, v in s.items()],
                                ("controller", *s["darac"].keys())))
    pick = lambda key: {c: s[c][key] for c in COMPARED}
    name = scenario.name
    result.claims += [
        _claim(name, "both bring the wrist to the singular pose q5 = 0 (from 0.49 rad)",
               "|q5| at 6 s (rad)", pick("final_abs_q5_rad"), "< 0.1 for both",
               lambda a, b: max(a, b) < 0.1),
        _claim(name, "DARAC: joints 4 and 6 keep turning once q5 ≈ 0; DRRAC: they stop",
               "mean |q̇4| after 3 s (rad/s)", pick("mean_abs_qd4_after_3s"),
               "DARAC > 0.005 and > 10 × DRRAC", lambda a, b: a > 0.005 and a > 10.0 * b),
        _claim(name, "DARAC's joints 4 and 6 turn at the same speed in opposite directions",
               "mean|q̇4 + q̇6| / mean(|q̇4| + |q̇6|) after 3 s",
               pick("counter_rotation_mismatch_after_3s"), "DARAC < 0.05",
               lambda a, b: a < 0.05),
        _claim(name, "DARAC's self-motion is more than 10 × DRRAC's",
               "self_motion over 6 s (rad)", pick("self_motion_rad"), "DARAC > 10 × DRRAC",
               lambda a, b: a > 10.0 * b),
        _claim(name, "DARAC's self-motion grows linearly in time; DRRAC's stays bounded",
               f"self-motion over the last {SELF_MOTION_WINDOW:g} s ÷ over the "
               f"{SELF_MOTION_WINDOW:g} s before",
               pick("self_motion_growth"), "DARAC 0.9–1.1 (constant rate), DRRAC < 0.75",
               lambda a, b: 0.9 <= a <= 1.1 and b < 0.75),
    ]
    return result


#: Experiment 3 under the two orientation errors compared: the v0 default and θ.
EXP3_FORMS = (PUMA_EXP3, PUMA_EXP3_THETA)


def puma_exp3(runs: Runs, out_dir: str) -> GroupResult:
    """Experiment 3 (paper Fig. 10): the wrist singularity q5 = 0, under e_o = sin(θ/2) u (the
    v0 default) and e_o = θ u, the same claims for both (figures ``puma_exp3.png``,
    ``puma_exp3_theta.png``); and the one-sample removal of eq. (27) at ``qr``."""
    result = GroupResult()
    for scenario in EXP3_FORMS:
        part = wrist_claims(runs, scenario, out_dir)
        result.figures += part.figures
        result.tables += part.tables
        result.claims += part.claims
    one = _laws(runs, PUMA_ONE_SAMPLE)
    result.claims.append(_claim(
        PUMA_ONE_SAMPLE.name,
        "at σ_min = 0 DRRAC removes v_minᵀq̇ in one sample (eq. 27); DARAC keeps it",
        "|v_minᵀq̇| after one 3 ms sample / before",
        {c: float(r.trace["degenerate_speed"][1] / r.trace["degenerate_speed"][0])
         for c, r in one.items()},
        "DARAC > 0.99, DRRAC < 1e-6", lambda a, b: a > 0.99 and b < 1e-6))
    return result


# ------------------------------------------------------- Franka Emika Panda (beyond the paper)
#: The posture task of the drift runs (eq. P, docs/panda.md): K_n [1/s²], D_n [1/s] and q_rest.
#: Under DARAC the null-space motion is then a PD, critically damped (D_n ≈ 2 √K_n); under
#: DRRAC a first-order approach to q_rest at about K_n Δt ≈ 0.9 per second.
PANDA_POSTURE = {"nullspace_kp": 300.0, "nullspace_kd": 35.0, "q_rest": tuple(QREADY)}
#: Time after which both laws have reached the pose boundary (first σ_min < 0.02 at ≈ 1.0 s).
PANDA_SETTLED_AFTER = 2.0
#: The group's runs: each law on the pose boundary, and on the drift without (label: the law)
#: and with the posture task (label: "<law> + posture").
PANDA_SPECS = (_compared(PANDA_POSE_BOUNDARY) + _compared(PANDA_NULLSPACE_DRIFT)
               + tuple(RunSpec(PANDA_NULLSPACE_DRIFT, law, PANDA_POSTURE, f"{law} + posture")
                       for law in COMPARED))


def panda_metrics(run: ScenarioRun) -> dict[str, Any]:
    """:func:`run_metrics` of a Panda run (its sampled reachable set and joint ranges)."""
    return run_metrics(run, PandaRobot().workspace, PANDA_QLIM)


def _limit_margin(q: np.ndarray) -> float:
    """Smallest distance (rad) from the joint angles q (7,) to a Panda joint limit."""
    return float(np.min(np.minimum(q - PANDA_QLIM[:, 0], PANDA_QLIM[:, 1] - q)))


def panda_boundary_summary(run: ScenarioRun) -> dict[str, float | None]:
    """The pose-boundary run in numbers: first σ_min < 0.02; oscillations of the position error
    (``fluctuation_count``); RMS |v_minᵀq̇| and range of the position error after
    :data:`PANDA_SETTLED_AFTER`; final position and orientation errors; σ_min of the 6 × 7
    Jacobian and the smallest margin to a joint limit at the end; joint-limit entries;
    ``self_motion``."""
    m = panda_metrics(run)
    return {
        "first_singular_contact_s": run.first_time(run.trace["sigma_min"] < SINGULAR_BAND),
        "fluctuations": m["fluctuation_count"],
        "degenerate_speed_rms_after_2s": _late_rms(run, "degenerate_speed", PANDA_SETTLED_AFTER),
        "error_range_after_2s_m": float(np.ptp(run.error[_late(run, PANDA_SETTLED_AFTER)])),
        "final_error_m": m["final_distance"],
        "final_orientation_error_rad": m["final_orientation_error"],
        "final_sigma_min": float(run.trace["sigma_min"][-1]),
        "final_limit_margin_rad": _limit_margin(run.trace["qpos"][-1]),
        "joint_limit_hits": m["joint_limit_hits"],
        "self_motion_rad": m["self_motion"],
    }


def panda_drift_summary(run: ScenarioRun) -> dict[str, float]:
    """A drift run in numbers: ``self_motion``; ‖q̇_N‖ after one and after two control periods
    over ‖q̇_N‖ at the start (eq. 27), and at the end; ‖q − q_rest‖ at the end (q_rest =
    ``QREADY``, the start); the largest position error over the run; joint-limit entries."""
    m, speed = panda_metrics(run), run.nullspace_speed
    return {
        "self_motion_rad": m["self_motion"],
        "nullspace_speed_ratio_after_1_tick": float(speed[1] / speed[0]),
        "nullspace_speed_ratio_after_2_ticks": float(speed[2] / speed[0]),
        "final_nullspace_speed": float(speed[-1]),
        "final_posture_error_rad": float(np.linalg.norm(run.trace["qpos"][-1] - QREADY)),
        "max_error_m": float(np.max(run.error)),
        "joint_limit_hits": m["joint_limit_hits"],
    }


def panda_summaries(runs: Runs) -> tuple[dict[str, dict], dict[str, dict]]:
    """:func:`panda_boundary_summary` of each law's boundary run (law -> summary) and
    :func:`panda_drift_summary` of each drift run (label of :data:`PANDA_SPECS` -> summary)."""
    boundary = {c: panda_boundary_summary(r) for c, r in _laws(runs, PANDA_POSE_BOUNDARY).items()}
    drift = {spec.key[1]: panda_drift_summary(runs[spec.key]) for spec in PANDA_SPECS
             if spec.scenario is PANDA_NULLSPACE_DRIFT}
    return boundary, drift


def panda_checks(b: dict[str, dict], d: dict[str, dict]) -> list[Claim]:
    """The Panda group's criteria (issue 31) from :func:`panda_summaries` (``b``: boundary,
    ``d``: drift), as :class:`Claim` s. They are not the paper's claims: :func:`panda` prints
    them as a table and they do not decide the exit code."""
    pick = lambda s, key, suffix="": {c: s[c + suffix][key] for c in COMPARED}
    posture = " + posture"
    name_b, name_d = PANDA_POSE_BOUNDARY.name, PANDA_NULLSPACE_DRIFT.name
    return [
        _claim(name_b, "DARAC fluctuates at the pose boundary; DRRAC does not",
               "oscillations of the position error (≥ 0.2 mm)", pick(b, "fluctuations"),
               "DARAC ≥ 3, DRRAC = 0", lambda a, c: a >= 3 and c == 0),
        _claim(name_b, "DARAC leaves v_minᵀq̇ undamped; DRRAC damps it to zero",
               "RMS |v_minᵀq̇| after 2 s (rad/s)", pick(b, "degenerate_speed_rms_after_2s"),
               "DARAC > 1, DRRAC < 0.01", lambda a, c: a > 1.0 and c < 0.01),
        _claim(name_b, "DRRAC comes to rest stretched at a singular configuration",
               "σ_min of the 6 × 7 Jacobian at the end", pick(b, "final_sigma_min"),
               "DRRAC < 1e-3", lambda a, c: c < 1e-3),
        _claim(name_b, "... not against a joint limit", "smallest joint-limit margin at the "
               "end (rad)", pick(b, "final_limit_margin_rad"), "DRRAC > 0.1",
               lambda a, c: c > 0.1),
        _claim(name_d, "posture off: DARAC keeps the null-space velocity; DRRAC removes it "
               "(issue 31's acceptance)", "self_motion over 1.5 s (rad)",
               pick(d, "self_motion_rad"), "DARAC > 0.3, DRRAC < 0.02",
               lambda a, c: a > 0.3 and c < 0.02),
        _claim(name_d, "posture off: DRRAC removes it in two ticks (eq. 27: one; the "
               "first meets joint 3's 87 N m limit)",
               "‖q̇_N‖ after two 3 ms ticks / before",
               pick(d, "nullspace_speed_ratio_after_2_ticks"), "DARAC > 0.99, DRRAC < 1e-6",
               lambda a, c: a > 0.99 and c < 1e-6),
        _claim(name_d, "posture on: both laws hold q_rest", "‖q − q_rest‖ at 1.5 s (rad)",
               pick(d, "final_posture_error_rad", posture), "< 0.01 for both",
               lambda a, c: max(a, c) < 0.01),
        _claim(name_d, "posture on: DARAC's drift is damped", "self_motion over 1.5 s (rad)",
               pick(d, "self_motion_rad", posture), "DARAC < 0.1, DRRAC < 0.02",
               lambda a, c: a < 0.1 and c < 0.02),
        _claim(name_d, "the flange holds its position throughout (all four runs)",
               "largest position error (m), worst of posture off / on",
               {c: max(d[c]["max_error_m"], d[c + posture]["max_error_m"]) for c in COMPARED},
               "< 1e-4 for both", lambda a, c: max(a, c) < 1e-4),
    ]


def panda(runs: Runs, out_dir: str) -> GroupResult:
    """The Franka Emika Panda, beyond the paper (docs/panda.md): DARAC's fluctuation against
    DRRAC's rest at a pose-workspace boundary (``panda_pose_boundary.png``) and null-space drift
    with and without the posture task (``panda_nullspace_drift.png``); summary tables and
    :func:`panda_checks` as a table (they do not decide the exit code)."""
    boundary = _laws(runs, PANDA_POSE_BOUNDARY)
    drift = {spec.key[1]: runs[spec.key] for spec in PANDA_SPECS
             if spec.scenario is PANDA_NULLSPACE_DRIFT}
    b, d = panda_summaries(runs)
    checks = [(c.scenario, c.claim, c.quantity, c.darac, c.drrac, c.criterion,
               "holds" if c.passed else "does not hold") for c in panda_checks(b, d)]
    return GroupResult(
        tables=[_table(PANDA_POSE_BOUNDARY.description, [(c, *v.values()) for c, v in b.items()],
                       ("controller", *b["darac"].keys())),
                _table(PANDA_NULLSPACE_DRIFT.description + "; posture task: K_n "
                       f"{PANDA_POSTURE['nullspace_kp']:g} 1/s², D_n "
                       f"{PANDA_POSTURE['nullspace_kd']:g} 1/s, q_rest = the ready pose",
                       [(label, *v.values()) for label, v in d.items()],
                       ("run", *d["darac"].keys())),
                _table("the Panda's criteria (beyond the paper)", checks,
                       ("scenario", "claim", "quantity", "DARAC", "DRRAC", "criterion",
                        "Panda"))],
        figures=[figures.panda_boundary_figure(
                     boundary, os.path.join(out_dir, f"{PANDA_POSE_BOUNDARY.name}.png"),
                     PANDA_POSE_BOUNDARY.description),
                 figures.panda_drift_figure(
                     drift, os.path.join(out_dir, f"{PANDA_NULLSPACE_DRIFT.name}.png"),
                     PANDA_NULLSPACE_DRIFT.description)],
    )


#: The scenario groups of ``drrac-gym reproduce`` in run order; ``--only`` picks among them.
SCENARIO_GROUPS: dict[str, Group] = {
    g.name: g for g in (
        Group("two_link", _compared(TWO_LINK_OUTSIDE, quick=True)
              + _compared(TWO_LINK_SINGULAR, quick=True), two_link_claims),
        Group("beyond_paper", tuple(RunSpec(TWO_LINK_OUTSIDE, c, kw, label, quick=True)
                                    for label, c, kw in BEYOND_PAPER), beyond_paper),
        Group("puma_exp1", _compared(PUMA_EXP1) + _compared(PUMA_EXP1_RIGHT_ARM), puma_exp1),
        Group("puma_exp2", _compared(PUMA_EXP2), puma_exp2),
        Group("puma_exp3", sum(map(_compared, EXP3_FORMS), ()) + _compared(PUMA_ONE_SAMPLE),
              puma_exp3),
        Group("torque_limits", sum(map(_compared, (*TORQUE_STUDY.values(),
                                                    *SPEED_STUDY.values())), ()), torque_limits),
        Group("panda", PANDA_SPECS, panda),
    )
}
GROUPS = tuple(SCENARIO_GROUPS)


def write_claims(claims: list[Claim], out_dir: str) -> None:
    """``claims.json``, ``claims.md`` (Markdown) and ``claims.txt`` (plain text) in ``out_dir``."""
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "claims.json"), "w") as f:
        json.dump([asdict(c) for c in claims], f, indent=2)
    for name, fmt in (("claims.md", "github"), ("claims.txt", "simple")):
        with open(os.path.join(out_dir, name), "w") as f:
            f.write(claims_table(claims, fmt=fmt) + "\n")


def claims_table(claims: list[Claim], fmt: str = "simple") -> str:
    """The claims as a table (``tabulate`` format ``fmt``; Markdown formats escape ``|``)."""
    value = lambda x: "–" if x is None else f"{x:.4g}"
    cell = (lambda text: text.replace("|", "\\|")) if fmt in ("github", "pipe") else str
    rows = [(c.scenario, cell(c.claim), cell(c.quantity), value(c.darac), value(c.drrac),
             cell(c.criterion), "PASS" if c.passed else "FAIL") for c in claims]
    return tabulate(rows, headers=("scenario", "claim", "quantity", "DARAC", "DRRAC",
                                   "criterion", "result"), tablefmt=fmt)


def record_videos(group: Group, out_dir: str, quick: bool = False) -> list[str]:
    """``out_dir/videos/<scenario>.mp4`` for each scenario of ``group`` that runs the compared
    laws with the env's defaults (not the beyond-paper variants) for at least
    :data:`~drrac_gym.video.MIN_DURATION`: DARAC and DRRAC side by side
    (:func:`drrac_gym.video.record_scenario`), as long as the group's runs."""
    plain = {spec.scenario.name: spec for spec in group.specs
             if not spec.env_kwargs and not spec.label and spec.controller in COMPARED}
    paths = []
    for spec in plain.values():
        duration = QUICK_DURATION if quick and spec.quick else spec.scenario.duration
        if duration < MIN_DURATION:
            continue
        path = os.path.join(out_dir, "videos", f"{spec.scenario.name}.mp4")
        record_scenario(spec.scenario, path, COMPARED, duration)
        paths.append(path)
    return paths


def reproduce(out_dir: str, quick: bool = False, only: list[str] | None = None,
              video: bool = False) -> int:
    """Run the scenario groups, print their tables and the claims, write the figures and
    ``claims.{json,md,txt}`` to ``out_dir`` (and, with ``video``, :func:`record_videos`); return
    the exit code (1 if a claim fails, 2 for an unknown group)."""
    selected = list(GROUPS) if not only else list(only)
    unknown = sorted(set(selected) - set(GROUPS))
    if unknown:
        print(f"drrac-gym reproduce: unknown scenario group(s) {unknown}; allowed: "
              f"{', '.join(GROUPS)}", file=sys.stderr)
        return 2
    if video:
        try:
            check_available()
        except ImportError as err:
            print(f"drrac-gym reproduce: {err}", file=sys.stderr)
            return 2
    os.makedirs(out_dir, exist_ok=True)
    claims: list[Claim] = []
    for name in GROUPS:
        if name not in selected:
            continue
        group = SCENARIO_GROUPS[name]
        result = group.analyse({spec.key: simulate(spec, quick) for spec in group.specs}, out_dir)
        claims += result.claims
        for table in result.tables:
            print(table, end="\n\n")
        if video:
            for path in record_videos(group, out_dir, quick):
                print(f"wrote {path}")
    if claims:
        print(claims_table(claims))
    write_claims(claims, out_dir)
    print(f"\nwrote figures and claims.json / .md / .txt to {out_dir}")
    return 0 if all(c.passed for c in claims) else 1
