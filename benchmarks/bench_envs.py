"""Env throughput against bare MuJoCo, measured in one run and reported as ratios.

For each env id and controller: env steps/s and real-time factor (simulated s per wall s) of
random-action rollouts, beside bare ``mj_step`` on the same model at the same physics timestep.
``overhead`` = (bare physics steps/s) / (env physics steps/s): what the controller and the
Gymnasium layer cost per physics step.

    python benchmarks/bench_envs.py [--steps N] [--env ID ...]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import mujoco
import numpy as np
from tabulate import tabulate

import drrac_gym
from drrac_gym.envs.arm_env import CONTROLLERS


def bare_physics_steps_per_second(model: mujoco.MjModel, seconds: float = 1.0) -> float:
    data = mujoco.MjData(model)
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for _ in range(1000):
            mujoco.mj_step(model, data)
        n += 1000
    return n / (time.perf_counter() - start)


def env_rate(env_id: str, controller: str, steps: int) -> tuple[float, float, int]:
    """(env steps/s, real-time factor, physics steps per env step)."""
    env = gym.make(env_id, controller=controller)
    base = env.unwrapped
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, size=(steps, base.action_space.shape[0]))
    env.reset(seed=0)
    start = time.perf_counter()
    for action in actions:
        if any(env.step(action)[2:4]):
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed, steps * base.dt / elapsed, base.ticks_per_step * base.substeps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--env", nargs="*", default=list(drrac_gym.ENV_SPECS))
    args = parser.parse_args()
    rows = []
    for env_id in args.env:
        probe = gym.make(env_id)
        bare = bare_physics_steps_per_second(probe.unwrapped.model)
        probe.close()
        for controller in CONTROLLERS:
            steps_per_s, rtf, physics_per_step = env_rate(env_id, controller, args.steps)
            rows.append((env_id, controller, f"{steps_per_s:,.0f}", f"{rtf:.1f}",
                         f"{bare:,.0f}", f"{bare / (steps_per_s * physics_per_step):.1f}"))
    print(tabulate(rows, headers=("env", "controller", "env steps/s", "real-time factor",
                                  "bare mj_step/s", "overhead (bare/env per physics step)")))


if __name__ == "__main__":
    main()
