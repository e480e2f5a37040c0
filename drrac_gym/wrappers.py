"""Gymnasium wrappers; :class:`EpisodeMetrics` puts the per-episode metrics in ``info``.

``EpisodeMetrics`` accumulates ``info["ticks"]`` of every step of an episode and, on the step that
ends it (``terminated`` or ``truncated``, e.g. by the ``TimeLimit`` of ``gymnasium.make``), adds
``info["episode_metrics"]``: the dict of :func:`drrac_gym.metrics.episode_metrics` (keys
:data:`drrac_gym.metrics.METRIC_NAMES`, plain Python values). Put it outside ``TimeLimit`` (wrap
what ``gymnasium.make`` returns) so that it sees the truncation. In a vector env (Gymnasium 1.x,
default next-step autoreset) the metrics appear in the step's infos as
``infos["episode_metrics"][name]`` (one entry per sub-env) with the mask
``infos["episode_metrics"]["_" + name]`` (or ``infos["_episode_metrics"]``) true for the sub-envs
whose episode just ended.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from drrac_gym.metrics import concatenate_ticks, episode_metrics

__all__ = ["METRIC_THRESHOLDS", "EpisodeMetrics", "EpisodeRecorder"]

#: The thresholds of :func:`~drrac_gym.metrics.episode_metrics` that ``EpisodeMetrics`` takes.
METRIC_THRESHOLDS = ("sigma_singular", "fluctuation_delta", "settle_tolerance")


def _joint_range(model: Any) -> np.ndarray | None:
    """(nv, 2) joint limits of a hinge/slide-only model (±inf for unlimited joints), or None if
    no joint is limited or the model has other joint types."""
    if model is None or not hasattr(model, "jnt_range"):
        return None
    limited = np.asarray(model.jnt_limited, dtype=bool)
    if not limited.any() or model.njnt != model.nv or model.nq != model.nv:
        return None
    jr = np.array(model.jnt_range, dtype=float).reshape(-1, 2)
    jr[~limited] = (-np.inf, np.inf)
    return jr


def _driven_joints(base: Any) -> tuple[int, ...] | None:
    """The columns of ``qvel`` the env's task Jacobian is over (``self_motion``): the env's
    ``driven_joints``, or its controller unit's ``driven``; None if it has neither (then
    :func:`episode_metrics` takes the first as many as ``ticks["v_min"]`` is wide)."""
    for owner, name in ((base, "driven_joints"), (getattr(base, "controller", None), "driven")):
        driven = getattr(owner, name, None)
        if driven is not None:
            return tuple(int(j) for j in driven)
    return None


class EpisodeRecorder:
    """An episode's ticks and its metrics: what :class:`EpisodeMetrics` (and the batched vector
    env, for each sub-env) keeps.

    Args:
        base: the unwrapped env, with ``control_period`` and ``position_dim`` (and, if it has
            them, ``driven_joints`` or ``controller.driven``: the driven joints of
            ``self_motion``; ``model``: its joint limits).
        **metric_kwargs: thresholds passed on to :func:`episode_metrics`
            (:data:`METRIC_THRESHOLDS`), checked here: an unknown name raises ``TypeError``, a bad
            value ``ValueError``. ``sigma_singular`` defaults to the env's ``singular_band``.
    """

    def __init__(self, base: Any, **metric_kwargs: Any) -> None:
        self._control_period = float(base.control_period)
        self._position_dim = int(base.position_dim)
        self._workspace = getattr(base, "workspace", None)
        success = getattr(base, "success", None)
        self._success_kwargs = {} if success is None else {
            "success_tolerance": success.tolerance, "settle_speed": success.speed,
            "settle_time": success.time, "orientation_tolerance": success.orientation_tolerance}
        self._joint_range = _joint_range(getattr(base, "model", None))
        self._driven_joints = _driven_joints(base)
        unknown = sorted(set(metric_kwargs) - set(METRIC_THRESHOLDS))
        if unknown:
            raise TypeError(f"EpisodeMetrics got unknown keyword argument(s) {unknown}; allowed: "
                            f"{', '.join(METRIC_THRESHOLDS)}")
        self._metric_kwargs = dict(metric_kwargs)
        if "sigma_singular" not in self._metric_kwargs and hasattr(base, "singular_band"):
            self._metric_kwargs["sigma_singular"] = float(base.singular_band)
        # Bad threshold values fail here (ValueError naming them), not at the first episode's end.
        episode_metrics({}, np.zeros(self._position_dim), 0.0,
                        control_period=self._control_period, **self._metric_kwargs)
        self._ticks: list[dict[str, np.ndarray]] = []

    @property
    def trace(self) -> dict[str, np.ndarray]:
        """The episode's ticks so far, concatenated."""
        return concatenate_ticks(self._ticks)

    def start(self) -> None:
        """Forget the ticks: a new episode begins."""
        self._ticks = []

    def add(self, ticks: dict[str, np.ndarray]) -> None:
        """One step's ``info["ticks"]``."""
        self._ticks.append(ticks)

    def compute(self, info: dict[str, Any],
                trace: dict[str, np.ndarray] | None = None) -> dict[str, Any]:
        """Metrics of the episode so far, with ``info`` as the last step's info; ``trace`` (as
        :attr:`trace` gives it) in place of the ticks added, if given."""
        p = self._position_dim
        goal = np.asarray(info["goal"], dtype=float)
        kwargs: dict[str, Any] = {}
        if "ee_quat" in info and goal.size >= p + 4:
            kwargs["goal_quat"] = goal[p : p + 4]
            kwargs["final_ee_quat"] = info["ee_quat"]
        if self._workspace is not None:
            kwargs["optimal_point"] = self._workspace.project(goal[:p])
        return episode_metrics(
            self.trace if trace is None else trace,
            goal[:p],
            float(info["optimal_distance"]),
            control_period=self._control_period,
            joint_range=self._joint_range,
            driven_joints=self._driven_joints,
            final_ee=info["ee"],
            numerical_failure=bool(info.get("numerical_failure", False)),
            **kwargs,
            **self._success_kwargs,
            **self._metric_kwargs,
        )


class EpisodeMetrics(gym.Wrapper):
    """Adds ``info["episode_metrics"]`` on the step that ends an episode (see module docstring).

    Args:
        env: an env whose ``step`` info has ``ticks``, ``goal``, ``ee``, ``optimal_distance`` and
            ``numerical_failure`` (every drrac_gym env); its unwrapped env is
            :class:`EpisodeRecorder`'s ``base``.
        **metric_kwargs: thresholds passed on to :func:`episode_metrics`
            (:data:`METRIC_THRESHOLDS`: ``sigma_singular``, ``fluctuation_delta``, ...), checked
            here: an unknown name raises ``TypeError``, a bad value ``ValueError``.
            ``sigma_singular`` defaults to the env's ``singular_band``.

    The accumulated trace of the episode so far is available as :attr:`trace` (concatenated).
    """

    def __init__(self, env: gym.Env, **metric_kwargs: Any) -> None:
        super().__init__(env)
        self.recorder = EpisodeRecorder(env.unwrapped, **metric_kwargs)

    @property
    def trace(self) -> dict[str, np.ndarray]:
        return self.recorder.trace

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.recorder.start()
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.recorder.add(info["ticks"])
        if terminated or truncated:
            info["episode_metrics"] = self.recorder.compute(info)
        return obs, reward, terminated, truncated, info

    def compute(self, info: dict[str, Any]) -> dict[str, Any]:
        """Metrics of the episode so far, with ``info`` as the last step's info."""
        return self.recorder.compute(info)
