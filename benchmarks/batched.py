"""The batched vector env's section of ``benchmarks/bench.py`` (also runnable alone).

    python benchmarks/batched.py [--batched-reps 3] [--batched-steps 30] [--batched-env ID ...]
                                 [--sizes 1 16 64 256] [--ppo-timesteps 8192] [--no-ppo]

Table 3, per env, N ∈ ``--sizes`` arms and 1 and 2 kernel threads: env steps/s of
``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` under bench.py's A/B
workload (every arm commanded the same targets, from the same start), per core (÷ threads), the
ratio to the single env's steps/s measured in the same repetition, that ratio times the overhead
ratio (what it would be if the batched env cost no more than the bare physics: the most batching
can gain on the single env as fast as it is now), and the overhead ratio: wall
time per simulated second ÷ that of the bare compiled physics of the same N arms (``mj_step(m, d,
nstep)`` on each arm's MjData, one after the other, on one thread) over the same simulated time.
Batched env and bare physics alternate in chunks, so that load from other processes falls on both.
``2 threads ÷ 1`` is the speed-up of the second thread. A last pass splits a batched step's time
(N = 64, one thread): kernel, batched law, the rest of the tick loop, the sub-envs' per-step
Python (action, observation, reward, info) and the infos' stacking, against the bare physics.

Then the second thread at N = 64, the 1- and 2-thread envs alternating chunk by chunk (table 3's
``2 threads ÷ 1`` compares runs at different times): the batched env's step, and the tick loop
alone (the compiled step, without the sub-envs' Python), how far the threads scale where nothing
serial is left, and the CPU time it takes with 2 threads ÷ with 1 (above 1: the same work costs
more when split over two threads); and the tick loop in two processes of N/2
arms each, started together, which share nothing but the machine: the ceiling of a second
core for this work on this machine.

Table 4: PPO's end-to-end training throughput (env steps/s of ``model.learn``, ``MlpPolicy``
[64, 64], ``n_envs=16``, ``n_steps`` 256, one torch thread) through :class:`drrac_gym.vector.SB3VecEnv` over the
batched env against Stable-Baselines3's ``SubprocVecEnv`` (16 worker processes): the two models
learn in turn, ``--batched-reps`` times ``--ppo-timesteps`` steps each; medians.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import gymnasium as gym
import mujoco
import numpy as np
from tabulate import tabulate

import drrac_gym  # noqa: F401 (registers the envs)

from workload import CONFIGS, SWITCH, TimedCall, Timer, Workload, timed_compiled_step

CHUNKS = 5


def _median(values: Sequence[float]) -> float:
    return float(np.median(values))


class Batched:
    """The batched env under bench.py's workload, stepped in chunks; resets are not timed."""

    def __init__(self, env_id: str, n: int, threads: int, work: Workload) -> None:
        self.env = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                                num_threads=threads)
        self.batches = [np.tile(a, (n, 1)) for a in work.actions]
        self.options, self.t = work.options, 0
        self.env.reset(seed=0, options=self.options)
        self.max_steps = self.env.max_episode_steps

    def run(self, steps: int) -> float:
        wall = 0.0
        for _ in range(steps):
            if self.t == self.max_steps - 1:  # before the time limit: no autoreset step
                self.env.reset(options=self.options)
                self.t = 0
            start = time.perf_counter()
            self.env.step(self.batches[(self.t // SWITCH) % 2])
            wall += time.perf_counter() - start
            self.t += 1
        return wall


def bare_compiled(venv, steps: int) -> float:
    """Wall s of ``mj_step(m, d, nstep)`` on each arm's MjData for ``steps`` env steps' time."""
    base = venv.envs[0]
    nstep = steps * base.ticks_per_step * base.substeps
    start = time.perf_counter()
    for env in venv.envs:
        mujoco.mj_step(env.model, env.data, nstep=nstep)
    return time.perf_counter() - start


def batched_table(env_id: str, sizes: Sequence[int], reps: int, steps: int) -> list[list[str]]:
    single = Workload(env_id, "drrac")
    single.run(20)
    rows, per_thread = [], {}
    for n in sizes:
        for threads in (1, 2):
            batched = Batched(env_id, n, threads, single)
            bare_env = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
            bare_env.reset(seed=0, options=single.options)
            batched.run(3)
            chunk = max(1, steps // CHUNKS)
            rates, ratios, vs_single = [], [], []
            for _ in range(reps):
                wall = wall_bare = wall_single = 0.0
                for _ in range(CHUNKS):
                    wall += batched.run(chunk)
                    wall_bare += bare_compiled(bare_env.unwrapped, chunk)
                    wall_single += single.run(chunk)
                rates.append(n * CHUNKS * chunk / wall)
                ratios.append(wall / wall_bare)
                vs_single.append(rates[-1] / (CHUNKS * chunk / wall_single))
            batched.env.close()
            bare_env.close()
            per_thread[n, threads] = _median(rates)
            speedup = (f"{per_thread[n, 2] / per_thread[n, 1]:.2f}" if threads == 2 else "")
            bound = _median([v * r for v, r in zip(vs_single, ratios)])
            rows.append([env_id.split("/")[-1], n, threads, f"{_median(rates):,.0f}",
                         f"{_median(rates) / threads:,.0f}", f"{_median(vs_single):.2f}",
                         f"{bound:.2f}", f"{_median(ratios):.2f}", speedup])
    single.env.close()
    return rows


def split_row(env_id: str, n: int, steps: int) -> list[str]:
    """Where a batched step's time goes, µs per arm and env step (one thread, one timed pass of
    ``steps`` steps, then the bare compiled physics of the same arms over the same simulated
    time): the compiled call (the step's ticks: law, computed torque, physics and measurement;
    with the law in NumPy, the kernel's physics and measurement, and the batched law apart), the
    rest of the tick loop, the sub-envs' actions (``batch_step.command``) and observations,
    rewards and infos (``batch_step.outcome``), and stacking the infos."""
    import drrac_gym.vector.batched as module

    work = Workload(env_id, "drrac")
    batched = Batched(env_id, n, 1, work)
    work.env.close()
    venv, ctl = batched.env, batched.env.controller
    batched.run(3)
    loop = venv.tick_loop
    timers = {"kernel": Timer(ctl, "physics"), "law": Timer(ctl, "command_batch"),
              "tick loop": Timer(loop, "run")}
    functions = {name: getattr(module, name) for name in ("command", "outcome", "stack_infos")}
    for name, function in functions.items():
        timers[name] = TimedCall(function)
        setattr(module, name, timers[name])
    try:
        with timed_compiled_step() as step:
            wall = batched.run(steps)
    finally:
        for name, function in functions.items():
            setattr(module, name, function)
    if loop.compiled:
        timers["kernel"] = step
    bare = bare_compiled(venv, steps)
    per = 1e6 / (steps * n)

    def spent(key):
        return timers[key].total

    rest = spent("tick loop") - spent("kernel") - spent("law")
    venv.close()
    law = "(in C)" if loop.compiled else f"{spent('law') * per:.0f}"
    return [env_id.split("/")[-1], n, f"{wall * per:.0f}", f"{bare * per:.0f}",
            f"{spent('kernel') * per:.0f}", law, f"{rest * per:.0f}",
            f"{spent('command') * per:.0f}", f"{spent('outcome') * per:.0f}",
            f"{spent('stack_infos') * per:.0f}", f"{wall / bare:.2f}"]


def _tick_loop_steps(batched: Batched, steps: int) -> tuple[float, float]:
    """Wall s and CPU s (all the process's threads) of ``steps`` compiled steps of
    ``batched``'s tick loop (no sub-env Python)."""
    loop = batched.env.tick_loop
    targets = np.stack([env.target for env in batched.env.envs])
    loop.run(targets)
    start, cpu = time.perf_counter(), time.process_time()
    for _ in range(steps):
        loop.run(targets)
    return time.perf_counter() - start, time.process_time() - cpu


def _half_worker(env_id: str, n: int, reps: int, steps: int, barrier, results) -> None:
    """One of the two processes of :func:`threads_row`: the tick loop of ``n`` arms, one
    thread, ``steps`` steps at each of the ``reps`` barriers."""
    work = Workload(env_id, "drrac")
    batched = Batched(env_id, n, 1, work)
    work.env.close()
    for _ in range(reps):
        barrier.wait()
        results.put(_tick_loop_steps(batched, steps)[0])
    batched.env.close()


def threads_row(env_id: str, n: int, reps: int, steps: int) -> list[str]:
    """The second thread, N arms: the batched env's step and the tick loop alone (the compiled
    step, no sub-env Python) with 1 and with 2 threads, and, as the machine's ceiling for the
    second thread, the tick loop in two processes of N/2 arms each (one thread each, started
    together). All alternate in chunks. ms per env step of the N arms, and the ratios."""
    import multiprocessing

    context = multiprocessing.get_context("spawn")
    barrier, results = context.Barrier(3), context.Queue()
    halves = [context.Process(target=_half_worker, args=(env_id, n // 2, reps, steps, barrier,
                                                        results)) for _ in range(2)]
    for process in halves:
        process.start()
    work = Workload(env_id, "drrac")
    envs = {threads: Batched(env_id, n, threads, work) for threads in (1, 2)}
    work.env.close()
    walls: dict[object, list[float]] = {key: [] for key in (("env", 1), ("env", 2), 1, 2,
                                                              ("cpu", 1), ("cpu", 2), "processes")}
    for _ in range(reps):
        for threads, batched in envs.items():
            walls["env", threads].append(batched.run(steps) / steps)
            wall, cpu = _tick_loop_steps(batched, steps)
            walls[threads].append(wall / steps)
            walls["cpu", threads].append(cpu / steps)
        barrier.wait()
        walls["processes"].append(max(results.get(), results.get()) / steps)
    for process in halves:
        process.join()
    for batched in envs.values():
        batched.env.close()
    env_one, env_two, one, two, cpu_one, cpu_two, apart = (
        _median(walls[key]) for key in (("env", 1), ("env", 2), 1, 2, ("cpu", 1), ("cpu", 2),
                                        "processes"))
    return [env_id.split("/")[-1], n, f"{env_one * 1e3:.2f}", f"{env_two * 1e3:.2f}",
            f"{env_one / env_two:.2f}", f"{one * 1e3:.2f}", f"{two * 1e3:.2f}",
            f"{apart * 1e3:.2f}", f"{one / two:.2f}", f"{cpu_two / cpu_one:.2f}",
            f"{one / apart:.2f}"]


def ppo_throughput(env_id: str, timesteps: int, reps: int = 3) -> list[list[str]]:
    """PPO's env steps/s through SB3VecEnv (batched) and SubprocVecEnv, n_envs = 16: both
    models are built first, then each learns ``timesteps`` steps in turn, ``reps`` times (the
    16 workers wait in ``recv`` while the batched env runs); medians, and the range of the
    repetitions' ratios."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv, VecMonitor

    from drrac_gym.vector import SB3VecEnv

    torch.set_num_threads(1)  # SB3's small nets on CPU: one thread, no spinning OpenMP pool

    def batched():
        venv = gym.make_vec(env_id, num_envs=16, vectorization_mode="vector_entry_point",
                            autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
        return VecMonitor(SB3VecEnv(venv))

    def subproc():
        return make_vec_env(env_id, n_envs=16, vec_env_cls=SubprocVecEnv,
                            vec_env_kwargs={"start_method": "spawn"})

    labels = ("SB3VecEnv (batched)", "SubprocVecEnv")
    models = {}
    for label, make in zip(labels, (batched, subproc)):
        models[label] = PPO("MlpPolicy", make(), n_steps=256, batch_size=256, seed=0,
                            device="cpu", policy_kwargs={"net_arch": [64, 64]})
        models[label].learn(16 * 256)  # warm-up: workers started, first rollout
    rates: dict[str, list[float]] = {label: [] for label in labels}
    for _ in range(reps):
        for label, model in models.items():
            start = time.perf_counter()
            model.learn(timesteps, reset_num_timesteps=False)
            rates[label].append(timesteps / (time.perf_counter() - start))
    for model in models.values():
        model.get_env().close()
    ratios = [b / s for b, s in zip(*rates.values())]
    rows = [[label, f"{_median(rates[label]):,.0f}"] for label in labels]
    ratio = _median(rates[labels[0]]) / _median(rates[labels[1]])
    rows.append(["ratio batched ÷ SubprocVecEnv",
                 f"{ratio:.2f} (repetitions {min(ratios):.2f}–{max(ratios):.2f})"])
    return rows


def print_tables(env_ids: Sequence[str], sizes: Sequence[int], reps: int, steps: int,
                 ppo_env: str | None, ppo_timesteps: int) -> None:
    rows = []
    for env_id in env_ids:
        rows += batched_table(env_id, sizes, reps, steps)
    print(tabulate(rows, tablefmt="github", headers=(
        "env (drrac)", "N arms", "threads", "env steps/s", "per core", "÷ single env",
        "÷ single env at overhead 1", "overhead ratio (bare compiled physics, same N)",
        "2 threads ÷ 1")))
    split = min(max(sizes), 64)
    print(f"\nwhere the time goes, N = {split}, one thread (µs per arm and env step):\n")
    print(tabulate([split_row(env_id, split, 3 * steps) for env_id in env_ids],
                   tablefmt="github", headers=(
        "env (drrac)", "N arms", "step", "bare physics",
        "compiled (ticks: law, torque, physics, measurement)",
        "batched law", "tick loop, rest", "command (batched)", "outcome (batched)",
        "infos", "step ÷ bare")))
    print(f"\nthe second thread, alternating, N = {split}: the batched env's step, and the tick "
          "loop alone (compiled step, no sub-env Python):\n")
    print(tabulate([threads_row(env_id, split, reps, steps) for env_id in env_ids],
                   tablefmt="github", headers=(
        "env (drrac)", "N arms", "env step ms, 1 thread", "2 threads", "2 threads ÷ 1",
        "tick loop ms, 1 thread", "2 threads", "2 processes of N/2", "2 threads ÷ 1",
        "CPU time, 2 threads ÷ 1", "2 processes ÷ 1 (the machine's ceiling)")))
    if ppo_env is not None:
        print(f"\nPPO training throughput, {ppo_env}, MlpPolicy [64, 64], n_envs=16, "
              f"{ppo_timesteps} env steps per repetition, {reps} repetitions:\n")
        print(tabulate(ppo_throughput(ppo_env, ppo_timesteps, reps), tablefmt="github",
                       headers=("vec env", "env steps/s")))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--batched-env", nargs="+", default=["drrac_gym/TwoLink-v0",
                                                              "drrac_gym/Puma560Pose-v0"],
                        choices=list(CONFIGS), help="envs of the batched table")
    parser.add_argument("--sizes", nargs="+", type=int, default=[1, 16, 64, 256])
    parser.add_argument("--batched-reps", type=int, default=3)
    parser.add_argument("--batched-steps", type=int, default=30, help="env steps per repetition")
    parser.add_argument("--ppo-timesteps", type=int, default=16 * 256 * 2,
                        help="env steps per repetition and vec env")
    parser.add_argument("--no-ppo", action="store_true", help="skip the PPO throughput table")


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser)
    args = parser.parse_args(argv)
    print_tables(args.batched_env, args.sizes, args.batched_reps, args.batched_steps,
                 None if args.no_ppo else "drrac_gym/TwoLink-v0", args.ppo_timesteps)


if __name__ == "__main__":
    main()
