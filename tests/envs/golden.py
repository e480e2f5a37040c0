"""Recorded rollouts of every env × controller × torque hold, for regression checks.

``python -m tests.envs.golden record [FILE]`` writes ``tests/envs/data/rollouts.npz`` from the code
as it stands: each case's observations (flattened), rewards, flags, its reset's info and its
steps' infos (every number, the tick arrays included); ``check [FILE]`` compares the code with a
recording as ``tests/envs/test_golden_rollouts.py`` does and exits non-zero on a mismatch;
``compare [FILE]`` prints the largest deviation per key. Only the public API is used
(``gym.make``, ``reset``, ``step``), so a recording survives a rewrite of the internals.

What a recording promises (docs/reliability.md): on the machine and build that made it, every
bit (a second process records the same file). Elsewhere (other BLAS kernels, CPUs, compilers,
MuJoCo patch releases) every float within :data:`RTOL` of its scale over a case's horizon, bools,
ints and flags exactly, and for the :data:`CHAOTIC` cases their invariants beyond the horizon.

History: first made on commit 2a75581, before the robot / task / controller / tick-loop split,
which reproduced it exactly; re-recorded when the law moved into the compiled step (largest
deviations 2.4e-15 in an observation, 2.3e-13 in a reward) and when the step's Python went
batched (observations, rewards and flags the same). Recorded again for issue 26 with the infos'
numbers in place of their digests, under ``OPENBLAS_CORETYPE=SkylakeX``: the same rollouts, as
the digests of the recording before still matched under that core type.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import drrac_gym  # noqa: F401  (registers the envs)

DATA = Path(__file__).parent / "data" / "rollouts.npz"
STEPS = 12
ENV_IDS = ("drrac_gym/TwoLink-v0", "drrac_gym/Puma560Position-v0", "drrac_gym/Puma560Pose-v0")
CONTROLLERS = ("drrac", "darac", "rac", "wampler_leifer")
TORQUE_HOLDS = ("physics", "control")
#: Info keys added since the recording that are functions of recorded ones: left out of the
#: digest (and checked against what they derive from instead), so the recording stays valid.
DERIVED_INFO = {
    "is_success": lambda info: (not info["numerical_failure"]
                                and info["distance"] - info["optimal_distance"] < 2e-3),
}


def cases() -> dict[str, tuple[str, dict[str, Any], dict[str, Any] | None]]:
    """name -> (env id, make kwargs, reset options): the full grid, plus a few variants (other
    action modes, the dict observation, a speed limit, a blow-up under undamped RAC)."""
    out: dict[str, tuple[str, dict[str, Any], dict[str, Any] | None]] = {}
    for env_id in ENV_IDS:
        short = env_id.split("/")[1]
        for controller in CONTROLLERS:
            for hold in TORQUE_HOLDS:
                out[f"{short}/{controller}/{hold}"] = (
                    env_id, {"controller": controller, "torque_hold": hold}, None
                )
        out[f"{short}/goal_offset"] = (env_id, {"action_mode": "goal_offset"}, None)
        out[f"{short}/delta"] = (env_id, {"action_mode": "delta", "max_speed": 0.5}, None)
        out[f"{short}/dict"] = (env_id, {"obs_mode": "dict", "controller": "darac"}, None)
    out["TwoLink-v0/rac/blowup"] = (
        "drrac_gym/TwoLink-v0", {"controller": "rac"}, {"ee0": [0.0, 0.5], "goal": [0.0, 1.2]}
    )
    out["TwoLink-v0/darac/outside"] = (
        "drrac_gym/TwoLink-v0", {"controller": "darac"}, {"ee0": [0.0, 0.5], "goal": [0.0, 1.2]}
    )
    return out


def flat_info(info: dict[str, Any], prefix: str = "") -> dict[str, np.ndarray]:
    """An info dict as ``{"key": array}`` (nested dicts as ``"ticks/qpos"``), every value an array
    of its exact dtype, :data:`DERIVED_INFO` keys left out (checked against what they derive from)."""
    if not prefix:
        for key, derive in DERIVED_INFO.items():
            assert info[key] == derive(info), key
    out: dict[str, np.ndarray] = {}
    for key in sorted(info):
        if not prefix and key in DERIVED_INFO:
            continue
        value = info[key]
        if isinstance(value, dict):
            out.update(flat_info(value, f"{prefix}{key}/"))
        else:
            out[prefix + key] = np.asarray(value)
    return out


def rollout(env_id: str, kwargs: dict[str, Any], options: dict[str, Any] | None,
            seed: int, blowup: bool) -> dict[str, Any]:
    """Observations (flattened), rewards, flags, the reset's info (``reset/KEY``) and the steps'
    infos stacked (``info/KEY``, ``info/ticks/KEY``: (steps, ticks, ...))."""
    env = gym.make(env_id, **kwargs)
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed, options=options)
    base = env.unwrapped
    observations, rewards, flags, infos = [_flat(obs)], [], [], []
    first = flat_info(info)
    for _ in range(STEPS):
        if blowup or options is not None:
            action = base.action_from_target(options["goal"])
        else:
            action = rng.uniform(-1.2, 1.2, env.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(_flat(obs))
        rewards.append(reward)
        flags.append((terminated, truncated))
        infos.append(flat_info(info))
        if terminated or truncated:
            break
    env.close()
    out = {"obs": np.array(observations), "reward": np.array(rewards),
           "flags": np.array(flags, dtype=bool)}
    out.update({f"reset/{key}": value for key, value in first.items()})
    out.update({f"info/{key}": np.stack([step[key] for step in infos]) for key in infos[0]})
    return out


def _flat(obs: Any) -> np.ndarray:
    if isinstance(obs, dict):
        return np.concatenate([np.asarray(obs[k], dtype=np.float64).ravel() for k in sorted(obs)])
    return np.asarray(obs, dtype=np.float64)


#: Cross-machine tolerance: a float may differ from its recording by RTOL · (|recorded| + FLOOR)
#: (FLOOR in the quantity's own unit: m, rad, rad/s, N m, …). Measured on the recording machine:
#: under OpenBLAS's Haswell and Sandybridge kernels instead of SkylakeX the largest deviation is
#: 7.1e-11 of that scale; with the law in NumPy/LAPACK instead of the C kernel, 6.9e-10 (the
#: chaotic case below left out). RTOL is 145 times the larger.
RTOL, FLOOR = 1e-7, 1e-6
#: Chaotic cases: name -> the steps compared within the tolerance. Beyond them an ulp grows
#: (DARAC swinging about the boundary: the C kernel and NumPy part by 3e-8 at step 10; undamped RAC
#: blows up), so the invariants of :func:`chaotic_invariants` are compared instead of the values.
CHAOTIC = {"TwoLink-v0/darac/outside": 5, "TwoLink-v0/rac/blowup": 3}
#: Rows defined up to sign (quaternions q ≡ −q, singular vectors), by key suffix: the columns
#: that hold them, and the row width they apply to (None: any; 7: a pose's [x, y, z, q]).
SIGN_FREE = {"ee_quat": (slice(None), None), "v_min": (slice(None), None),
             "target": (slice(3, 7), 7), "goal": (slice(3, 7), 7)}


def _sign_free(key: str, got: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """``got`` with each sign-free row flipped to the recording's hemisphere."""
    for suffix, (cols, width) in SIGN_FREE.items():
        if key.endswith(suffix) and width in (None, got.shape[-1]):
            got = got.copy()
            a, b = got[..., cols], expected[..., cols]
            flip = np.sum(a * b, axis=-1) < 0
            got[..., cols] = np.where(flip[..., None], -a, a)
    return got


def mismatches(name: str, got: dict[str, np.ndarray], recorded: Any) -> list[str]:
    """What in a rollout ``got`` of case ``name`` does not agree with the recording: every key
    within the tolerance over the case's horizon (all steps, or :data:`CHAOTIC`'s), exact for
    bools and ints; beyond a chaotic case's horizon its invariants."""
    horizon = CHAOTIC.get(name)
    out = []
    for key, value in got.items():
        expected = recorded[f"{name}:{key}"]
        if horizon is not None and not key.startswith("reset/"):
            rows = horizon + (key == "obs")
            value, expected = value[:rows], expected[:rows]
        if value.shape != expected.shape:
            out.append(f"{key}: shape {value.shape}, recorded {expected.shape}")
        elif value.dtype.kind == "f":
            value = _sign_free(key, value, expected)
            excess = np.abs(value - expected) - RTOL * (np.abs(expected) + FLOOR)
            if not (excess <= 0).all():
                k = np.unravel_index(np.argmax(np.where(np.isnan(excess), np.inf, excess)),
                                     value.shape)
                out.append(f"{key}{list(map(int, k))}: {value[k]!r}, recorded {expected[k]!r}")
        elif not np.array_equal(value, expected):
            out.append(f"{key}: {value.tolist()}, recorded {expected.tolist()}")
    if horizon is not None:
        full = {key: recorded[f"{name}:{key}"] for key in got}
        for what, (mine, theirs) in chaotic_invariants(got, full).items():
            if mine != theirs:
                out.append(f"invariant {what}: {mine}, recorded {theirs}")
    return out


def chaotic_invariants(run: dict[str, np.ndarray], recorded: dict[str, np.ndarray]
                       ) -> dict[str, tuple[Any, Any]]:
    """What a chaotic run must share with its recording, as (run's, recording's) pairs: the step
    of a numerical failure (within 2 steps), whether it ended there; after the first singular
    contact, whether the arm keeps fluctuating (|v_minᵀ q̇| above 1 rad/s in every step), and
    whether it ends inside the singular band (σ_min below 0.02) and within 5 mm of the distance
    to its goal that the recording ends at. Observations are finite throughout."""
    def summary(r: dict[str, np.ndarray]) -> dict[str, Any]:
        failure = np.flatnonzero(r["info/numerical_failure"])
        sigma = r["info/ticks/sigma_min"]
        contact = np.flatnonzero((sigma < 0.02).any(axis=1))
        after = slice(contact[0] + 1 if contact.size else len(sigma), -1 if failure.size else None)
        return {"failure_step": int(failure[0]) if failure.size else None,
                "terminated": bool(r["flags"][-1, 0]),
                "fluctuating": bool((r["info/ticks/degenerate_speed"][after].max(axis=1) > 1.0).all()),
                "in_band": bool(sigma[-1, -1] < 0.02) if not failure.size else None,
                "distance": float(r["info/distance"][-1]),
                "finite": bool(np.isfinite(r["obs"]).all())}
    mine, theirs = summary(run), summary(recorded)
    out = {key: (mine[key], theirs[key]) for key in mine if key != "distance"}
    if mine["failure_step"] is not None and theirs["failure_step"] is not None \
            and abs(mine["failure_step"] - theirs["failure_step"]) <= 2:
        out["failure_step"] = (theirs["failure_step"],) * 2
    out["distance within 5 mm"] = (abs(mine["distance"] - theirs["distance"]) <= 5e-3, True)
    return out


def check_all(recorded: Any) -> dict[str, list[str]]:
    """:func:`mismatches` of every case against a recording (an ``np.load``)."""
    return {name: mismatches(name, rollout(env_id, kwargs, options, 100 + i,
                                           name.endswith("blowup")), recorded)
            for i, (name, (env_id, kwargs, options)) in enumerate(cases().items())}


def record_all() -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {}
    for i, (name, (env_id, kwargs, options)) in enumerate(cases().items()):
        for key, value in rollout(env_id, kwargs, options, 100 + i, name.endswith("blowup")).items():
            arrays[f"{name}:{key}"] = value
    return arrays


def largest_deviations(recorded: Any) -> dict[str, tuple[float, str]]:
    """Per key (obs, reward, flags, info), the largest deviation of the code as it stands from a
    recording (an ``np.load`` of a rollouts file) and the case it is in: the absolute difference
    for floats, 1.0 if anything else differs."""
    worst: dict[str, tuple[float, str]] = {}
    for name, value in record_all().items():
        case, key = name.rsplit(":", 1)
        expected = recorded[name]
        if value.dtype.kind == "f" and value.shape == expected.shape:
            deviation = float(np.max(np.abs(value - expected), initial=0.0))
        else:
            deviation = 0.0 if np.array_equal(value, expected) else 1.0
        if deviation > worst.get(key, (0.0, ""))[0] or key not in worst:
            worst[key] = (deviation, case if deviation else "")
    return worst


if __name__ == "__main__":
    if len(sys.argv) in (2, 3) and sys.argv[1] == "record":
        path = Path(sys.argv[2]) if len(sys.argv) == 3 else DATA
        path.parent.mkdir(exist_ok=True)
        np.savez_compressed(path, **record_all())
        print(f"wrote {path}")
    elif len(sys.argv) in (2, 3) and sys.argv[1] == "compare":
        for key, (deviation, case) in largest_deviations(np.load(sys.argv[2] if len(sys.argv) == 3
                                                                  else DATA)).items():
            print(f"{key}: largest deviation {deviation:.3g}" + (f" ({case})" if case else ""))
    elif len(sys.argv) in (2, 3) and sys.argv[1] == "check":
        failed = {name: found for name, found in check_all(
            np.load(sys.argv[2] if len(sys.argv) == 3 else DATA)).items() if found}
        for name, found in failed.items():
            print(f"{name}: " + "; ".join(found))
        print(f"{len(cases()) - len(failed)} of {len(cases())} cases agree with the recording")
        sys.exit(1 if failed else 0)
    else:
        sys.exit("usage: python -m tests.envs.golden record [FILE] | compare [FILE] | check [FILE]")
