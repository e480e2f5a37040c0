"""Offscreen rendering speed: frames/s of ``env.render()`` per env and MuJoCo GL backend.

Each backend runs in its own process (MuJoCo reads ``MUJOCO_GL`` when it is imported). Per env,
renders and env steps alternate in chunks within one process, so the ratio "renders per env
step" cancels most of the load from other processes; the absolute figures do not.

    python benchmarks/bench_render.py [--size 480] [--frames 40] [--backends egl osmesa]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

ENVS = ("drrac_gym/TwoLink-v0", "drrac_gym/Puma560Position-v0")


def measure(size: int, frames: int) -> list[dict]:
    import gymnasium as gym
    import numpy as np

    import drrac_gym  # noqa: F401

    rows = []
    for env_id in ENVS:
        env = gym.make(env_id, render_mode="rgb_array", width=size, height=size)
        env.reset(seed=0)
        env.render()  # GL context and scene upload
        rng = np.random.default_rng(0)
        render_s = step_s = 0.0
        for _ in range(frames // 10):
            t = time.perf_counter()
            for _ in range(10):
                env.step(rng.uniform(-1, 1, env.action_space.shape))
            step_s += time.perf_counter() - t
            t = time.perf_counter()
            for _ in range(10):
                env.render()
            render_s += time.perf_counter() - t
        env.close()
        n = 10 * (frames // 10)
        rows.append({"env": env_id, "render_fps": n / render_s, "steps_per_s": n / step_s,
                     "render_per_step": render_s / step_s})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=480, help="frame width = height (pixels)")
    parser.add_argument("--frames", type=int, default=40)
    parser.add_argument("--backends", nargs="+", default=["egl", "osmesa"])
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(measure(args.size, args.frames)))
        return
    from tabulate import tabulate

    table = []
    for backend in args.backends:
        proc = subprocess.run(
            [sys.executable, __file__, "--worker", "--size", str(args.size), "--frames",
             str(args.frames)], capture_output=True, text=True, check=False,
            env={**os.environ, "MUJOCO_GL": backend},
        )
        if proc.returncode != 0:
            table.append((backend, "failed: " + proc.stderr.strip().splitlines()[-1], "", "", ""))
            continue
        for row in json.loads(proc.stdout.strip().splitlines()[-1]):
            table.append((backend, row["env"], f"{row['render_fps']:.1f}",
                          f"{row['steps_per_s']:.0f}", f"{row['render_per_step']:.1f}"))
    print(f"{args.size} × {args.size} rgb_array frames, {args.frames} per env:")
    print(tabulate(table, headers=("MUJOCO_GL", "env", "frames/s", "env steps/s",
                                   "render time / step time")))


if __name__ == "__main__":
    main()
