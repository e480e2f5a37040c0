"""The benchmarks' workload: an env commanded back and forth between two joint configurations
(``CONFIGS``, a switch every ``SWITCH`` steps), and the timers that split its step into law and
loop. Shared by ``bench.py`` and ``batched.py``."""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator

import gymnasium as gym
import numpy as np

import drrac_gym  # noqa: F401 (registers the envs)
from drrac_gym.control import kernel

#: Env steps between switches of the commanded configuration.
SWITCH = 25
#: Start configuration A and target configuration B (rad) per env.
CONFIGS: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = {
    "drrac_gym/TwoLink-v0": ((0.3, 1.4), (1.0, 0.9)),
    "drrac_gym/Puma560Position-v0": (
        (-0.37, 1.70, -2.19, 0.3, 0.49, 0.37), (0.0, 1.45, -1.9, 0.3, 0.49, 0.37)),
    "drrac_gym/Puma560Pose-v0": (
        (-0.37, 1.70, -2.19, 0.3, 0.49, 0.37), (0.0, 1.45, -1.9, 0.6, 0.8, 0.1)),
    # From about Franka's ready pose: σ_min ≥ 0.19 of the 3 × 7 and 6 × 7 Jacobians at both.
    "drrac_gym/PandaPosition-v1": (
        (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785), (0.4, -0.3, 0.3, -2.0, 0.3, 1.9, 0.5)),
    "drrac_gym/PandaPose-v1": (
        (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785), (0.4, -0.3, 0.3, -2.0, 0.3, 1.9, 0.5)),
}


class Timer:
    """Times a method of one env instance (an instance attribute shadowing it) until removed."""

    def __init__(self, obj: object, name: str) -> None:
        self.total, self.calls, self._obj, self._name = 0.0, 0, obj, name
        inner = getattr(obj, name)

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            out = inner(*args, **kwargs)
            self.total += time.perf_counter() - t0
            self.calls += 1
            return out

        setattr(obj, name, timed)

    def remove(self) -> None:
        delattr(self._obj, self._name)


class Workload:
    """An env under the A/B target workload of the module docstring, stepped in chunks."""

    def __init__(self, env_id: str, controller: str, **env_kwargs) -> None:
        self.env = gym.make(env_id, controller=controller, **env_kwargs)
        self.base = base = self.env.unwrapped
        qa, qb = (np.asarray(q, dtype=float) for q in CONFIGS[env_id])
        self.actions = []
        for q in (qb, qa):
            base.reset(options={"q0": q})
            self.actions.append(base.action_from_target(base.controller.measure()[0]))
        self.options = {"q0": qa}
        self.env.reset(seed=0, options=self.options)
        self.t, self.failures, self.min_sigma = 0, 0, np.inf

    def run(self, steps: int) -> float:
        """Wall s spent in ``env.step`` over ``steps`` steps (resets are not timed)."""
        wall = 0.0
        for _ in range(steps):
            action = self.actions[(self.t // SWITCH) % 2]
            t0 = time.perf_counter()
            _, _, terminated, truncated, info = self.env.step(action)
            wall += time.perf_counter() - t0
            self.t += 1
            self.failures += info["numerical_failure"]
            sigma_min = info["ticks"]["sigma_min"][info["ticks"].get("valid", slice(None))]
            if sigma_min.size:
                self.min_sigma = min(self.min_sigma, float(sigma_min.min()))
            if terminated or truncated:
                self.env.reset(options=self.options)
                self.t = 0
        return wall

    def run_timed(self, steps: int, timers: dict[str, float]) -> float:
        """:meth:`run`, adding to ``timers`` the time spent in the controller's ``command_batch``
        (law) and ``physics`` (computed torque + physics + measurement), or, where the step's
        ticks run compiled, in that one call (law + computed torque + physics + measurement)."""
        if self.base.tick_loop.compiled:
            with timed_compiled_step() as step:
                wall = self.run(steps)
            timers["loop"] += step.total
            return wall
        ctl = self.base.controller
        law, physics = Timer(ctl, "command_batch"), Timer(ctl, "physics")
        wall = self.run(steps)
        law.remove()
        physics.remove()
        timers["law"] += law.total
        timers["loop"] += physics.total
        return wall


class TimedCall:
    """``fn`` with the time spent in it added up in ``total``."""

    def __init__(self, fn: Callable[..., object]) -> None:
        self.fn, self.total = fn, 0.0

    def __call__(self, *args: object, **kwargs: object) -> object:
        t0 = time.perf_counter()
        out = self.fn(*args, **kwargs)
        self.total += time.perf_counter() - t0
        return out


@contextlib.contextmanager
def timed_compiled_step() -> Iterator[TimedCall]:
    """While inside, the tick loops' compiled step (``kernel.RUN``) adds up its time."""
    step = TimedCall(kernel.RUN)
    kernel.RUN = step
    try:
        yield step
    finally:
        kernel.RUN = step.fn
