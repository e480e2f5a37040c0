"""Per-episode metrics of singular behaviour: fluctuation, self-motion, convergence.

Pure NumPy (no MuJoCo, no Gymnasium): every metric is a function of the per-control-tick arrays an
env reports in ``info["ticks"]``, concatenated over an episode with :func:`concatenate_ticks`.

Input: the trace
----------------
``trace`` maps names to arrays over T control ticks; tick k holds the *measured* state the
controller used at time t_k. Ticks are uniformly spaced by ``control_period`` (Δt, s), and each
tick stands for the interval [t_k, t_k + Δt) in every sum below (rectangle rule), so an episode of
T ticks lasts T·Δt.

Required keys (the env's tick keys):
    ``time`` (T,) s; ``ee`` (T, p) task position, m; ``qpos``, ``qvel`` (T, n) rad, rad/s;
    ``sigma_min`` (T,) smallest singular value of the task Jacobian; ``degenerate_speed`` (T,)
    ``|v_minᵀ q̇|`` rad/s; ``torque`` (T, n') N·m.
Optional keys:
    ``ee_quat`` (T, 4) orientation [w, x, y, z] (pose env); ``sigma`` (T, m) all singular values
    of the task Jacobian (descending) and ``singular_speed`` (T, m) ``|v_iᵀ q̇_d|`` in the same
    order, v_i the first m right-singular vectors (used together, see
    ``degenerate_joint_travel`` and ``self_motion``); ``v_min`` (T, n_d) the last of them, whose
    width n_d is the number of driven joints. Other keys are ignored.

Driven joints: the task Jacobian J (m × n_d) and its singular vectors are over the n_d joints
the control law drives, q̇_d = those columns of ``qvel``. They are the ``driven_joints`` keyword
(column indices into ``qvel``) if given, else the first n_d columns with n_d the width of
``v_min`` (the envs drive their first n_d joints: the PUMA position env drives joints 1–3 and
holds 4–6 by a joint PD), else every column. The arm is *redundant* when n_d > m.

Non-finite entries anywhere in the keys used mark a numerical failure: the trace is cut at the
first such tick (the state after it is meaningless) and ``numerical_failure`` is True.

Definitions (thresholds are keyword arguments of :func:`episode_metrics`; defaults in brackets)
------------------------------------------------------------------------------------------------
Let d(t_k) = ‖ee_k − goal‖ (m) and d_opt = ``optimal_distance`` (goal to the reachable set, m).
The *singular band* is σ_min < ``sigma_singular`` [0.02], the region where the Lin–Wu damping
schedule of eq. (28) is at its maximum ρ_max.

``final_distance`` (m)
    ‖x_final − goal‖ with x_final = ``final_ee`` if given, else the last tick's ``ee``.
``excess_distance`` (m)
    ``final_distance`` − d_opt (signed; ≈ 0 when the arm reaches the best reachable point).
``settling_time`` (s)
    ``time`` of the first tick k from which |d(t_j) − d_opt| < ``settle_tolerance``
    [:data:`SETTLE_TOLERANCE`, 2e-3 m]
    holds for every j ≥ k up to the end of the trace; None if the last tick is not within it.
``time_to_singular`` (s)
    ``time`` of the first tick in the singular band; None if never.
``fluctuation_count`` (oscillations), ``fluctuation_amplitude`` (m)
    d(t) from the first singular tick (inclusive) to the end is fed to the hysteresis counter
    :func:`reversal_indices` with δ = ``fluctuation_delta`` [2e-4 m]: once a direction (up or
    down) is established by a move of at least δ, a *reversal* is a move of at least δ back from
    the running extremum; the extremum becomes a reversal point. The first tick is never a
    reversal point. ``fluctuation_count`` = reversals // 2 (two reversals make one oscillation);
    ``fluctuation_amplitude`` = the largest |d| swing between consecutive reversal points (0.0
    with fewer than two reversals). Both are 0 / 0.0 if the band is never entered.
``degenerate_speed_rms`` (rad/s)
    RMS of ``degenerate_speed`` over the ticks in the band; 0.0 if none.
``degenerate_joint_travel`` (rad)
    Σ_k Σ_{i: σ_i(t_k) < sigma_singular} |v_iᵀ q̇(t_k)| Δt, with ``sigma`` / ``singular_speed``.
    Without them (either key missing) it falls back to Σ_{k in band} ``degenerate_speed`` Δt,
    which is the same whenever at most one direction is in the band at a time.
``self_motion`` (rad)
    Σ_k ‖q̇_⊥(t_k)‖ Δt: the joint-space path length of the motion that moves the end-effector by
    less than the band to first order. q̇_⊥ is the orthogonal projection of q̇_d onto the
    right-singular directions v_i of J with σ_i < ``sigma_singular`` and, for a redundant arm,
    onto the null space of J (the orthogonal complement of v_1 … v_m). With s_i =
    ``singular_speed``,

        ‖q̇_⊥‖² = Σ_{i: σ_i < sigma_singular} s_i²  +  max(0, ‖q̇_d‖² − Σ_{i<m} s_i²),

    the second term only when n_d > m (it is zero in exact arithmetic otherwise; for a redundant
    arm its rounding floor is about 1e-8 ‖q̇_d‖). Joint rate s_i along a direction in the band
    moves the end-effector at σ_i s_i < ``sigma_singular`` · s_i (task units per second), and
    along the null space not at all; so on a non-redundant arm any motion while every σ_i ≥
    ``sigma_singular`` (slow convergence far from singularities, say) gives exactly 0. Without
    ``sigma`` / ``singular_speed`` it falls back to Σ_{k in band} ``degenerate_speed`` Δt (v_min
    only, no null space).
    *Against* ``degenerate_joint_travel``: the same directions in the band, but the Euclidean norm
    of the projection (independent of the choice of basis when singular values repeat) instead
    of the sum of |v_iᵀq̇| over the directions, plus the null space. On a non-redundant arm with
    at most one direction in the band at a time the two are equal; otherwise ``self_motion`` ≤
    ``degenerate_joint_travel`` + the null-space path length. Motion in the band counts whether
    or not it also reduces the error: a slow approach to a singular target along a band direction
    is self-motion, a slow approach far from singularities is not.
``final_joint_speed``, ``peak_joint_speed`` (rad/s)
    ‖q̇‖ at the last tick; max over ticks of ‖q̇‖.
``peak_torque`` (N·m)
    max over ticks and joints of |τ|.
``joint_limit_hits`` (count)
    With ``joint_range`` (n, 2) = [lower, upper] per joint: the number of entries into a limit,
    i.e. transitions from a tick strictly inside to a tick at or beyond that limit (q ≤ lower +
    1e-6 or q ≥ upper − 1e-6 rad), counted per joint and per side. Starting at a limit is not an
    entry; staying at it adds nothing. 0 if ``joint_range`` is None.
``numerical_failure`` (bool)
    The ``numerical_failure`` keyword, or a non-finite value found in the trace.
``final_orientation_error`` (rad)
    Always present; the rotation angle in [0, π] between the final orientation (``final_ee_quat``
    if given, else the last ``ee_quat``) and ``goal_quat``; None when ``goal_quat`` is not given.
``success`` (bool), ``success_time`` (s)
    Settled success (the v1 envs' ``info["is_success"]``). Tick k is *at rest near* the optimal
    point o (``optimal_point``, default ``goal``: the goal if reachable, else its nearest reachable
    point) when ‖ee_k − o‖ < ``success_tolerance`` [:data:`SUCCESS_TOLERANCE`, 5e-3 m], the joint
    speed ‖q̇_k‖ (all joints) < ``settle_speed`` [:data:`SETTLE_SPEED`, 0.1 rad/s] and, with
    ``goal_quat`` and ``ee_quat``, the angle between ``ee_quat`` at tick k and ``goal_quat`` < ``orientation_tolerance``
    [:data:`ORIENTATION_TOLERANCE`, 0.05 rad]. The arm is *settled* at tick k when the W =
    ⌈``settle_time`` / Δt⌉ ticks k − W + 1 … k [``settle_time`` :data:`SETTLE_TIME`, 0.1 s]
    are all at rest near o (:func:`settled_ticks`). ``success``: settled at the last tick and no
    numerical failure; ``success_time``: ``time`` of the first settled tick, None (NaN in the
    tables) if never. A fluctuating arm is never settled: it moves.
``cost`` (rad)
    The episode's sum of the v1 envs' ``info["cost"]``, each step's degenerate joint travel: the
    same sum as ``degenerate_joint_travel``, taken per step (the constrained-RL cost signal of
    Safety-Gymnasium's convention).

Degenerate traces
-----------------
* Empty trace (T = 0, or the empty mapping ``{}`` that ``concatenate_ticks([])`` returns): sums
  are 0.0, counts 0; values of a state (``final_distance``/``excess_distance`` unless
  ``final_ee`` is given, ``final_orientation_error`` unless ``final_ee_quat`` is, ``settling_time``,
  ``time_to_singular``, ``final_joint_speed``, ``peak_joint_speed``, ``peak_torque``) are None.
* One tick: everything is computed from it (``self_motion`` and ``degenerate_joint_travel``
  are one tick's Δt · speed); there are no reversals.
* Constant signals: no reversals, zero speeds and sums; never NaN.

Bad input raises ``ValueError`` naming the key or parameter: missing key, wrong shape,
inconsistent lengths, decreasing time, non-positive ``control_period`` or ``fluctuation_delta``,
negative or non-finite thresholds, bad ``goal``/``goal_quat``/``final_ee``/``joint_range``,
``driven_joints`` that are not distinct column indices of ``qvel``, fewer than m or not as many
as ``v_min`` is wide. A ``trace`` that is not a mapping raises ``TypeError``. All returned values
are plain Python ``float``/``int``/``bool``/``None`` (JSON-serialisable).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from drrac_gym.control.damping import SINGULAR_BAND
from drrac_gym.control.rotations import quaternion_angle

__all__ = [
    "METRIC_NAMES",
    "REQUIRED_KEYS",
    "concatenate_ticks",
    "count_reversals",
    "episode_metrics",
    "joint_speed",
    "quaternion_angle",
    "rest_near",
    "reversal_indices",
    "settle_window",
    "settled_ticks",
]

REQUIRED_KEYS: tuple[str, ...] = (
    "time",
    "ee",
    "qpos",
    "qvel",
    "sigma_min",
    "degenerate_speed",
    "torque",
)

METRIC_NAMES: tuple[str, ...] = (
    "final_distance",
    "excess_distance",
    "settling_time",
    "time_to_singular",
    "fluctuation_count",
    "fluctuation_amplitude",
    "degenerate_speed_rms",
    "degenerate_joint_travel",
    "self_motion",
    "final_joint_speed",
    "peak_joint_speed",
    "peak_torque",
    "joint_limit_hits",
    "numerical_failure",
    "final_orientation_error",
    "success",
    "success_time",
    "cost",
)

#: m: the band on |d − d_opt| of ``settling_time``; also the envs' ``info["is_success"]`` tolerance.
SETTLE_TOLERANCE = 2e-3
#: m: ``success``'s (and the v1 envs' ``success_tolerance``) band about the optimal point.
SUCCESS_TOLERANCE = 5e-3
#: rad/s: ``success``'s bound on the joint speed ‖q̇‖ (the v1 envs' ``settle_speed``).
SETTLE_SPEED = 0.1
#: s: how long ``success``'s condition must hold (the v1 envs' ``settle_time``).
SETTLE_TIME = 0.1
#: rad: ``success``'s bound on the orientation error with a goal orientation (pose envs).
ORIENTATION_TOLERANCE = 0.05
JOINT_LIMIT_TOLERANCE = 1e-6  # rad: "at the limit" band used by joint_limit_hits


# ----------------------------------------------------------------------------- helpers


def concatenate_ticks(ticks: Sequence[Mapping[str, Any]]) -> dict[str, np.ndarray]:
    """Concatenate per-step tick dicts (``info["ticks"]``) along the tick axis.

    Every step must have the same keys (``ValueError`` names the key and the step index
    otherwise). An empty sequence gives ``{}``, which :func:`episode_metrics` treats as an empty
    trace. If the steps carry a boolean ``valid`` array (the envs' padding after a numerical
    failure), only the valid ticks are kept and ``valid`` itself is dropped.
    """
    if isinstance(ticks, Mapping):
        raise TypeError("ticks: expected a sequence of per-step tick dicts, got a single mapping")
    steps = list(ticks)
    if not steps:
        return {}
    for i, step in enumerate(steps):
        if not isinstance(step, Mapping):
            raise TypeError(f"ticks[{i}]: expected a mapping, got {type(step).__name__}")
    keys = list(steps[0].keys())
    for i, step in enumerate(steps[1:], start=1):
        if set(step.keys()) != set(keys):
            diff = sorted(set(keys).symmetric_difference(step.keys()))
            raise ValueError(f"ticks[{i}]: keys differ from ticks[0] (key {diff[0]!r})")
    out: dict[str, np.ndarray] = {}
    for key in keys:
        parts = [step[key] for step in steps]
        try:
            if not all(isinstance(p, np.ndarray) and p.ndim for p in parts):
                parts = [np.atleast_1d(np.asarray(p)) for p in parts]
            out[key] = np.concatenate(parts, axis=0)
        except ValueError as exc:
            raise ValueError(f"ticks: key {key!r} cannot be concatenated: {exc}") from None
    valid = out.pop("valid", None)
    if valid is not None:
        if valid.dtype != bool or valid.ndim != 1:
            raise ValueError("ticks: key 'valid' must be a 1-D boolean array per step")
        if not valid.all():
            out = {key: value[valid] for key, value in out.items()}
    return out


def reversal_indices(signal: np.ndarray, delta: float) -> np.ndarray:
    """Indices of the reversal points of ``signal`` under hysteresis ``delta`` (> 0).

    A direction (up/down) is first established when the signal has moved at least ``delta``
    from its running minimum (up) or maximum (down) since the start. From then on, the running
    extremum in the current direction is tracked; when the signal moves back from it by at least
    ``delta`` the direction flips and that extremum (its first sample, on a plateau) is a
    reversal point. Moves smaller than ``delta`` are ignored, so noise with peak-to-peak below
    ``delta`` gives none. The first sample is never a reversal point.
    """
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"signal: expected a 1-D array, got shape {x.shape}")
    delta = _check_scalar("delta", delta, positive=True)
    if not np.all(np.isfinite(x)):
        raise ValueError("signal: contains non-finite values")
    if x.size < 2:
        return np.zeros(0, dtype=int)
    # Skip the samples before a direction is established (vectorised): the first index where
    # the range of the prefix reaches delta.
    run_max = np.maximum.accumulate(x)
    run_min = np.minimum.accumulate(x)
    hit = np.flatnonzero(run_max - run_min >= delta)
    if hit.size == 0:
        return np.zeros(0, dtype=int)
    k0 = int(hit[0])
    # At k0 the sample is either the new maximum (direction up) or the new minimum (down).
    direction = 1 if x[k0] >= run_max[k0] else -1
    cand_i, cand = k0, float(x[k0])
    out: list[int] = []
    values = x.tolist()
    for i in range(k0 + 1, len(values)):
        v = values[i]
        if direction > 0:
            if v > cand:
                cand_i, cand = i, v
            elif cand - v >= delta:
                out.append(cand_i)
                direction, cand_i, cand = -1, i, v
        else:
            if v < cand:
                cand_i, cand = i, v
            elif v - cand >= delta:
                out.append(cand_i)
                direction, cand_i, cand = 1, i, v
    return np.asarray(out, dtype=int)


def count_reversals(signal: np.ndarray, delta: float) -> tuple[int, float]:
    """Hysteresis reversal count of ``signal`` and the largest swing between reversal points.

    Returns ``(reversals, max_swing)``: the number of reversal points of
    :func:`reversal_indices`, and the largest |difference| of the signal between consecutive
    reversal points (0.0 with fewer than two). One oscillation is two reversals.
    """
    x = np.asarray(signal, dtype=float)
    idx = reversal_indices(x, delta)
    if idx.size < 2:
        return int(idx.size), 0.0
    return int(idx.size), float(np.max(np.abs(np.diff(x[idx]))))


def joint_speed(qvel: np.ndarray) -> np.ndarray:
    """‖q̇‖ (rad/s) over the last axis of ``qvel`` (..., n)."""
    return np.sqrt(np.sum(qvel * qvel, axis=-1))


def settle_window(settle_time: float, control_period: float) -> int:
    """W = ⌈``settle_time`` / Δt⌉ (at least 1): the ticks ``success``'s condition must hold."""
    return max(1, math.ceil(settle_time / control_period - 1e-9))


def rest_near(ee: np.ndarray, speed: np.ndarray, point: np.ndarray, tolerance: float,
              settle_speed: float, angle: np.ndarray | None = None,
              orientation_tolerance: float = ORIENTATION_TOLERANCE) -> np.ndarray:
    """Per tick, at rest near ``point``: ‖ee − point‖ < ``tolerance`` (m), ``speed`` (joint speed,
    rad/s) < ``settle_speed`` and, with ``angle`` (orientation error, rad), angle <
    ``orientation_tolerance``. Shapes: ``ee`` (..., T, p), ``point`` (..., p), ``speed`` and
    ``angle`` (..., T); returns (..., T) bool."""
    offset = ee - point[..., None, :]
    ok = (np.sqrt(np.sum(offset * offset, axis=-1)) < tolerance) & (speed < settle_speed)
    if angle is not None:
        ok &= angle < orientation_tolerance
    return ok


def settled_ticks(ok: np.ndarray, window: int) -> np.ndarray:
    """Per tick k of ``ok`` (T,) bool (:func:`rest_near`): ticks k − window + 1 … k all ok."""
    bad = np.concatenate([[0], np.cumsum(~ok)])
    k = np.arange(ok.size)
    start = k - window + 1
    return (start >= 0) & (bad[k + 1] == bad[np.maximum(start, 0)])


def _check_scalar(name: str, value: Any, *, positive: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    if positive and v <= 0.0:
        raise ValueError(f"{name}: must be > 0, got {value!r}")
    if not positive and v < 0.0:
        raise ValueError(f"{name}: must be >= 0, got {value!r}")
    return v


def _as_array(
    trace: Mapping[str, Any], key: str, ndim: int, width: int | None = None, hint: str = ""
) -> np.ndarray:
    try:
        a = np.asarray(trace[key], dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"trace[{key!r}]: cannot be converted to a float array") from None
    if a.ndim == 1 and ndim == 2 and a.size == 0:
        a = a.reshape(0, width if width is not None else 0)
    if a.ndim != ndim:
        raise ValueError(f"trace[{key!r}]: expected {ndim}-D array, got shape {a.shape}")
    if width is not None and ndim == 2 and a.shape[1] != width:
        raise ValueError(f"trace[{key!r}]: expected {width} columns{hint}, got shape {a.shape}")
    return a


def _vector(name: str, value: Any, size: int) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: cannot be converted to a float array") from None
    if a.shape != (size,):
        raise ValueError(f"{name}: expected shape ({size},), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains non-finite values")
    return a


def _unit_quat(name: str, value: Any) -> np.ndarray:
    q = _vector(name, value, 4)
    n = float(np.linalg.norm(q))
    if n < 1e-9:
        raise ValueError(f"{name}: zero quaternion")
    return q / n


def _driven_columns(
    driven_joints: Sequence[int] | None, n: int, arrays: Mapping[str, np.ndarray], empty: bool
) -> np.ndarray:
    """Column indices of ``qvel`` the singular vectors are over (see the module docstring)."""
    width = arrays["v_min"].shape[1] if "v_min" in arrays else None
    m = arrays["sigma"].shape[1] if "sigma" in arrays else 0
    if width is not None and not m <= width <= n:
        raise ValueError(f"trace['v_min']: expected between {m} (as sigma) and {n} (as qvel) "
                         f"columns, got {width}")
    if driven_joints is None:
        return np.arange(n if width is None else width)
    try:
        idx = np.asarray(driven_joints)
        ok = idx.ndim == 1 and idx.size > 0 and np.issubdtype(idx.dtype, np.integer)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"driven_joints: expected a sequence of joint indices, got {driven_joints!r}")
    idx = idx.astype(np.intp)
    if np.unique(idx).size != idx.size or (not empty and (idx.min() < 0 or idx.max() >= n)):
        raise ValueError(f"driven_joints: expected distinct indices in [0, {n}), got {idx.tolist()}")
    if width is not None and idx.size != width:
        raise ValueError(f"driven_joints: {idx.size} joints, but trace['v_min'] has {width} columns")
    if idx.size < m:
        raise ValueError(f"driven_joints: {idx.size} joints, fewer than the {m} task dimensions")
    return idx


def _self_motion_speed(in_band: np.ndarray, speed: np.ndarray, qvel_driven: np.ndarray
                       ) -> np.ndarray:
    """‖q̇_⊥‖ per tick (rad/s): the band directions' rates ``speed[in_band]`` (T, m) and, when
    ``qvel_driven`` (T, n_d) has n_d > m, the null-space rate √(‖q̇_d‖² − Σ_i s_i²)."""
    sq = speed * speed
    total = np.sum(np.where(in_band, sq, 0.0), axis=1)
    if qvel_driven.shape[1] > speed.shape[1]:
        null = np.einsum("ij,ij->i", qvel_driven, qvel_driven) - np.sum(sq, axis=1)
        total += np.maximum(null, 0.0)
    return np.sqrt(total)


def _limit_entries(at: np.ndarray) -> int:
    """Number of False -> True transitions along axis 0 of a (T, n) boolean array."""
    if at.shape[0] < 2:
        return 0
    return int(np.count_nonzero(at[1:] & ~at[:-1]))


def _goal_vector(goal: Any) -> np.ndarray:
    try:
        goal_arr = np.asarray(goal, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("goal: cannot be converted to a float array") from None
    if goal_arr.ndim != 1 or goal_arr.size == 0:
        raise ValueError(f"goal: expected shape (p,), got {goal_arr.shape}")
    return _vector("goal", goal_arr, goal_arr.size)


def _read_trace(trace: Mapping[str, Any], p: int, needs_quat: bool) -> dict[str, np.ndarray]:
    """The trace's arrays as float arrays, shapes and lengths checked (module docstring);
    ``needs_quat``: ``ee_quat`` is required (a goal orientation without ``final_ee_quat``)."""
    for key in REQUIRED_KEYS:
        if key not in trace:
            raise ValueError(f"trace: missing required key {key!r}")
    arrays = {
        "time": _as_array(trace, "time", 1),
        "ee": _as_array(trace, "ee", 2, p, " (the size of goal)"),
        "qvel": _as_array(trace, "qvel", 2),
        "sigma_min": _as_array(trace, "sigma_min", 1),
        "degenerate_speed": _as_array(trace, "degenerate_speed", 1),
        "torque": _as_array(trace, "torque", 2),
    }
    arrays["qpos"] = _as_array(trace, "qpos", 2, arrays["qvel"].shape[1], " (as qvel)")
    if "ee_quat" in trace:
        arrays["ee_quat"] = _as_array(trace, "ee_quat", 2, 4)
    if "sigma" in trace:
        arrays["sigma"] = _as_array(trace, "sigma", 2)
    if "singular_speed" in trace:
        m = arrays["sigma"].shape[1] if "sigma" in arrays else None
        arrays["singular_speed"] = _as_array(trace, "singular_speed", 2, m, " (as sigma)")
    if "v_min" in trace:
        arrays["v_min"] = _as_array(trace, "v_min", 2)
    T = arrays["time"].shape[0]
    for key, a in arrays.items():
        if a.shape[0] != T:
            raise ValueError(f"trace[{key!r}]: has {a.shape[0]} ticks, but trace['time'] has {T}")
    if needs_quat and "ee_quat" not in arrays:
        raise ValueError("trace: missing key 'ee_quat' (needed with goal_quat)")
    return arrays


def _cut_at_failure(arrays: dict[str, np.ndarray]) -> tuple[dict[str, np.ndarray], bool]:
    """Failure: the trace up to its first tick with a non-finite entry, and whether there was one.
    Then checks what needs finite values (no zero ``ee_quat``, non-decreasing ``time``)."""
    bad = np.zeros(arrays["time"].shape[0], dtype=bool)
    for a in arrays.values():
        finite = np.isfinite(a)
        bad |= ~(finite if a.ndim == 1 else finite.all(axis=1))
    failed = bool(bad.any())
    if failed:
        T = int(np.argmax(bad))
        arrays = {k: a[:T] for k, a in arrays.items()}
    if "ee_quat" in arrays and np.any(np.linalg.norm(arrays["ee_quat"], axis=1) < 1e-9):
        raise ValueError("trace['ee_quat']: contains a zero quaternion")
    if arrays["time"].shape[0] > 1 and np.any(np.diff(arrays["time"]) < 0.0):
        raise ValueError("trace['time']: must be non-decreasing")
    return arrays, failed


def _joint_range(joint_range: Any, n: int, empty: bool) -> np.ndarray | None:
    if joint_range is None:
        return None
    try:
        jr = np.asarray(joint_range, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("joint_range: cannot be converted to a float array") from None
    if jr.ndim != 2 or jr.shape[1] != 2 or (not empty and jr.shape[0] != n):
        raise ValueError(f"joint_range: expected shape ({n}, 2), got {jr.shape}")
    if np.any(np.isnan(jr)) or np.any(jr[:, 0] > jr[:, 1]):
        raise ValueError("joint_range: needs lower <= upper and no NaN")
    return jr


def _final_state_metrics(x_final: np.ndarray | None, goal: np.ndarray, d_opt: float,
                         q_final: np.ndarray | None, goal_quat: np.ndarray | None
                         ) -> dict[str, float | None]:
    """``final_distance``, ``excess_distance`` (m) and ``final_orientation_error`` (rad) of the
    final position (p,) and orientation [w, x, y, z] (None: no tick and no override)."""
    out: dict[str, float | None] = {}
    if x_final is not None:
        final_distance = float(np.linalg.norm(x_final - goal))
        out.update(final_distance=final_distance, excess_distance=final_distance - d_opt)
    if goal_quat is not None and q_final is not None:
        out["final_orientation_error"] = float(quaternion_angle(q_final, goal_quat))
    return out


def _settling_metrics(time: np.ndarray, dist: np.ndarray, d_opt: float, tol: float
                      ) -> dict[str, float]:
    """``settling_time`` (s): the first tick from which |d − d_opt| < ``tol`` to the end."""
    outside = np.flatnonzero(np.abs(dist - d_opt) >= tol)
    if outside.size == 0:
        return {"settling_time": float(time[0])}
    if outside[-1] < time.shape[0] - 1:
        return {"settling_time": float(time[outside[-1] + 1])}
    return {}


def _fluctuation_metrics(time: np.ndarray, dist: np.ndarray, band: np.ndarray, delta: float
                         ) -> dict[str, float | int]:
    """Singular contact and fluctuation: ``time_to_singular`` (s), ``fluctuation_count`` and
    ``fluctuation_amplitude`` (m) of d(t) from the first tick in the band (T,) on."""
    if not band.any():
        return {}
    k_sing = int(np.argmax(band))
    reversals, swing = count_reversals(dist[k_sing:], delta)
    return {"time_to_singular": float(time[k_sing]), "fluctuation_count": reversals // 2,
            "fluctuation_amplitude": swing}


def _degenerate_metrics(arrays: Mapping[str, np.ndarray], band: np.ndarray, sigma_s: float,
                        driven: np.ndarray, dt: float) -> dict[str, float]:
    """Degenerate speed and self-motion: ``degenerate_speed_rms`` (rad/s) over the band (T,),
    ``degenerate_joint_travel`` and ``self_motion`` (rad), from ``sigma`` / ``singular_speed``
    when the trace has both, else from ``degenerate_speed`` in the band."""
    out: dict[str, float] = {}
    if band.any():
        ds = arrays["degenerate_speed"][band]
        out["degenerate_speed_rms"] = float(np.sqrt(np.mean(ds * ds)))
    if "sigma" in arrays and "singular_speed" in arrays:
        sing = arrays["sigma"] < sigma_s
        speed = np.abs(arrays["singular_speed"])
        out["degenerate_joint_travel"] = float(np.sum(speed[sing]) * dt)
        out["self_motion"] = float(
            np.sum(_self_motion_speed(sing, speed, arrays["qvel"][:, driven])) * dt)
    else:
        fallback = float(np.sum(np.abs(arrays["degenerate_speed"][band])) * dt)
        out["degenerate_joint_travel"] = out["self_motion"] = fallback
    return out


def _joint_metrics(arrays: Mapping[str, np.ndarray], joint_range: np.ndarray | None
                   ) -> dict[str, float | int]:
    """Joint speed, torque and limits: ``final_joint_speed``, ``peak_joint_speed`` (rad/s),
    ``peak_torque`` (N·m), ``joint_limit_hits`` (entries into ``joint_range`` (n, 2), rad)."""
    joint_speed = np.linalg.norm(arrays["qvel"], axis=1)
    torque = arrays["torque"]
    out: dict[str, float | int] = {
        "final_joint_speed": float(joint_speed[-1]),
        "peak_joint_speed": float(np.max(joint_speed)),
        "peak_torque": float(np.max(np.abs(torque))) if torque.size else 0.0,
    }
    if joint_range is not None:
        q = arrays["qpos"]
        at_lower = q <= joint_range[:, 0] + JOINT_LIMIT_TOLERANCE
        at_upper = q >= joint_range[:, 1] - JOINT_LIMIT_TOLERANCE
        out["joint_limit_hits"] = _limit_entries(at_lower) + _limit_entries(at_upper)
    return out


def _success_metrics(arrays: Mapping[str, np.ndarray], point: np.ndarray,
                     goal_quat: np.ndarray | None, tolerances: tuple[float, float, float],
                     window: int, failed: bool) -> dict[str, float | bool]:
    """``success`` and ``success_time`` (s) of the trace: settled (:func:`settled_ticks`) at
    the last tick, and the first settled tick; ``tolerances`` = (m, rad/s, rad)."""
    tolerance, speed, orientation = tolerances
    angle = (None if goal_quat is None or "ee_quat" not in arrays
             else quaternion_angle(arrays["ee_quat"], goal_quat))
    ok = rest_near(arrays["ee"], joint_speed(arrays["qvel"]), point, tolerance, speed, angle,
                   orientation)
    settled = settled_ticks(ok, window)
    out: dict[str, float | bool] = {"success": bool(settled[-1]) and not failed}
    if settled.any():
        out["success_time"] = float(arrays["time"][int(np.argmax(settled))])
    return out


#: The value of each sum and count when nothing adds to it (an empty trace, no band, no limits).
_ZERO: dict[str, float | int] = {
    "fluctuation_count": 0, "fluctuation_amplitude": 0.0, "degenerate_speed_rms": 0.0,
    "degenerate_joint_travel": 0.0, "self_motion": 0.0, "joint_limit_hits": 0, "success": False,
    "cost": 0.0,
}


# ----------------------------------------------------------------------------- main entry


def episode_metrics(
    trace: Mapping[str, Any],
    goal: Any,
    optimal_distance: float,
    *,
    control_period: float,
    sigma_singular: float = SINGULAR_BAND,
    fluctuation_delta: float = 2e-4,
    settle_tolerance: float = SETTLE_TOLERANCE,
    joint_range: Any = None,
    goal_quat: Any = None,
    final_ee: Any = None,
    final_ee_quat: Any = None,
    numerical_failure: bool = False,
    driven_joints: Sequence[int] | None = None,
    optimal_point: Any = None,
    success_tolerance: float = SUCCESS_TOLERANCE,
    settle_speed: float = SETTLE_SPEED,
    settle_time: float = SETTLE_TIME,
    orientation_tolerance: float = ORIENTATION_TOLERANCE,
    cost: float | None = None,
) -> dict[str, float | int | bool | None]:
    """Metrics of one episode from its concatenated tick trace (definitions: module docstring).

    Args:
        trace: mapping of per-tick arrays (see the module docstring for keys and shapes).
        goal: task-space goal position (p,), m.
        optimal_distance: distance from the goal to the reachable set, m (>= 0).
        control_period: Δt between ticks, s (> 0).
        sigma_singular: singular band threshold on σ_min (and on each σ_i).
        fluctuation_delta: hysteresis δ for reversals of ‖x − goal‖, m (> 0).
        settle_tolerance: band on |d − d_opt| for ``settling_time``, m.
        joint_range: (n, 2) [lower, upper] joint limits, rad, or None.
        goal_quat: goal orientation [w, x, y, z] (pose env), or None.
        final_ee: true final task position (p,) overriding the last tick's, or None.
        final_ee_quat: true final orientation overriding the last tick's, or None.
        numerical_failure: the episode ended by numerical instability.
        driven_joints: column indices into ``qvel`` of the joints the law drives (the columns
            the singular vectors are over), or None: the first ``v_min``-width columns, or all.
        optimal_point: the nearest reachable point to the goal (p,), m, or None: the goal.
        success_tolerance, settle_speed, settle_time, orientation_tolerance: ``success``'s
            thresholds (m, rad/s, s, rad).
        cost: the episode's sum of ``info["cost"]``, or None: ``degenerate_joint_travel``
            (the same sum over the ticks).

    Returns:
        dict with the keys of :data:`METRIC_NAMES`, plain Python values.
    """
    if not isinstance(trace, Mapping):
        raise TypeError(f"trace: expected a mapping of arrays, got {type(trace).__name__}")
    dt = _check_scalar("control_period", control_period, positive=True)
    sigma_s = _check_scalar("sigma_singular", sigma_singular)
    delta = _check_scalar("fluctuation_delta", fluctuation_delta, positive=True)
    tol = _check_scalar("settle_tolerance", settle_tolerance)
    d_opt = _check_scalar("optimal_distance", optimal_distance)
    tolerances = tuple(_check_scalar(name, value, positive=True) for name, value in (
        ("success_tolerance", success_tolerance), ("settle_speed", settle_speed),
        ("orientation_tolerance", orientation_tolerance)))
    window = settle_window(_check_scalar("settle_time", settle_time), dt)
    goal_arr = _goal_vector(goal)
    point = goal_arr if optimal_point is None else _vector("optimal_point", optimal_point,
                                                           goal_arr.size)
    gq = None if goal_quat is None else _unit_quat("goal_quat", goal_quat)
    fe = None if final_ee is None else _vector("final_ee", final_ee, goal_arr.size)
    fq = None if final_ee_quat is None else _unit_quat("final_ee_quat", final_ee_quat)

    empty = len(trace) == 0
    failed = bool(numerical_failure)
    arrays: dict[str, np.ndarray] = {}
    if not empty:
        needs_quat = gq is not None and fq is None
        arrays, cut = _cut_at_failure(_read_trace(trace, goal_arr.size, needs_quat))
        failed = failed or cut
    n = arrays["qvel"].shape[1] if arrays else 0
    driven = _driven_columns(driven_joints, n, arrays, empty)
    jr = _joint_range(joint_range, n, empty)
    T = arrays["time"].shape[0] if arrays else 0

    out: dict[str, float | int | bool | None] = {**dict.fromkeys(METRIC_NAMES), **_ZERO}
    x_final = fe if fe is not None else (arrays["ee"][-1] if T else None)
    q_final = fq if fq is not None else (arrays["ee_quat"][-1] if T and gq is not None else None)
    out.update(_final_state_metrics(x_final, goal_arr, d_opt, q_final, gq))
    out["numerical_failure"] = failed
    if T == 0:
        return out if cost is None else {**out, "cost": _check_scalar("cost", cost)}
    time = arrays["time"]
    dist = np.linalg.norm(arrays["ee"] - goal_arr, axis=1)
    band = arrays["sigma_min"] < sigma_s
    out.update(_settling_metrics(time, dist, d_opt, tol))
    out.update(_fluctuation_metrics(time, dist, band, delta))
    out.update(_degenerate_metrics(arrays, band, sigma_s, driven, dt))
    out.update(_joint_metrics(arrays, jr))
    out.update(_success_metrics(arrays, point, gq, tolerances, window, failed))
    out["cost"] = out["degenerate_joint_travel"] if cost is None else _check_scalar("cost", cost)
    return out
