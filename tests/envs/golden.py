"""Recorded rollouts of every env × controller × torque hold, for bit-for-bit regression checks.

``python -m tests.envs.golden record`` writes ``tests/envs/data/rollouts.npz`` from the code as it
stands, and ``python -m tests.envs.golden compare [FILE]`` prints the largest deviation per key
from a recording (a recording with the info digests makes "info" 1.0 where any tick moved); ``tests/envs/test_golden_rollouts.py`` replays the same seeds and actions and requires
every observation, reward, flag and info entry (the tick arrays included) to be equal to the last
bit. Only the public API is used (``gym.make``, ``reset``, ``step``), so the recording survives a
rewrite of the internals; it was first made on commit 2a75581, before the robot / task /
controller / tick-loop split, and the split reproduces it exactly. It was recorded again when the
law moved into the compiled step (``_law.h``, issue 16): against the recording before, the largest
deviations were 2.4e-15 in an observation and 2.3e-13 in a reward, every flag the same (the tick
arrays in the info digests moved at round-off, and singular vectors may have flipped sign). It was
recorded once more when the step's Python went batched (``drrac_gym/envs/batch_step.py``): every
observation, reward and flag the same (``compare``); the Pose envs' info digests moved, their
``info["orientation_error"]`` now from an ``atan2`` and a norm computed row by row.
"""

from __future__ import annotations

import hashlib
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


def _digest(value: Any) -> str:
    """SHA-256 of a value's exact bytes (arrays, numbers, bools, nested dicts by sorted key), of
    an info without its :data:`DERIVED_INFO` keys."""
    h = hashlib.sha256()

    def feed(v: Any) -> None:
        if isinstance(v, dict):
            for key in sorted(v):
                h.update(str(key).encode())
                feed(v[key])
        else:
            arr = np.asarray(v)
            h.update(str(arr.dtype).encode() + str(arr.shape).encode())
            h.update(np.ascontiguousarray(arr).tobytes())

    feed(value)
    return h.hexdigest()


def _info_digest(info: dict[str, Any]) -> str:
    for key, derive in DERIVED_INFO.items():
        assert info[key] == derive(info), key
    return _digest({k: v for k, v in info.items() if k not in DERIVED_INFO})


def rollout(env_id: str, kwargs: dict[str, Any], options: dict[str, Any] | None,
            seed: int, blowup: bool) -> dict[str, Any]:
    """Observations (flattened), rewards, flags and a digest of each step's info."""
    env = gym.make(env_id, **kwargs)
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed, options=options)
    base = env.unwrapped
    observations, rewards, flags, digests = [_flat(obs)], [], [], [_info_digest(info)]
    for _ in range(STEPS):
        if blowup or options is not None:
            action = base.action_from_target(options["goal"])
        else:
            action = rng.uniform(-1.2, 1.2, env.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(_flat(obs))
        rewards.append(reward)
        flags.append((terminated, truncated))
        digests.append(_info_digest(info))
        if terminated or truncated:
            break
    env.close()
    return {"obs": np.array(observations), "reward": np.array(rewards),
            "flags": np.array(flags, dtype=bool), "info": np.array(digests)}


def _flat(obs: Any) -> np.ndarray:
    if isinstance(obs, dict):
        return np.concatenate([np.asarray(obs[k], dtype=np.float64).ravel() for k in sorted(obs)])
    return np.asarray(obs, dtype=np.float64)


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
    if sys.argv[1:] == ["record"]:
        DATA.parent.mkdir(exist_ok=True)
        np.savez_compressed(DATA, **record_all())
        print(f"wrote {DATA}")
    elif len(sys.argv) in (2, 3) and sys.argv[1] == "compare":
        for key, (deviation, case) in largest_deviations(np.load(sys.argv[2] if len(sys.argv) == 3
                                                                  else DATA)).items():
            print(f"{key}: largest deviation {deviation:.3g}" + (f" ({case})" if case else ""))
    else:
        sys.exit("usage: python -m tests.envs.golden record | compare [ROLLOUTS.npz]")
