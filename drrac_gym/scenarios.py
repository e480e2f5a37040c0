"""The paper's scenarios as data, and a runner that commands a fixed target every control tick.

A :class:`Scenario` pins the start state and the commanded target; :func:`run_scenario` runs it
under one controller and returns the concatenated per-tick trace (``info["ticks"]`` of every
step). These feed ``drrac-gym reproduce``, the notebooks and the claim tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from drrac_gym.metrics import concatenate_ticks


@dataclass(frozen=True)
class Scenario:
    """A fixed-target run of the paper.

    Attributes:
        name: identifier, e.g. ``"two_link_outside"``.
        env_id: registered env id.
        reset_options: ``reset`` options pinning the start (``ee0``/``q0``, ``qd0``).
        target: the commanded (and goal) task-space point, base frame.
        duration: simulated time (s).
        env_kwargs: constructor kwargs besides ``controller``.
        description: one line for tables and figure titles.
    """

    name: str
    env_id: str
    reset_options: dict[str, Any]
    target: tuple[float, ...]
    duration: float
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    description: str = ""


@dataclass
class ScenarioRun:
    """Result of one scenario under one controller: the trace and the final step's info."""

    scenario: Scenario
    controller: str
    trace: dict[str, np.ndarray]
    final_info: dict[str, Any]
    control_period: float

    @property
    def error(self) -> np.ndarray:
        """Task-position error ‖x − target‖ per tick (m)."""
        p = self.trace["ee"].shape[1]
        return np.linalg.norm(self.trace["ee"] - np.asarray(self.scenario.target[:p]), axis=1)


TWO_LINK_OUTSIDE = Scenario(
    name="two_link_outside",
    env_id="drrac_gym/TwoLink-v0",
    reset_options={"ee0": (0.0, 0.5)},
    target=(0.0, 1.2),
    duration=2.0,
    description="two-link, tip (0, 0.5) → target (0, 1.2) outside the workspace (Figs. 3/4)",
)

TWO_LINK_SINGULAR = Scenario(
    name="two_link_singular",
    env_id="drrac_gym/TwoLink-v0",
    reset_options={"ee0": (0.0, 0.5)},
    target=(0.0, 1.0),
    duration=2.0,
    description="two-link, tip (0, 0.5) → target (0, 1), the singular point (Fig. 5)",
)


def run_scenario(
    scenario: Scenario, controller: str, duration: float | None = None, **env_kwargs: Any
) -> ScenarioRun:
    """Run ``scenario`` under ``controller`` for ``duration`` s (default: the scenario's),
    commanding its target at every tick. Extra ``env_kwargs`` override the scenario's."""
    kwargs = {**scenario.env_kwargs, **env_kwargs, "controller": controller}
    env = gym.make(scenario.env_id, max_episode_steps=None, **kwargs)
    try:
        base = env.unwrapped
        _, info = env.reset(
            seed=0, options={**scenario.reset_options, "goal": np.asarray(scenario.target)}
        )
        action = base.action_from_target(np.asarray(scenario.target))
        steps = max(1, int(round((scenario.duration if duration is None else duration) / base.dt)))
        ticks = []
        for _ in range(steps):
            _, _, terminated, truncated, info = env.step(action)
            ticks.append(info["ticks"])
            if terminated or truncated:
                break
        return ScenarioRun(scenario, controller, concatenate_ticks(ticks), info, base.control_period)
    finally:
        env.close()
