"""Matplotlib figures of the reproduced scenarios, one PNG per scenario, both laws overlaid.

The figures are built on :class:`matplotlib.figure.Figure` directly, not through ``pyplot``, so
importing this module leaves the user's backend alone (e.g. a notebook's inline backend).
"""

from __future__ import annotations

import os

import numpy as np
from matplotlib.figure import Figure

from drrac_gym.control import SINGULAR_BAND
from drrac_gym.robots.puma560 import D3, base_to_paper
from drrac_gym.scenarios import ScenarioRun

COLORS = {"darac": "tab:red", "drrac": "tab:blue", "rac": "tab:gray", "wampler_leifer": "tab:green"}
LABELS = {"darac": "DARAC", "drrac": "DRRAC", "rac": "RAC (undamped)",
          "wampler_leifer": "Wampler–Leifer"}


def degenerate_components(run: ScenarioRun) -> tuple[np.ndarray, np.ndarray]:
    """v_minᵀq̈* and v_minᵀq̇ per tick, with the sign of v_min fixed by continuity (each tick's
    v_min oriented along the previous one), so the curves do not flip with the SVD's sign."""
    v = run.trace["v_min"].copy()
    for k in range(1, len(v)):
        if v[k] @ v[k - 1] < 0.0:
            v[k] = -v[k]
    return np.einsum("ij,ij->i", v, run.trace["qacc"]), np.einsum("ij,ij->i", v, run.trace["qvel"])


def fluctuation_figure(runs: dict[str, ScenarioRun], path: str, title: str) -> str:
    """Figs. 3/4: tip error, v_minᵀq̈ and v_minᵀq̇ against time; first singular contact marked."""
    fig = Figure(figsize=(8, 8))
    axes = fig.subplots(3, 1, sharex=True)
    for name, run in runs.items():
        t = run.trace["time"]
        acc, vel = degenerate_components(run)
        style = {"color": COLORS[name], "label": LABELS[name], "lw": 1.0}
        axes[0].plot(t, run.error, **style)
        axes[1].plot(t, acc, **style)
        axes[2].plot(t, vel, **style)
        contact = run.first_time(run.trace["sigma_min"] < SINGULAR_BAND)
        if contact is not None:
            for ax in axes:
                ax.axvline(contact, color=COLORS[name], ls=":", lw=0.8)
    axes[0].set_ylabel("tip error ‖x − x_d‖ (m)")
    axes[1].set_ylabel("v_minᵀ q̈* (rad/s²)")
    axes[1].set_yscale("symlog", linthresh=1.0)
    axes[2].set_ylabel("v_minᵀ q̇ (rad/s)")
    axes[2].set_xlabel("time (s)  — dotted: first σ_min < 0.02")
    axes[0].legend()
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    return _save(fig, path)


def torque_mode_figure(runs: dict[str, dict[str, ScenarioRun]], path: str, title: str) -> str:
    """|v_minᵀq̇| against time under each torque handling (``runs``: torque_mode -> law -> run),
    log scale, one panel per mode."""
    fig = Figure(figsize=(8, 2.6 * len(runs)))
    axes = fig.subplots(len(runs), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (mode, laws) in zip(axes, runs.items()):
        for name, run in laws.items():
            ax.semilogy(run.trace["time"], np.maximum(run.trace["degenerate_speed"], 1e-9),
                        color=COLORS[name], label=LABELS[name], lw=1.0)
        ax.set_ylabel(f"|v_minᵀ q̇| (rad/s)\ntorque_mode={mode!r}")
        ax.grid(alpha=0.3, which="both")
    axes[0].legend()
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title)
    return _save(fig, path)


def error_figure(runs: dict[str, ScenarioRun], path: str, title: str) -> str:
    """Fig. 5: tip error against time, log scale."""
    fig = Figure(figsize=(8, 4))
    ax = fig.subplots()
    for name, run in runs.items():
        ax.semilogy(run.trace["time"], np.maximum(run.error, 1e-12), color=COLORS[name],
                    label=LABELS[name])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tip error (m)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax.set_title(title)
    return _save(fig, path)


def puma_path_figure(runs: dict[str, ScenarioRun], path: str, title: str) -> str:
    """Paper Figs. 6–9: the wrist-centre path in the paper's x–y plane with the singular circle
    (radius d3 = 0.15005 m about the joint-1 axis), the position error and the distance from the
    circle against time. A cross marks the first tick with a joint at its limit, if any."""
    fig = Figure(figsize=(11, 5.5))
    grid = fig.add_gridspec(2, 2, width_ratios=(1.0, 1.3))
    ax_xy = fig.add_subplot(grid[:, 0])
    ax_err = fig.add_subplot(grid[0, 1])
    ax_ring = fig.add_subplot(grid[1, 1], sharex=ax_err)
    angle = np.linspace(0.0, 2.0 * np.pi, 361)
    ax_xy.fill(D3 * np.cos(angle), D3 * np.sin(angle), color="0.9", zorder=0)
    ax_xy.plot(D3 * np.cos(angle), D3 * np.sin(angle), color="0.3", lw=1.0,
               label="singular circle (r = d3)")
    for name, run in runs.items():
        t = run.trace["time"]
        xy = base_to_paper(run.trace["ee"])[:, :2]
        style = {"color": COLORS[name], "label": LABELS[name], "lw": 1.0}
        ax_xy.plot(xy[:, 0], xy[:, 1], **style)
        ax_err.plot(t, run.error, **style)
        ring_mm = 1e3 * (np.hypot(xy[:, 0], xy[:, 1]) - D3)
        ax_ring.semilogy(t, np.maximum(ring_mm, 1e-4), **style)
        limit = run.trace.get("joint_limit")
        t_limit = None if limit is None else run.first_time(limit.any(axis=1))
        if t_limit is not None:
            k = int(np.searchsorted(t, t_limit))
            ax_xy.plot(*xy[k], "x", color=COLORS[name], ms=9, mew=2)
            for ax in (ax_err, ax_ring):
                ax.axvline(t_limit, color=COLORS[name], ls="--", lw=0.8)
    start = base_to_paper(next(iter(runs.values())).trace["ee"][0])
    target = base_to_paper(np.asarray(next(iter(runs.values())).scenario.target[:3]))
    ax_xy.plot(*start[:2], "ko", ms=5)
    ax_xy.annotate("start", start[:2], textcoords="offset points", xytext=(5, 5))
    ax_xy.plot(*target[:2], "k*", ms=10)
    ax_xy.annotate("target", target[:2], textcoords="offset points", xytext=(5, -12))
    ax_xy.set_aspect("equal")
    ax_xy.set_xlabel("x (m, paper frame)")
    ax_xy.set_ylabel("y (m, paper frame)")
    ax_xy.legend(fontsize=8, loc="lower left")
    ax_err.set_ylabel("position error (m)")
    ax_ring.set_ylabel("distance from the\nsingular circle (mm)")
    ax_ring.set_xlabel("time (s)" + ("  — dashed / ×: a joint reaches its limit"
                                     if any("joint_limit" in r.trace and r.trace["joint_limit"].any()
                                            for r in runs.values()) else ""))
    for ax in (ax_xy, ax_err, ax_ring):
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def puma_wrist_figure(runs: dict[str, ScenarioRun], path: str, title: str) -> str:
    """Paper Fig. 10: q4, q5 and q6 against time; dotted: first |q5| < 0.01 rad."""
    fig = Figure(figsize=(8, 7))
    axes = fig.subplots(3, 1, sharex=True)
    for name, run in runs.items():
        t, q = run.trace["time"], np.rad2deg(run.trace["qpos"])
        t_q5 = run.first_time(np.abs(run.trace["qpos"][:, 4]) < 0.01)
        for ax, joint in zip(axes, (3, 4, 5)):
            ax.plot(t, q[:, joint], color=COLORS[name], label=LABELS[name], lw=1.0)
            if t_q5 is not None:
                ax.axvline(t_q5, color=COLORS[name], ls=":", lw=0.8)
    for ax, joint in zip(axes, (4, 5, 6)):
        ax.set_ylabel(f"q{joint} (deg)")
        ax.grid(alpha=0.3)
    axes[0].legend()
    axes[2].set_xlabel("time (s)  — dotted: first |q5| < 0.01 rad")
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def panda_boundary_figure(runs: dict[str, ScenarioRun], path: str, title: str) -> str:
    """A pose target beyond the Panda's reach: position error, |v_minᵀq̇| and σ_min of the task
    Jacobian against time (log scales for the last two); dotted: first σ_min < 0.02, dashed:
    first tick with a joint at its limit."""
    fig = Figure(figsize=(8, 8))
    axes = fig.subplots(3, 1, sharex=True)
    for name, run in runs.items():
        t = run.trace["time"]
        style = {"color": COLORS[name], "label": LABELS[name], "lw": 1.0}
        axes[0].plot(t, run.error, **style)
        axes[1].semilogy(t, np.maximum(run.trace["degenerate_speed"], 1e-9), **style)
        axes[2].semilogy(t, np.maximum(run.trace["sigma_min"], 1e-9), **style)
        for mask, ls in ((run.trace["sigma_min"] < SINGULAR_BAND, ":"),
                         (run.trace["joint_limit"].any(axis=1), "--")):
            when = run.first_time(mask)
            if when is not None:
                for ax in axes:
                    ax.axvline(when, color=COLORS[name], ls=ls, lw=0.8)
    axes[0].set_ylabel("position error ‖x − x_d‖ (m)")
    axes[1].set_ylabel("|v_minᵀ q̇| (rad/s)")
    axes[2].set_ylabel("σ_min of the task Jacobian")
    axes[2].axhline(SINGULAR_BAND, color="0.5", lw=0.8)
    axes[2].set_xlabel("time (s)  — dotted: first σ_min < 0.02; dashed: first joint at a limit")
    axes[0].legend()
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def panda_drift_figure(runs: dict[str, ScenarioRun], path: str, title: str) -> str:
    """Null-space drift (``runs``: label -> run; colour by law, dashed where the label is not the
    law's name, i.e. with the posture task): ‖q̇_N‖ (log), its integral ∫‖q̇_N‖ dt (the
    ``self_motion`` while σ_min stays out of the singular band) and ‖q − q(0)‖ against time, all
    on log scales."""
    fig = Figure(figsize=(8, 8))
    axes = fig.subplots(3, 1, sharex=True)
    for label, run in runs.items():
        t, speed = run.trace["time"], run.nullspace_speed
        style = {"color": COLORS[run.controller], "lw": 1.2,
                 "ls": "-" if label == run.controller else "--",
                 "label": LABELS[run.controller] + label[len(run.controller):]}
        axes[0].semilogy(t, np.maximum(speed, 1e-9), **style)
        axes[1].semilogy(t, np.cumsum(speed) * run.control_period, **style)
        axes[2].semilogy(t[1:], np.maximum(np.linalg.norm(
            run.trace["qpos"][1:] - run.trace["qpos"][0], axis=1), 1e-9), **style)
    axes[0].set_ylabel("null-space joint speed\n‖q̇_N‖ (rad/s)")
    axes[1].set_ylabel("self-motion ∫‖q̇_N‖ dt (rad)")
    axes[2].set_ylabel("‖q − q(0)‖ (rad)")
    axes[2].set_xlabel("time (s)")
    axes[0].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def _save(fig: Figure, path: str) -> str:
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path
