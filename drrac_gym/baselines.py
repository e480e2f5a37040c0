"""Scripted baseline policies with Stable-Baselines3's ``predict`` interface.

Each policy is built from an env (``GoalPolicy(env)``; any env whose unwrapped env is a
:class:`~drrac_gym.envs.arm_env.ArmEnv`) and reads the end-effector and goal
positions from the observation, whose layout starts
``[cos q (n), sin q (n), q̇ (n), ee (p), goal (p), goal − ee (p), ...]`` with n = ``n_joints``
and p = ``position_dim`` (σ_min, and the pose env's orientation entries, follow). It returns the action that commands its chosen target
through the env's action mapping (``action_from_target``, vectorised): ``"absolute"`` (target box),
``"goal_offset"`` or ``"projected_offset"`` mode. ``predict`` takes one observation (obs_dim,) or a batch (N, obs_dim)
from a vector env and returns actions of shape (act_dim,) or (N, act_dim), float32, and the
unchanged ``state`` (the policies are stateless: they re-plan from the observation every step).

Policies (``margin`` in metres, default :data:`DEFAULT_MARGIN`), and what each aims at:

* :class:`GoalPolicy` — aims at the goal itself, reachable or not: for an unreachable goal the
  arm is driven onto the singular boundary, where the law decides what happens (DARAC
  fluctuates there, DRRAC rests).
* :class:`ProjectedGoalPolicy` — aims at ``workspace.project_inside(goal, margin)``: the nearest
  reachable point kept ``margin`` inside the boundary (two-link: the radius clipped into
  [r_in + margin, r_out − margin]), so the arm never has to sit on a singular boundary; a
  reachable goal deeper than ``margin`` is aimed at exactly.
* :class:`DetourPolicy` — aims where :class:`ProjectedGoalPolicy` does, but if the straight
  segment from the end-effector to that point crosses an unreachable region (two-link: the
  hole r < r_in; PUMA: the cylinder of radius d3 about joint 1), first at
  ``workspace.detour_waypoint(ee, goal, margin)``: a waypoint on that region's boundary, offset
  by ``margin``, on the shorter side; once the path is clear, the projected point.

The default margin (3 mm) is inside the v1 envs' ``success_tolerance`` (5 mm), so a baseline
that comes to rest at its aim point settles within the tolerance of the optimal point and
counts as a success; a margin of ``success_tolerance`` or more never does for a goal beyond
the boundary.

The workspace geometry comes from ``env.unwrapped.workspace``, which must provide
``project_inside(x, margin)`` and ``detour_waypoint(start, goal, margin)`` (see
:class:`drrac_gym.robots.workspace.Workspace`). For an env whose action has more components than
the position (the pose env: position + orientation), the extra components command the goal's
orientation, read from ``env.unwrapped.goal`` through the env's ``action_from_target`` at each
call (so for a batch from a vector env they are those of the env the policy was built from; use
one policy per env there).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from drrac_gym import validation as check
from drrac_gym.errors import ArgumentTypeError, InvalidArgumentError
from drrac_gym.tasks.position import PROJECTED_MARGIN

__all__ = [
    "BASELINES",
    "BASELINE_ARGUMENTS",
    "DEFAULT_MARGIN",
    "DetourPolicy",
    "GoalPolicy",
    "ProjectedGoalPolicy",
    "ScriptedPolicy",
    "make_baseline",
]

#: Default distance (m) kept from the workspace boundary by the projected and detour policies:
#: inside the v1 envs' ``success_tolerance`` (5 mm), so that resting there is a success; the
#: zero action of ``action_mode="projected_offset"`` commands the same point.
DEFAULT_MARGIN = PROJECTED_MARGIN


class ScriptedPolicy:
    """Base class: observation parsing and the vectorised target → action mapping."""

    name = "scripted"

    def __init__(self, env: Any) -> None:
        base = env.unwrapped
        self.env = env
        self.n_joints = int(base.n_joints)
        self.position_dim = p = int(base.position_dim)
        self.observation_space = env.observation_space
        self.action_space = env.action_space
        self.obs_dim = int(np.prod(env.observation_space.shape))
        if self.obs_dim < 3 * self.n_joints + 3 * p + 1:
            raise InvalidArgumentError(
                f"observation of size {self.obs_dim} does not match the drrac_gym layout "
                f"(at least 3·{self.n_joints} + 3·{p} + 1)"
            )
        self.act_dim = int(np.prod(env.action_space.shape))
        self.action_mode = check.choice(f"the action_mode of {type(self).__name__}'s env",
                                        base.action_mode,
                                        ("absolute", "goal_offset", "projected_offset"))
        self.workspace = base.workspace
        self._base = base
        self._ee = slice(3 * self.n_joints, 3 * self.n_joints + p)
        self._goal = slice(3 * self.n_joints + p, 3 * self.n_joints + 2 * p)
        self._low = np.asarray(base.target_low, dtype=float)
        self._high = np.asarray(base.target_high, dtype=float)
        self._center = 0.5 * (self._high + self._low)
        self._half = 0.5 * (self._high - self._low)
        self._scale = float(base.action_scale)

    # --------------------------------------------------------------------- interface
    def target(self, ee: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """Position target (p,) for one observation's end-effector and goal positions."""
        raise NotImplementedError

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation)
        if obs.dtype.kind not in "iuf":
            raise InvalidArgumentError(f"observation must be numeric, got dtype {obs.dtype}")
        obs = obs.astype(float)
        single = obs.ndim == 1
        batch = obs.reshape(1, -1) if single else obs
        if batch.ndim != 2 or batch.shape[1] != self.obs_dim:
            raise InvalidArgumentError(
                f"observation must have shape ({self.obs_dim},) or (N, {self.obs_dim}), "
                f"got {obs.shape}"
            )
        if not np.all(np.isfinite(batch)):
            raise InvalidArgumentError("observation must be finite (the envs never return NaN or inf)")
        ee, goal = batch[:, self._ee], batch[:, self._goal]
        targets = np.stack([self.target(e, g) for e, g in zip(ee, goal)])
        actions = self.actions_from_targets(targets, goal)
        return (actions[0] if single else actions), state

    def actions_from_targets(self, targets: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """Actions (N, act_dim) commanding position targets (N, p) (vectorised
        ``action_from_target``; targets are clipped to the target box first)."""
        p = self.position_dim
        pos = np.clip(targets, self._low[:p], self._high[:p])
        if self.action_mode == "absolute":
            action = (pos - self._center[:p]) / self._half[:p]
        elif self.action_mode == "goal_offset":
            action = (pos - goals) / self._scale
        else:
            references = [self.workspace.project_inside(g, PROJECTED_MARGIN) for g in goals]
            action = (pos - np.asarray(references, dtype=float)) / self._scale
        if self.act_dim > p:
            action = np.hstack([action, np.broadcast_to(self._extra_action(), (len(pos),
                                                                               self.act_dim - p))])
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    def _extra_action(self) -> np.ndarray:
        """Action components beyond the position (pose env: orientation), commanding the goal's
        (``env.unwrapped.goal``) through the env's own ``action_from_target`` (with the position
        of the action's reference, which every mode can command)."""
        base, p = self._base, self.position_dim
        goal = np.asarray(base.goal, dtype=float)
        reference = np.asarray(base.action_reference, dtype=float)[:p]
        target = np.r_[np.clip(reference, self._low[:p], self._high[:p]), goal[p:]]
        return np.asarray(base.action_from_target(target), dtype=float)[p:]

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class GoalPolicy(ScriptedPolicy):
    """Command the goal itself (reachable or not)."""

    name = "goal"

    def target(self, ee: np.ndarray, goal: np.ndarray) -> np.ndarray:
        return goal


class ProjectedGoalPolicy(ScriptedPolicy):
    """Command the nearest reachable point to the goal, kept ``margin`` (m) inside the boundary."""

    name = "projected"

    def __init__(self, env: Any, margin: float = DEFAULT_MARGIN) -> None:
        super().__init__(env)
        margin = check.positive("margin (m)", margin, allow_zero=True)
        if not hasattr(self.workspace, "project_inside"):
            raise ArgumentTypeError(
                f"{type(self).__name__} needs the workspace ({type(self.workspace).__name__}) "
                "to provide project_inside(x, margin)"
            )
        self.margin = margin
        self.workspace.project_inside(np.zeros(self.position_dim) + 0.5, margin)  # checks margin

    def target(self, ee: np.ndarray, goal: np.ndarray) -> np.ndarray:
        return np.asarray(self.workspace.project_inside(goal, self.margin), dtype=float)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(margin={self.margin})"


class DetourPolicy(ProjectedGoalPolicy):
    """As :class:`ProjectedGoalPolicy` (the same ``margin``, m), routing round an unreachable
    region that lies across the straight path from the end-effector to the (projected) goal
    through a boundary waypoint."""

    name = "detour"

    def __init__(self, env: Any, margin: float = DEFAULT_MARGIN) -> None:
        super().__init__(env, margin)
        if not hasattr(self.workspace, "detour_waypoint"):
            raise ArgumentTypeError(
                f"DetourPolicy needs the workspace ({type(self.workspace).__name__}) to provide "
                "detour_waypoint(start, goal, margin)"
            )

    def target(self, ee: np.ndarray, goal: np.ndarray) -> np.ndarray:
        projected = super().target(ee, goal)
        waypoint = self.workspace.detour_waypoint(ee, projected, self.margin)
        return projected if waypoint is None else np.asarray(waypoint, dtype=float)


#: name -> class of the scripted baselines (as used by ``drrac-gym evaluate --policy``).
BASELINES: dict[str, type[ScriptedPolicy]] = {
    "goal": GoalPolicy,
    "projected": ProjectedGoalPolicy,
    "detour": DetourPolicy,
}


#: The arguments each baseline takes (``make_baseline``'s keywords; ``detour:margin=0.003`` on
#: the command line).
BASELINE_ARGUMENTS: dict[str, tuple[str, ...]] = {
    "goal": (), "projected": ("margin",), "detour": ("margin",),
}


def make_baseline(name: str, env: Any, margin: float | None = None) -> ScriptedPolicy:
    """Build the baseline ``name`` (a key of :data:`BASELINES`) for ``env``; ``margin`` (m, None:
    :data:`DEFAULT_MARGIN`) for the baselines that take one, ignored by ``goal``."""
    if name not in BASELINES:
        raise InvalidArgumentError(f"unknown baseline {name!r}; allowed: {', '.join(BASELINES)}")
    cls = BASELINES[name]
    if cls is GoalPolicy:
        return cls(env)
    return cls(env, DEFAULT_MARGIN if margin is None else margin)
