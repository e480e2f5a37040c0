"""Step cost of each torque_mode relative to "clip" in the same run (docs/actuator-limits.md):
the single env and the batched env (N = 64, one thread), on Puma560Pose-v1 and TwoLink-v1, random
actions over the whole box without a speed limit, three repetitions, medians.

    python benchmarks/torque_modes.py
"""

import time

import gymnasium as gym
import numpy as np

import drrac_gym  # noqa: F401 (registers the envs)


def single(env_id, mode, steps=300):
    env = gym.make(env_id, torque_mode=mode, max_episode_steps=None).unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    acts = rng.uniform(-1, 1, (steps, env.action_space.shape[0])).astype(np.float32)
    for a in acts[:30]:
        env.step(a)
    t = time.perf_counter()
    for k, a in enumerate(acts):
        if env.step(a)[2]:
            env.reset(seed=k)
    return time.perf_counter() - t


def batched(env_id, mode, n=64, steps=40):
    v = gym.make_vec(
        env_id, num_envs=n, vectorization_mode="vector_entry_point", torque_mode=mode, num_threads=1
    )
    v.reset(seed=0)
    rng = np.random.default_rng(0)
    acts = rng.uniform(-1, 1, (steps, n, v.single_action_space.shape[0])).astype(np.float32)
    for a in acts[:5]:
        v.step(a)
    t = time.perf_counter()
    for a in acts:
        v.step(a)
    return time.perf_counter() - t


if __name__ == "__main__":
    for env_id in ("drrac_gym/Puma560Pose-v1", "drrac_gym/TwoLink-v1"):
        for kind, fn in (("single", single), ("batched N=64", batched)):
            times = {m: [] for m in ("clip", "scale", "qp")}
            for _ in range(3):
                for m, spent in times.items():
                    spent.append(fn(env_id, m))
            med = {m: float(np.median(v)) for m, v in times.items()}
            print(env_id, kind, " ".join(f"{m} {med[m] / med['clip']:.2f}x" for m in med))
