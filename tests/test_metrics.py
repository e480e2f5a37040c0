"""Metrics on synthetic signals whose answers can be counted by hand."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from drrac_gym.metrics import (
    METRIC_NAMES,
    concatenate_ticks,
    count_reversals,
    episode_metrics,
    quaternion_angle,
    reversal_indices,
)

DT = 0.005
GOAL = np.array([0.0, 1.2])


def make_trace(
    T: int = 200,
    *,
    dist=None,
    sigma_min=None,
    qvel=None,
    qpos=None,
    degenerate_speed=None,
    torque=None,
    ee=None,
) -> dict[str, np.ndarray]:
    """A two-joint, planar trace: by default at rest, 0.2 m below the goal, far from singular."""
    if ee is None:
        d = np.full(T, 0.2) if dist is None else np.asarray(dist, dtype=float)
        ee = GOAL - np.outer(d, [0.0, 1.0])
    return {
        "time": np.arange(T) * DT,
        "ee": np.asarray(ee, dtype=float),
        "qpos": np.zeros((T, 2)) if qpos is None else np.asarray(qpos, dtype=float),
        "qvel": np.zeros((T, 2)) if qvel is None else np.asarray(qvel, dtype=float),
        "sigma_min": np.full(T, 0.5) if sigma_min is None else np.asarray(sigma_min, float),
        "degenerate_speed": (
            np.zeros(T) if degenerate_speed is None else np.asarray(degenerate_speed, float)
        ),
        "torque": np.zeros((T, 2)) if torque is None else np.asarray(torque, dtype=float),
    }


def metrics(trace, optimal=0.0, **kw):
    return episode_metrics(trace, GOAL, optimal, control_period=DT, **kw)


def decaying_halfwaves(a0: float, ratio: float, waves: int, samples: int = 50) -> np.ndarray:
    """Cosine half-waves between exact extrema +a0, -a1, +a2, ... with a_k = a0 * ratio**k."""
    amps = a0 * ratio ** np.arange(waves + 1)
    ext = amps * (-1.0) ** np.arange(waves + 1)
    s = np.linspace(0.0, 1.0, samples, endpoint=False)
    w = 0.5 * (1.0 - np.cos(np.pi * s))  # 0 -> 1, monotone
    parts = [ext[k] + (ext[k + 1] - ext[k]) * w for k in range(waves)]
    return np.concatenate(parts + [ext[-1:]])


# ----------------------------------------------------------------------------- hysteresis


# Extrema 1, -1/2, 1/4, -1/8, ...: the swing after extremum k is 1.5 * 0.5**k, so extremum
# k >= 1 is a reversal point iff 1.5 * 0.5**k >= delta. The start is never a reversal point.
@pytest.mark.parametrize(
    ("delta", "reversals", "swing"),
    [
        (0.5, 1, 0.0),  # k = 1 only (0.75); one reversal, no swing between two
        (0.3, 2, 0.75),  # k = 1, 2 (0.75, 0.375)
        (0.1, 3, 0.75),  # k = 1..3 (.., 0.1875)
        (0.05, 4, 0.75),  # k = 1..4 (.., 0.09375)
    ],
)
def test_decaying_sinusoid_reversals(delta, reversals, swing):
    x = decaying_halfwaves(1.0, 0.5, waves=10)
    assert count_reversals(x, delta) == (reversals, pytest.approx(swing))
    assert count_reversals(x, delta)[1] == pytest.approx(swing)


def test_sampled_damped_cosine():
    # e^{-t} cos(2 pi t): extrema at t = k/2 - 0.0251 (tan 2 pi t = -1/(2 pi)) of size
    # 1.0127 e^{-k/2}; the swing after extremum k is 1.627 e^{-k/2}: 0.134 for k = 5, 0.081 for
    # k = 6. With delta 0.1: reversals at k = 1..5; the largest swing is the first one.
    t = np.arange(0.0, 5.0, 1e-3)
    reversals, swing = count_reversals(np.exp(-t) * np.cos(2 * np.pi * t), 0.1)
    assert (reversals, reversals // 2) == (5, 2)
    assert swing == pytest.approx(1.627 * math.exp(-0.5), rel=1e-3)


def test_piecewise_extrema_by_hand():
    # extrema 1, 0, 0.8, 0.1, 0.5, 0.3, 0.35 with delta 0.1: reversals at 0, 0.8, 0.1, 0.5;
    # the last move 0.3 -> 0.35 is below delta. Swings 0.8, 0.7, 0.4.
    ext = [1.0, 0.0, 0.8, 0.1, 0.5, 0.3, 0.35]
    x = np.concatenate([np.linspace(a, b, 20, endpoint=False) for a, b in itertools.pairwise(ext)])
    x = np.append(x, ext[-1])
    idx = reversal_indices(x, 0.1)
    assert x[idx] == pytest.approx([0.0, 0.8, 0.1, 0.5])
    reversals, swing = count_reversals(x, 0.1)
    assert (reversals, reversals // 2) == (4, 2)
    assert swing == pytest.approx(0.8)


def test_monotone_and_small_noise_count_nothing():
    t = np.linspace(0.0, 2.0, 400)
    assert count_reversals(np.exp(-3.0 * t), 1e-4) == (0, 0.0)
    rng = np.random.default_rng(0)
    noise = 0.5 + rng.uniform(-0.49e-3, 0.49e-3, size=1000)  # peak-to-peak < 1e-3
    assert count_reversals(noise, 1e-3) == (0, 0.0)
    assert count_reversals(np.full(10, 3.0), 1e-3) == (0, 0.0)
    assert count_reversals(np.zeros(0), 1e-3) == (0, 0.0)
    assert count_reversals(np.ones(1), 1e-3) == (0, 0.0)


def test_noise_on_a_monotone_approach_counts_nothing():
    rng = np.random.default_rng(1)
    x = np.linspace(1.0, 0.0, 2000) + rng.uniform(-0.4e-3, 0.4e-3, size=2000)
    assert count_reversals(x, 1e-3)[0] == 0


@pytest.mark.parametrize("delta", [0.0, -1.0, math.nan])
def test_count_reversals_bad_delta(delta):
    with pytest.raises(ValueError, match="delta"):
        count_reversals(np.arange(5.0), delta)


def test_count_reversals_bad_signal():
    with pytest.raises(ValueError, match="signal"):
        count_reversals(np.zeros((3, 2)), 0.1)
    with pytest.raises(ValueError, match="signal"):
        count_reversals(np.array([0.0, np.nan]), 0.1)


# ----------------------------------------------------------------------------- episode metrics


def test_keys_types_and_json():
    m = metrics(make_trace())
    assert tuple(m) == METRIC_NAMES
    json.dumps(m)
    for v in m.values():
        assert v is None or type(v) in (float, int, bool)
    assert type(m["fluctuation_count"]) is int
    assert type(m["joint_limit_hits"]) is int
    assert m["numerical_failure"] is False


def test_fluctuation_counted_only_after_singular_contact():
    T = 1000
    osc = decaying_halfwaves(0.01, 0.5, waves=10, samples=40)  # 401 samples
    # approach (monotone), then the oscillation starting at a local maximum of d
    approach = np.linspace(0.3, 0.01 + 0.01, T - osc.size, endpoint=False)
    dist = np.concatenate([approach, 0.01 + osc])
    sigma_min = np.full(T, 0.5)
    sigma_min[T - osc.size :] = 0.001
    trace = make_trace(T, dist=dist, sigma_min=sigma_min)
    # delta 1e-3: swings 1.5e-2 * 0.5**k >= 1e-3 for k = 1..3 -> 3 reversals -> 1 oscillation
    m = metrics(trace, optimal=0.01, fluctuation_delta=1e-3)
    assert m["time_to_singular"] == pytest.approx((T - osc.size) * DT)
    assert m["fluctuation_count"] == 1
    assert m["fluctuation_amplitude"] == pytest.approx(0.0075)
    # never singular: nothing counted even though d oscillates
    m = metrics(make_trace(T, dist=dist), optimal=0.01, fluctuation_delta=1e-3)
    assert m["time_to_singular"] is None
    assert (m["fluctuation_count"], m["fluctuation_amplitude"]) == (0, 0.0)


def test_monotone_approach_has_no_fluctuation():
    T = 400
    dist = 0.3 * np.exp(-5.0 * np.arange(T) * DT)
    m = metrics(make_trace(T, dist=dist, sigma_min=np.full(T, 0.001)))
    assert m["time_to_singular"] == 0.0
    assert (m["fluctuation_count"], m["fluctuation_amplitude"]) == (0, 0.0)


@pytest.mark.parametrize(("d0", "lam", "tol"), [(0.3, 5.0, 2e-3), (0.1, 2.0, 1e-4)])
def test_settling_time_of_exponential(d0, lam, tol):
    T = 2000
    dist = d0 * np.exp(-lam * np.arange(T) * DT)
    m = metrics(make_trace(T, dist=dist), settle_tolerance=tol)
    assert abs(m["settling_time"] - math.log(d0 / tol) / lam) <= DT
    assert m["final_distance"] == pytest.approx(dist[-1])
    assert m["excess_distance"] == pytest.approx(dist[-1])


def test_settling_relative_to_optimal_and_never():
    T = 100
    # settles at the optimal distance 0.05 from an unreachable goal, from tick 60 on
    dist = np.where(np.arange(T) < 60, 0.2, 0.0505)
    m = metrics(make_trace(T, dist=dist), optimal=0.05)
    assert m["settling_time"] == pytest.approx(60 * DT)
    assert m["excess_distance"] == pytest.approx(0.0005)
    # leaves the band at the last tick: never settled
    dist[-1] = 0.2
    assert metrics(make_trace(T, dist=dist), optimal=0.05)["settling_time"] is None
    # within the band from the first tick
    assert metrics(make_trace(T, dist=np.full(T, 0.05)), optimal=0.05)["settling_time"] == 0.0


def test_final_ee_overrides_last_tick():
    m = metrics(make_trace(), final_ee=GOAL + [0.0, 0.1])
    assert m["final_distance"] == pytest.approx(0.1)


def with_singular(trace: dict, sigma, V: np.ndarray, driven: slice = slice(None)) -> dict:
    """Add the envs' singular tick keys to ``trace``: ``sigma`` (T, m), ``singular_speed`` =
    |V[:m] q̇_d| and ``v_min`` = V[m-1], from the orthonormal joint basis ``V`` (rows v_i; the
    first m span the row space of J) over the driven columns of ``qvel``."""
    sigma = np.asarray(sigma, dtype=float)
    T, m = sigma.shape
    speed = np.abs(trace["qvel"][:, driven] @ V[:m].T)
    return trace | {"sigma": sigma, "singular_speed": speed, "sigma_min": sigma[:, -1],
                    "degenerate_speed": speed[:, -1], "v_min": np.tile(V[m - 1], (T, 1))}


def basis(n: int, seed: int = 0) -> np.ndarray:
    """A random orthonormal basis of R^n, one vector per row."""
    return np.linalg.qr(np.random.default_rng(seed).standard_normal((n, n)))[0].T


def test_self_motion_of_convergence_far_from_singularities_is_zero():
    # q̇ decays along both row-space directions (the arm converges); σ = (0.9, 0.5) ≫ 0.02.
    T = 400
    V = basis(2)
    rate = np.exp(-5.0 * np.arange(T) * DT)[:, None] * np.array([2.0, -1.0])
    trace = with_singular(make_trace(T, qvel=rate @ V), np.tile([0.9, 0.5], (T, 1)), V)
    m = metrics(trace)
    assert m["self_motion"] == 0.0 and m["degenerate_joint_travel"] == 0.0
    assert m["peak_joint_speed"] == pytest.approx(math.sqrt(5.0))


def test_self_motion_of_a_singular_direction_spin_is_its_integral():
    # Non-redundant: constant 0.3 rad/s along v_2 (σ_2 = 0.005, in the band) while the arm also
    # moves along v_1 (σ_1 = 0.9): only the spin counts, ‖q̇_⊥‖ = 0.3 rad/s.
    T = 300
    V = basis(2, seed=1)
    t = np.arange(T) * DT
    coeff = np.column_stack([np.cos(7.0 * t), np.full(T, -0.3)])
    trace = with_singular(make_trace(T, qvel=coeff @ V), np.tile([0.9, 0.005], (T, 1)), V)
    m = metrics(trace)
    assert m["self_motion"] == pytest.approx(0.3 * T * DT, rel=1e-12)
    assert m["degenerate_joint_travel"] == pytest.approx(m["self_motion"], rel=1e-12)
    # the spin leaves the band after 100 ticks (σ_2 rises to 0.05): 100 ticks count
    sigma = trace["sigma"].copy()
    sigma[100:, 1] = 0.05
    assert metrics(with_singular(trace, sigma, V))["self_motion"] == pytest.approx(
        0.3 * 100 * DT, rel=1e-12)


def test_self_motion_is_the_norm_over_the_band_directions():
    # Both directions in the band with rates 3 and 4 rad/s: self_motion integrates ‖q̇_⊥‖ = 5,
    # degenerate_joint_travel the sum 3 + 4 = 7.
    T = 50
    V = basis(2, seed=2)
    trace = with_singular(make_trace(T, qvel=np.tile([3.0, 4.0], (T, 1)) @ V),
                          np.tile([0.015, 0.001], (T, 1)), V)
    m = metrics(trace)
    assert m["self_motion"] == pytest.approx(5.0 * T * DT, rel=1e-12)
    assert m["degenerate_joint_travel"] == pytest.approx(7.0 * T * DT, rel=1e-12)


def test_self_motion_of_a_redundant_arm_null_space_motion_is_its_integral():
    # Three driven joints, a 2-D task, far from singular: q̇ = c v_3 (the null space), c = 1.5
    # rad/s for 200 ticks, plus row-space convergence that must not count.
    T = 200
    V = basis(3, seed=3)
    t = np.arange(T) * DT
    coeff = np.column_stack([2.0 * np.exp(-4.0 * t), -np.exp(-4.0 * t), np.full(T, 1.5)])
    trace = with_singular(make_trace(T, qvel=coeff @ V, qpos=np.zeros((T, 3)),
                                     torque=np.zeros((T, 3))), np.tile([0.9, 0.4], (T, 1)), V)
    m = metrics(trace)
    assert m["self_motion"] == pytest.approx(1.5 * T * DT, rel=1e-9)
    assert m["degenerate_joint_travel"] == 0.0  # the null space is not a singular direction
    # pure row-space convergence: only the rounding floor of ‖q̇‖² − Σ s_i² is left
    coeff[:, 2] = 0.0
    converge = with_singular(trace | {"qvel": coeff @ V}, trace["sigma"], V)
    path = float(np.sum(np.linalg.norm(converge["qvel"], axis=1)) * DT)
    assert metrics(converge)["self_motion"] < 1e-7 * path
    # a spin in the band (σ_2 = 0.01) on top of the null motion: ‖q̇_⊥‖ = √(0.8² + 1.5²) = 1.7
    coeff[:, 1], coeff[:, 2] = 0.8, 1.5
    both = with_singular(trace | {"qvel": coeff @ V}, np.tile([0.9, 0.01], (T, 1)), V)
    assert metrics(both)["self_motion"] == pytest.approx(1.7 * T * DT, rel=1e-9)


def test_self_motion_counts_only_the_driven_joints():
    # Like the PUMA position env: 3 driven joints (m = 3, far from singular) and 3 held joints
    # that move; v_min is 3 wide, so the first 3 columns are the driven ones. Nothing counts.
    T = 100
    V = basis(3, seed=4)
    qvel = np.column_stack([np.tile([0.5, -0.2, 0.1], (T, 1)) @ V, np.tile([1.0, 2.0, 3.0], (T, 1))])
    trace = with_singular(make_trace(T, qvel=qvel, qpos=np.zeros((T, 6)), torque=np.zeros((T, 6))),
                          np.tile([0.9, 0.6, 0.3], (T, 1)), V, driven=slice(0, 3))
    assert metrics(trace)["self_motion"] == 0.0
    # Told that the driven joints are columns 3-5, with a 2-D task over them (redundant): the
    # null-space part of q̇_d = (1, 2, 3) counts, the moving columns 0-2 do not.
    W = basis(3, seed=5)
    trace = with_singular(trace, np.tile([0.9, 0.6], (T, 1)), W, driven=slice(3, 6))
    m = metrics(trace, driven_joints=(3, 4, 5))
    assert m["self_motion"] == pytest.approx(abs(W[2] @ [1.0, 2.0, 3.0]) * T * DT, rel=1e-9)
    with pytest.raises(ValueError, match="driven_joints"):  # v_min is 3 wide
        metrics(trace, driven_joints=(4, 5))


def test_self_motion_without_the_singular_keys_falls_back_to_v_min():
    T = 100
    sigma_min = np.where(np.arange(T) < 40, 0.5, 0.01)
    trace = make_trace(T, sigma_min=sigma_min, degenerate_speed=np.full(T, 2.0),
                       qvel=np.tile([3.0, 4.0], (T, 1)))
    assert metrics(trace)["self_motion"] == pytest.approx(2.0 * 60 * DT)


@pytest.mark.parametrize("driven", [(0, 0), (0, 5), (-1, 0), (0.5, 1.0), (), "01", (0,)])
def test_bad_driven_joints(driven):
    V = basis(2)
    trace = with_singular(make_trace(10), np.tile([0.9, 0.5], (10, 1)), V)
    with pytest.raises(ValueError, match="driven_joints"):
        metrics(trace, driven_joints=driven)


def test_v_min_wider_than_qvel():
    trace = make_trace(10) | {"v_min": np.zeros((10, 3))}
    with pytest.raises(ValueError, match="v_min"):
        metrics(trace)


def test_degenerate_speed_rms_and_travel():
    T = 100
    sigma_min = np.full(T, 0.5)
    sigma_min[40:] = 0.01  # 60 ticks in the band
    ds = np.full(T, 9.0)
    ds[40:] = 2.0
    trace = make_trace(T, sigma_min=sigma_min, degenerate_speed=ds)
    m = metrics(trace)
    assert m["degenerate_speed_rms"] == pytest.approx(2.0)
    assert m["degenerate_joint_travel"] == pytest.approx(2.0 * 60 * DT)  # fallback
    # with all singular values: both directions in the band over the last 20 ticks
    sigma = np.column_stack([np.full(T, 0.9), sigma_min])
    sigma[80:, 0] = 0.015
    trace["sigma"] = sigma
    trace["singular_speed"] = np.tile([1.0, 2.0], (T, 1))
    m = metrics(trace)
    assert m["degenerate_joint_travel"] == pytest.approx((2.0 * 60 + 1.0 * 20) * DT)


def test_peak_torque():
    torque = np.zeros((50, 2))
    torque[10, 1] = -7.5
    torque[20, 0] = 3.0
    assert metrics(make_trace(50, torque=torque))["peak_torque"] == 7.5


def test_joint_limit_hits_counts_entries_not_ticks():
    T = 12
    q = np.zeros((T, 2))
    q[2:5, 0] = 1.0  # enters the upper limit once, stays 3 ticks
    q[7, 0] = 1.0 + 1e-3  # over the limit: a second entry
    q[9:11, 0] = -1.0 + 5e-7  # within 1e-6 of the lower limit: a third entry
    q[:, 1] = -2.0  # starts at and stays at a limit: no entry
    m = metrics(make_trace(T, qpos=q), joint_range=[[-1.0, 1.0], [-2.0, 2.0]])
    assert m["joint_limit_hits"] == 3
    assert metrics(make_trace(T, qpos=q))["joint_limit_hits"] == 0


# ----------------------------------------------------------------------------- degenerate traces


@pytest.mark.parametrize("trace", [{}, make_trace(0)], ids=["empty-mapping", "zero-ticks"])
def test_empty_trace(trace):
    m = metrics(trace, numerical_failure=True)
    assert tuple(m) == METRIC_NAMES
    assert m["final_distance"] is None and m["excess_distance"] is None
    assert m["settling_time"] is None and m["time_to_singular"] is None
    assert m["final_joint_speed"] is None and m["peak_joint_speed"] is None
    assert m["peak_torque"] is None and m["final_orientation_error"] is None
    assert (m["fluctuation_count"], m["fluctuation_amplitude"]) == (0, 0.0)
    assert m["self_motion"] == m["degenerate_joint_travel"] == m["degenerate_speed_rms"] == 0.0
    assert m["joint_limit_hits"] == 0 and m["numerical_failure"] is True
    json.dumps(m)
    m = metrics(trace, final_ee=GOAL + [0.0, 0.3], optimal=0.1)
    assert m["final_distance"] == pytest.approx(0.3)
    assert m["excess_distance"] == pytest.approx(0.2)


def test_one_tick_trace():
    trace = make_trace(1, qvel=[[0.0, 1.0]], sigma_min=[0.001], degenerate_speed=[1.0])
    m = metrics(trace)
    assert m["final_distance"] == pytest.approx(0.2)
    assert m["time_to_singular"] == 0.0
    assert m["self_motion"] == pytest.approx(DT)
    assert m["fluctuation_count"] == 0
    assert m["degenerate_joint_travel"] == pytest.approx(DT)
    assert m["final_joint_speed"] == m["peak_joint_speed"] == 1.0


def test_constant_trace_has_no_nan():
    m = metrics(make_trace(50, sigma_min=np.full(50, 0.0)), optimal=0.2)
    for v in m.values():
        assert v is None or not (isinstance(v, float) and math.isnan(v))
    assert m["settling_time"] == 0.0 and m["fluctuation_count"] == 0


def test_non_finite_trace_is_cut_and_flagged():
    T = 100
    qvel = np.tile([0.0, 1.0], (T, 1))
    qvel[60:] = np.nan
    m = metrics(make_trace(T, qvel=qvel, sigma_min=np.full(T, 0.01), degenerate_speed=np.ones(T)))
    assert m["numerical_failure"] is True
    assert m["self_motion"] == pytest.approx(60 * DT)
    assert m["peak_joint_speed"] == 1.0


def test_concatenate_ticks():
    steps = [make_trace(3), make_trace(0), make_trace(4)]
    trace = concatenate_ticks(steps)
    assert trace["ee"].shape == (7, 2) and trace["time"].shape == (7,)
    assert concatenate_ticks([]) == {}
    with pytest.raises(TypeError, match="ticks"):
        concatenate_ticks(make_trace(2))
    padded = make_trace(4) | {"valid": np.array([True, True, False, False])}
    trace = concatenate_ticks([make_trace(3) | {"valid": np.ones(3, bool)}, padded])
    assert "valid" not in trace and trace["ee"].shape == (5, 2)
    np.testing.assert_array_equal(trace["time"][3:], padded["time"][:2])
    with pytest.raises(ValueError, match="torque"):
        concatenate_ticks(
            [make_trace(2), {k: v for k, v in make_trace(2).items() if k != "torque"}]
        )


def test_quaternion_angle():
    q = [math.cos(0.3), 0.0, math.sin(0.3), 0.0]  # 0.6 rad about y
    assert quaternion_angle(q, [1, 0, 0, 0]) == pytest.approx(0.6)
    assert quaternion_angle(np.negative(q), [1, 0, 0, 0]) == pytest.approx(0.6)
    assert quaternion_angle([1, 0, 0, 0], [1, 0, 0, 0]) == 0.0


# ----------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "key", ["time", "ee", "qpos", "qvel", "sigma_min", "degenerate_speed", "torque"]
)
def test_missing_key(key):
    trace = make_trace(10)
    del trace[key]
    with pytest.raises(ValueError, match=key):
        metrics(trace)


@pytest.mark.parametrize("key", ["ee", "qvel", "sigma_min", "torque", "qpos"])
def test_inconsistent_length(key):
    trace = make_trace(10)
    trace[key] = trace[key][:7]
    with pytest.raises(ValueError, match=key):
        metrics(trace)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"control_period": 0.0}, "control_period"),
        ({"control_period": -0.01}, "control_period"),
        ({"control_period": math.inf}, "control_period"),
        ({"fluctuation_delta": 0.0}, "fluctuation_delta"),
        ({"sigma_singular": -1.0}, "sigma_singular"),
        ({"sigma_singular": math.nan}, "sigma_singular"),
        ({"settle_tolerance": -1.0}, "settle_tolerance"),
        ({"joint_range": [[0.0, 1.0]]}, "joint_range"),
        ({"joint_range": [[1.0, 0.0], [0.0, 1.0]]}, "joint_range"),
        ({"goal_quat": [0, 0, 0, 0]}, "goal_quat"),
        ({"goal_quat": [1, 0, 0, 0]}, "ee_quat"),
        ({"final_ee": [0.0, 0.0, 0.0]}, "final_ee"),
    ],
)
def test_bad_parameters(kwargs, name):
    kw = {"control_period": DT} | kwargs
    with pytest.raises(ValueError, match=name):
        episode_metrics(make_trace(10), GOAL, 0.0, **kw)


def test_bad_goal_and_optimal_distance():
    with pytest.raises(ValueError, match="goal"):
        episode_metrics(make_trace(10), [0.0, 1.0, 2.0], 0.0, control_period=DT)
    with pytest.raises(ValueError, match="optimal_distance"):
        episode_metrics(make_trace(10), GOAL, -0.1, control_period=DT)
    with pytest.raises(TypeError, match="trace"):
        episode_metrics([1, 2, 3], GOAL, 0.0, control_period=DT)


def test_decreasing_time():
    trace = make_trace(10)
    trace["time"] = trace["time"][::-1].copy()
    with pytest.raises(ValueError, match="time"):
        metrics(trace)


# ----------------------------------------------------------------------------- fuzzing
@settings(max_examples=60, deadline=None)
@given(T=st.integers(0, 6), constant=st.booleans(), seed=st.integers(0, 2**32 - 1),
       bad_tick=st.one_of(st.none(), st.integers(0, 5)),
       bad_key=st.sampled_from(["ee", "qpos", "qvel", "sigma_min", "degenerate_speed", "torque"]))
def test_short_constant_and_non_finite_traces_give_plain_values(T, constant, seed, bad_tick,
                                                                bad_key):
    """Every metric is None or a finite plain Python value, never NaN; a non-finite entry cuts
    the trace there and flags a numerical failure."""
    rng = np.random.default_rng(seed)
    rows = 1 if constant else T
    trace = make_trace(
        T, ee=np.repeat(rng.uniform(-1, 1, (rows, 2)), T // rows if rows else 0, axis=0),
        qpos=np.repeat(rng.uniform(-3, 3, (rows, 2)), T // rows if rows else 0, axis=0),
        qvel=np.repeat(rng.uniform(-3, 3, (rows, 2)), T // rows if rows else 0, axis=0),
        sigma_min=np.repeat(rng.uniform(0, 0.05, rows), T // rows if rows else 0),
        degenerate_speed=np.repeat(rng.uniform(0, 3, rows), T // rows if rows else 0),
        torque=np.repeat(rng.uniform(-9, 9, (rows, 2)), T // rows if rows else 0, axis=0),
    )
    cut = bad_tick is not None and bad_tick < T
    if cut:
        trace[bad_key] = trace[bad_key].copy()
        trace[bad_key][bad_tick] = np.nan
    result = metrics(trace, optimal=0.1)
    assert set(result) == set(METRIC_NAMES)
    for name, value in result.items():
        assert value is None or type(value) in (int, float, bool), name
        assert value is None or math.isfinite(value), name
    json.dumps(result)
    assert result["numerical_failure"] == cut
    if cut:
        clean = {k: v[:bad_tick] for k, v in trace.items()}
        assert result == {**metrics(clean, optimal=0.1), "numerical_failure": True}
    if constant or T < 2:
        assert result["fluctuation_count"] == 0 and result["fluctuation_amplitude"] == 0.0


# ----------------------------------------------------------------------------- success


def test_settled_success_after_the_window_of_rest():
    # ee on the goal from tick 100 on, at rest from tick 120 on: settled from tick 120 + W - 1.
    T, W = 300, 20  # settle_time 0.1 s at Δt 5 ms
    d = np.where(np.arange(T) < 100, 0.05, 0.0)
    qvel = np.zeros((T, 2))
    qvel[:120, 0] = 0.5
    m = metrics(make_trace(T, dist=d, qvel=qvel))
    assert m["success"] is True
    assert m["success_time"] == pytest.approx((120 + W - 1) * DT)


def test_a_fluctuating_arm_is_never_a_success():
    # Within the tolerance all the time, but swinging at 1 rad/s peak: never at rest.
    T = 400
    t = np.arange(T) * DT
    qvel = np.stack([np.sin(2 * np.pi * 4 * t), np.zeros(T)], axis=1)
    m = metrics(make_trace(T, dist=0.002 * np.abs(np.sin(2 * np.pi * 4 * t)), qvel=qvel))
    assert m["success"] is False and m["success_time"] is None


def test_success_is_at_the_optimal_point_and_needs_the_last_tick():
    T = 100
    trace = make_trace(T, dist=np.full(T, 0.2))  # at rest 0.2 m short of the goal
    point = trace["ee"][0]
    assert metrics(trace, optimal=0.2)["success"] is False  # the optimal point defaults to the goal
    m = metrics(trace, optimal=0.2, optimal_point=point)
    assert m["success"] is True and m["success_time"] == pytest.approx(19 * DT)
    away = dict(trace, ee=trace["ee"].copy())
    away["ee"][-1] += [0.006, 0.0]  # 6 mm off at the last tick only: not settled at the end
    m = metrics(away, optimal=0.2, optimal_point=point)
    assert m["success"] is False and m["success_time"] == pytest.approx(19 * DT)
    assert metrics(away, optimal=0.2, optimal_point=point, success_tolerance=0.01)["success"]


def test_success_needs_the_whole_window_and_no_failure():
    trace = make_trace(19)  # 19 ticks < W = 20
    point = trace["ee"][0]
    assert metrics(trace, optimal=0.2, optimal_point=point)["success"] is False
    assert metrics(trace, optimal=0.2, optimal_point=point, settle_time=0.09)["success"] is True
    assert metrics(make_trace(40), optimal=0.2, optimal_point=point,
                   numerical_failure=True)["success"] is False


def test_cost_is_the_given_sum_or_the_degenerate_travel():
    T = 50
    trace = make_trace(T, sigma_min=np.full(T, 0.01), degenerate_speed=np.full(T, 2.0))
    m = metrics(trace)
    assert m["cost"] == m["degenerate_joint_travel"] == pytest.approx(T * DT * 2.0)
    assert metrics(trace, cost=0.25)["cost"] == 0.25
    with pytest.raises(ValueError, match="cost"):
        metrics(trace, cost=-1.0)
