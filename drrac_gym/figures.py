"""Matplotlib figures of the reproduced scenarios, one PNG per scenario, both laws overlaid."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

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


def _contact_time(run: ScenarioRun, band: float = 0.02) -> float | None:
    hit = np.flatnonzero(run.trace["sigma_min"] < band)
    return float(run.trace["time"][hit[0]]) if hit.size else None


def fluctuation_figure(runs: dict[str, ScenarioRun], path: str, title: str) -> str:
    """Figs. 3/4: tip error, v_minᵀq̈ and v_minᵀq̇ against time; first singular contact marked."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for name, run in runs.items():
        t = run.trace["time"]
        acc, vel = degenerate_components(run)
        style = {"color": COLORS[name], "label": LABELS[name], "lw": 1.0}
        axes[0].plot(t, run.error, **style)
        axes[1].plot(t, acc, **style)
        axes[2].plot(t, vel, **style)
        contact = _contact_time(run)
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


def error_figure(runs: dict[str, ScenarioRun], path: str, title: str) -> str:
    """Fig. 5: tip error against time, log scale."""
    fig, ax = plt.subplots(figsize=(8, 4))
    for name, run in runs.items():
        ax.semilogy(run.trace["time"], np.maximum(run.error, 1e-12), color=COLORS[name],
                    label=LABELS[name])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("tip error (m)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax.set_title(title)
    return _save(fig, path)


def _save(fig: plt.Figure, path: str) -> str:
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
