"""``--policy oracle``: the headroom of the scripted family, a reference and not a deployable
policy (it simulates each episode ahead from the env's state, which no real controller can).

The scripted family (:class:`Plan`): aim at what a baseline aims at (``goal``, ``projected`` or
``detour`` of :mod:`drrac_gym.baselines`, with its ``margin``), move the commanded target at
most ``speed`` m/s from where it was (from the end-effector at the start), and first pass one
via point: the point halfway from the start to the first aim point, kept ``via`` m inside the
reachable set (``workspace.project_inside``), until the end-effector is within
:data:`VIA_RADIUS` of it.

At the first step of each episode :class:`OraclePolicy` clones the env's state into a twin env
(the same id and kwargs, ``reset`` with the state's ``q0``, ``qd0`` and ``goal``: the env is
deterministic given them) and runs every plan of :func:`candidate_plans` there to the end of the
episode: every scripted baseline's own choice (``goal``, ``projected`` and ``detour`` at
:data:`~drrac_gym.baselines.DEFAULT_MARGIN` and at the margins of the evaluation's baselines)
first, then a grid of margins × speed limits and two via plans (:data:`GRID_MARGINS`,
:data:`GRID_SPEEDS`, :data:`VIA_DEPTH`): about 16 episodes. It then plays the plan of the
highest return (the first of equal ones), which in the env gives that return again, so on every
episode the oracle's return is at least each scripted baseline's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import gymnasium as gym
import numpy as np

from drrac_gym.baselines import DEFAULT_MARGIN, ScriptedPolicy, make_baseline
from drrac_gym.errors import EvaluationError

__all__ = ["GRID_MARGINS", "GRID_SPEEDS", "OBJECTIVES", "ORACLE", "VIA_DEPTH", "VIA_RADIUS", "OraclePolicy",
           "Plan", "PlanPolicy", "candidate_plans"]

#: The oracle's name as a ``--policy`` value.
ORACLE = "oracle"
#: What the oracle's search maximises (:class:`OraclePolicy`).
OBJECTIVES = ("return", "success")
#: Margins (m) and target speed limits (m/s; None: none) of the oracle's grid.
GRID_MARGINS = (0.001, 0.003, 0.005)
GRID_SPEEDS = (None, 0.5)
#: Depth (m) inside the reachable set of the via point of the oracle's via plans.
VIA_DEPTH = 0.05
#: Distance (m) from the via point at which a plan turns to its aim point.
VIA_RADIUS = 0.02


@dataclass(frozen=True)
class Plan:
    """A member of the scripted family: ``aim`` (a baseline's name) at ``margin`` (m), the target
    moved at most ``speed`` (m/s, None: no limit), through a via point ``via`` m inside the
    reachable set (None: none)."""

    aim: str
    margin: float = DEFAULT_MARGIN
    speed: float | None = None
    via: float | None = None


class PlanPolicy:
    """The policy of a :class:`Plan` in ``env`` (``predict`` as the baselines', one observation
    at a time; its state, the last target and whether the via point is behind, is reset when
    ``episode_start`` is true). A plan without speed limit or via point is its baseline."""

    def __init__(self, env: Any, plan: Plan) -> None:
        self.plan = plan
        self.baseline: ScriptedPolicy = make_baseline(plan.aim, env, plan.margin)
        self._step = env.unwrapped.dt
        self._target: np.ndarray | None = None
        self._via: np.ndarray | None = None

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        plan, base = self.plan, self.baseline
        if plan.speed is None and plan.via is None:
            return base.predict(observation, state, episode_start, deterministic)
        obs = np.asarray(observation, dtype=float)
        ee, goal = obs[base._ee], obs[base._goal]
        aim = base.target(ee, goal)
        if episode_start is None or np.any(episode_start):
            self._target = ee.copy()
            self._via = None if plan.via is None else np.asarray(
                base.workspace.project_inside(0.5 * (ee + aim), plan.via), dtype=float)
        if self._via is not None and np.linalg.norm(ee - self._via) < VIA_RADIUS:
            self._via = None
        target = aim if self._via is None else self._via
        if plan.speed is not None:
            move = target - self._target
            length = float(np.linalg.norm(move))
            limit = plan.speed * self._step
            target = self._target + (move if length <= limit else move * (limit / length))
        self._target = target
        return base.actions_from_targets(target[None], goal[None])[0], state


def candidate_plans(scripted: Sequence[tuple[str, float | None]] = ()) -> list[Plan]:
    """The oracle's plans, without repeats: the baselines at their default margin and at the
    ``scripted`` (name, margin or None) pairs of the evaluation, then the grid and the via plans."""
    plans = [Plan("goal"), Plan("projected"), Plan("detour")]
    plans += [Plan(name, DEFAULT_MARGIN if margin is None or name == "goal" else margin)
              for name, margin in scripted]
    plans += [Plan(aim, margin, speed) for aim in ("projected", "detour")
              for margin in GRID_MARGINS for speed in GRID_SPEEDS]
    plans += [Plan("detour", via=VIA_DEPTH), Plan("goal", speed=GRID_SPEEDS[-1])]
    return list(dict.fromkeys(plans))


def _time_limit(env: Any) -> int | None:
    """The step limit of ``env``'s ``TimeLimit`` wrapper, or None."""
    while isinstance(env, gym.Wrapper):
        if isinstance(env, gym.wrappers.TimeLimit):
            return int(env._max_episode_steps)
        env = env.env
    return None


def _episode_score(env: Any, policy: Any, options: dict[str, Any]) -> tuple[bool, float]:
    """(whether the episode ended a success, its return)."""
    obs, _ = env.reset(options=options)
    start, total = True, 0.0
    while True:
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        start = False
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        if terminated or truncated:
            return bool(info.get("is_success", False)), total


class OraclePolicy:
    """The oracle of the module docstring for ``env`` (a single env made by ``gym.make``, so
    that its spec rebuilds it), with the evaluation's baselines ``scripted`` ((name, margin)
    pairs) in its search. :attr:`returns` and :attr:`successes` hold the last search's return
    of each plan and whether its episode ended a success.

    ``objective``: ``"return"`` plays the plan of the highest return; ``"success"`` the plan of
    the highest return among those whose episode ends a success (:data:`OBJECTIVES`; if none
    does, the highest return), the benchmark's own order (success, then return): the oracle
    ``drrac-gym train --demo oracle`` clones."""

    def __init__(self, env: Any, scripted: Sequence[tuple[str, float | None]] = (),
                 objective: str = "return") -> None:
        if objective not in OBJECTIVES:
            raise ValueError(f"objective: expected one of {', '.join(OBJECTIVES)}, "
                             f"got {objective!r}")
        self.objective = objective
        spec, limit = env.unwrapped.spec, _time_limit(env)
        if spec is None or limit is None:
            raise EvaluationError("the oracle needs an env made by gym.make with a time limit "
                                  "(its spec and limit rebuild it)")
        self.env = env
        self.twin = gym.make(replace(spec, max_episode_steps=limit))
        self.plans = candidate_plans(scripted)
        self.policies = [PlanPolicy(self.twin, plan) for plan in self.plans]
        self.observation_space, self.action_space = env.observation_space, env.action_space
        self.returns: list[float] = []
        self.successes: list[bool] = []
        self._playing: PlanPolicy | None = None
        self._mine = [PlanPolicy(env, plan) for plan in self.plans]

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        if np.asarray(observation).ndim != 1:
            raise EvaluationError("the oracle plays one env, not a batch of observations")
        if self._playing is None or episode_start is None or np.any(episode_start):
            base = self.env.unwrapped
            options = {"q0": base.data.qpos.copy(), "qd0": base.data.qvel.copy(),
                       "goal": base.goal.copy()}
            scores = [_episode_score(self.twin, p, options) for p in self.policies]
            self.successes = [ok for ok, _ in scores]
            self.returns = [total for _, total in scores]
            keys = scores if self.objective == "success" else self.returns
            self._playing = self._mine[max(range(len(keys)), key=keys.__getitem__)]
            episode_start = np.array([True])
        return self._playing.predict(observation, state, episode_start, deterministic)

    @property
    def plan(self) -> Plan | None:
        """The plan being played."""
        return None if self._playing is None else self._playing.plan

    def close(self) -> None:
        self.twin.close()
