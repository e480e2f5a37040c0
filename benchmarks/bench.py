"""drrac-gym performance in one run: env throughput against bare MuJoCo, and scaling over cores.

    python benchmarks/bench.py [--reps 5] [--steps 300] [--env ID ...] [--no-scaling]
    python benchmarks/bench.py --instructions [--env ID ...]      # needs valgrind; ~1 min a run

On a machine shared with other jobs, wall-clock figures move with the load; the ratios are taken
within one run for that reason. ``--instructions`` gives the overhead ratio without any load
dependence: valgrind's callgrind counts the instructions of 200 DRRAC env steps of the workload,
of the bare loop over the same simulated time, and of the start-up alone, and the ratio is
(env − start-up) ÷ (bare − start-up). (Instructions are not time: NumPy's and Python's code runs
at a somewhat different rate per instruction than MuJoCo's, so this is a close proxy.)

Table 1, per env × controller (``drrac``, ``darac``, ``rac``, and ``drrac`` once more with the
law in NumPy and the physics steps in Python: the reference loop), and Gymnasium's ``Reacher-v5``:

- env steps/s and real-time factor (simulated s per wall s) of ``env.step`` alone (resets are
  not timed);
- µs per control tick, and its split into *law* (task state, a*, the law's SVD and q̈*: the
  controller's ``command_batch``), *computed torque* (the physics call's time beyond MuJoCo's own
  steps: the calls, ``mj_mulM``, the bias add, the measurement for the next tick), *physics*
  (MuJoCo's own time for the tick's physics steps, from
  ``mj_step(m, d, nstep)``, which loops in C) and *bookkeeping* (the rest: tick records,
  observation, reward, action parsing, Gymnasium's wrappers, per tick). The split comes from a
  second, timed pass (``command_batch`` and ``physics`` wrapped), taken from its least disturbed
  chunk. Where a step's ticks run in one compiled call (law included: ``C, law included``), *law*
  is that call's time beyond MuJoCo's own steps (law, computed torque and measurement together);
- bare: a Python loop of ``mj_step`` on the same model and physics timestep with the torque held
  constant (the holding torque of the start state), in µs per simulated ms;
- overhead ratio = env wall time per simulated second ÷ bare wall time per simulated second.
  Within each repetition the env and the bare loop alternate in ``CHUNKS`` chunks of the same
  simulated time, so load from other processes falls on both alike.

Every figure is the median over ``--reps`` repetitions; ``±`` gives half the min–max spread.

Workload: each episode starts at a fixed joint configuration A (reset option ``q0``) and the
policy commands, in ``"absolute"`` mode, the end-effector pose of a second configuration B for
``SWITCH`` steps, then A's again, and so on: real motion, reversing every second or so, with
every law. A and B are chosen far from the singularities so that RAC (undamped, which blows up
near them) runs the same workload without a numerical failure; the table reports the smallest
σ_min met and the number of failures (0 expected).

Tables 3 and 4, the batched vector env and PPO through it: see ``benchmarks/batched.py``.

Table 2, scaling with 1 and 2 processes (throughput ratio, target >= 1.8 on 2 cores):
``gym.make_vec(..., vectorization_mode="async")`` and Stable-Baselines3's ``SubprocVecEnv``
(every env commanded the workload's targets from its own sampled start, with ``VEC_KWARGS``;
total env steps/s after a warm-up pass), and ``drrac-gym evaluate --workers 1`` vs ``2`` (wall
time including the spawn start-up; the episode rows must be identical).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable, Sequence

import batched  # tables 3 and 4
import gymnasium as gym
import mujoco
import numpy as np
from tabulate import tabulate

import drrac_gym  # noqa: F401 (registers the envs)
from drrac_gym.control.kernel import RUN
from drrac_gym.control.tick_loop import TickLoop

from workload import CONFIGS, SWITCH, Workload

CONTROLLERS = ("drrac", "darac", "rac")
def median_spread(values: Sequence[float]) -> tuple[float, float]:
    return statistics.median(values), 0.5 * (max(values) - min(values))


def fmt(values: Sequence[float], digits: int = 0) -> str:
    mid, half = median_spread(values)
    if digits == 0:
        return f"{mid:,.0f} ± {half:,.0f}"
    return f"{mid:.{digits}f} ± {half:.{digits}f}"


# ---------------------------------------------------------------------------- bare MuJoCo
class BareLoop:
    """Bare MuJoCo on ``model`` from ``qpos`` at rest, the torque held at the start's holding
    torque (the actuators are joint motors here; Reacher's are left at zero)."""

    def __init__(self, model: mujoco.MjModel, qpos: np.ndarray) -> None:
        self.model, self.data = model, mujoco.MjData(model)
        self.data.qpos[: qpos.size] = qpos
        mujoco.mj_forward(model, self.data)
        self.data.ctrl[:] = self.data.qfrc_bias if model.nu == model.nv else 0.0

    def python_loop(self, steps: int) -> float:
        """Wall s of a Python loop of ``mj_step``."""
        m, d, step = self.model, self.data, mujoco.mj_step
        start = time.perf_counter()
        for _ in range(steps):
            step(m, d)
        return time.perf_counter() - start

    def in_c(self, steps: int) -> float:
        """Wall s of ``mj_step(m, d, nstep)``: MuJoCo's own time, the loop in C."""
        start = time.perf_counter()
        mujoco.mj_step(self.model, self.data, nstep=steps)
        return time.perf_counter() - start


# ---------------------------------------------------------------------------- env rollouts
#: Chunks per repetition: env and bare loop alternate at this grain.
CHUNKS = 10


def env_row(env_id: str, controller: str, reps: int, steps: int, python_loop: bool = False) -> list:
    """One row of table 1; ``python_loop`` runs the Python path (NumPy law, Python physics) even
    where the compiled step is built."""
    work = Workload(env_id, controller)
    base = work.base
    if python_loop:
        base.tick_loop = TickLoop(base.controller, base.ticks_per_step, compiled=False)
    bare = BareLoop(base.model, np.asarray(CONFIGS[env_id][0]))
    chunk = max(1, steps // CHUNKS)
    physics_steps = chunk * base.ticks_per_step * base.substeps
    ticks = chunk * base.ticks_per_step
    split, compiled = True, base.tick_loop.compiled
    work.run(20)  # warm-up
    rates, ratios, bare_us, parts = [], [], [], []
    for _ in range(reps):
        wall = wall_bare = 0.0
        chunk_parts = []
        for _ in range(CHUNKS):
            wall += work.run(chunk)
            wall_bare += bare.python_loop(physics_steps)
            if split:
                timers = {"law": 0.0, "loop": 0.0}
                timed = work.run_timed(chunk, timers)
                physics = bare.in_c(physics_steps)
                beyond = timers["loop"] - physics  # the compiled step: law, torque, measurement
                chunk_parts.append((timed, [timers["law"] if not compiled else beyond,
                                            beyond if not compiled else float("nan"), physics,
                                            timed - timers["law"] - timers["loop"]]))
        sim = CHUNKS * chunk * base.dt
        rates.append(CHUNKS * chunk / wall)
        ratios.append(wall / wall_bare)  # same simulated time
        bare_us.append(wall_bare / sim * 1e3)
        if split:  # the least disturbed chunk
            parts.append([t / ticks for t in min(chunk_parts)[1]])
    work.env.close()
    tick_us = [1e6 / (r * base.ticks_per_step) for r in rates]
    split_cols = ([f"{statistics.median(p) * 1e6:.1f}" if np.isfinite(p[0]) else "(in law)"
                   for p in zip(*parts)] if split else ["–"] * 4)
    loop = "C, law included" if compiled else "Python"
    return [env_id.split("/")[-1], controller, loop, fmt(rates), fmt([r * base.dt for r in rates], 1),
            fmt(tick_us, 1), *split_cols, fmt(bare_us, 2), fmt(ratios, 2), work.failures,
            f"{work.min_sigma:.3f}"]


def reacher_row(reps: int, steps: int) -> list:
    """Gymnasium's Reacher-v5 under random actions, beside its own bare loop (its physics step
    is 10 ms, two per env step)."""
    env = gym.make("Reacher-v5")
    base = env.unwrapped
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    bare = BareLoop(base.model, base.data.qpos.copy())
    chunk = max(1, steps // CHUNKS)
    rates, ratios, bare_us, physics_us = [], [], [], []
    for _ in range(reps):
        wall = wall_bare = wall_c = 0.0
        for _ in range(CHUNKS):
            actions = rng.uniform(-1.0, 1.0, (chunk, 2)).astype(np.float32)
            for a in actions:
                t0 = time.perf_counter()
                out = env.step(a)
                wall += time.perf_counter() - t0
                if out[2] or out[3]:
                    env.reset()
            wall_bare += bare.python_loop(chunk * base.frame_skip)
            wall_c += bare.in_c(chunk * base.frame_skip)
        rates.append(CHUNKS * chunk / wall)
        ratios.append(wall / wall_bare)
        bare_us.append(wall_bare / (CHUNKS * chunk * base.dt) * 1e3)
        physics_us.append(wall_c / (CHUNKS * chunk) * 1e6)
    env.close()
    return ["Reacher-v5 (Gymnasium)", "(torque policy)", "–", fmt(rates),
            fmt([r * base.dt for r in rates], 1), fmt([1e6 / r for r in rates], 1), "–", "–",
            f"{statistics.median(physics_us):.1f}", "–", fmt(bare_us, 2), fmt(ratios, 2), "–", "–"]


# ---------------------------------------------------------------------------- scaling
def vec_throughput(make: Callable[[int], object], n_envs: int, actions: list[np.ndarray],
                   steps: int, reps: int) -> list[float]:
    """Total env steps/s of a vectorised env with ``n_envs`` worker processes, every env
    commanded the workload's targets (from its own seeded start)."""
    vec = make(n_envs)
    batches = [np.tile(a, (n_envs, 1)) for a in actions]
    vec.reset(seed=0) if hasattr(vec, "single_action_space") else vec.reset()
    out = []
    for rep in range(reps + 1):
        start = time.perf_counter()
        for t in range(steps):
            vec.step(batches[(t // SWITCH) % 2])
        if rep:  # the first pass is a warm-up
            out.append(n_envs * steps / (time.perf_counter() - start))
    vec.close()
    return out


#: Env settings of the vectorised runs: the speed limit keeps DRRAC's sampled starts clear of
#: numerical failures, so that every run steps the same workload without early resets.
VEC_KWARGS = {"max_speed": 0.5}


def make_gym_async(env_id: str) -> Callable[[int], object]:
    return lambda n: gym.make_vec(env_id, num_envs=n, vectorization_mode="async", **VEC_KWARGS)


def make_sb3_subproc(env_id: str) -> Callable[[int], object]:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    return lambda n: make_vec_env(env_id, n_envs=n, vec_env_cls=SubprocVecEnv,
                                  env_kwargs=VEC_KWARGS)


def evaluate_walls(env_id: str, episodes: int, reps: int) -> tuple[list[float], list[float], bool]:
    from drrac_gym.evaluation import EvalConfig, evaluate

    walls: dict[int, list[float]] = {1: [], 2: []}
    reference, identical = None, True
    for _ in range(reps):
        for workers in (1, 2):
            config = EvalConfig(env_id=env_id, episodes=episodes, workers=workers)
            start = time.perf_counter()
            rows = evaluate(config)
            walls[workers].append(time.perf_counter() - start)
            reference = rows if reference is None else reference
            identical &= rows == reference
    return walls[1], walls[2], identical


def scaling_table(env_id: str, reps: int, steps: int, episodes: int) -> list[list[str]]:
    rows = []
    work = Workload(env_id, "drrac")
    actions = work.actions
    work.env.close()
    for label, make in (("gym.make_vec async", make_gym_async(env_id)),
                        ("SB3 SubprocVecEnv", make_sb3_subproc(env_id))):
        one = vec_throughput(make, 1, actions, steps, reps)
        two = vec_throughput(make, 2, actions, steps, reps)
        rows.append([label, "env steps/s", fmt(one), fmt(two),
                     fmt([b / a for a, b in zip(one, two)], 2), ""])
    w1, w2, identical = evaluate_walls(env_id, episodes, reps)
    rows.append([f"drrac-gym evaluate ({6 * episodes} episodes)", "wall s", fmt(w1, 2),
                 fmt(w2, 2), fmt([a / b for a, b in zip(w1, w2)], 2),
                 "rows identical" if identical else "ROWS DIFFER"])
    return rows


# ---------------------------------------------------------------------------- instructions
def _workload_only(mode: str, env_id: str, steps: int) -> None:
    """The measured part of one instruction count: ``steps`` env steps of the workload
    (``env``), the bare loop over the same simulated time (``bare``), or neither (``none``, the
    start-up that both share)."""
    work = Workload(env_id, "drrac")
    base = work.base
    if mode == "env":
        work.run(steps)
    elif mode == "bare":
        bare = BareLoop(base.model, np.asarray(CONFIGS[env_id][0]))
        bare.python_loop(steps * base.ticks_per_step * base.substeps)


def _callgrind(mode: str, env_id: str, steps: int, pure_python: bool) -> int:
    """Instructions (valgrind's callgrind ``Ir``) of this script run as ``_workload_only``."""
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        # A fixed hash seed keeps the start-up's instruction count the same from run to run.
        env = {**os.environ, "DRRAC_GYM_PURE_PYTHON": "1" if pure_python else "0",
               "PYTHONHASHSEED": "0"}
        out = subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={tmp}/cg.out",
             sys.executable, __file__, "--count-only", mode, env_id, str(steps)],
            env=env, capture_output=True, text=True, check=True,
        ).stderr
    return int(out.rsplit("Collected :", 1)[1].split()[0])


def instruction_table(env_ids: Sequence[str], steps: int) -> list[list[str]]:
    """Overhead ratio in instructions (load-independent): (env − start-up) ÷ (bare − start-up),
    DRRAC, with the compiled and the Python physics loop; the valgrind runs go two at a time."""
    from concurrent.futures import ThreadPoolExecutor

    loops = (False, True) if RUN is not None else (True,)
    runs = [(mode, env_id, pure) for env_id in env_ids
            for mode, pure in [("none", False), ("bare", False), *(("env", p) for p in loops)]]
    with ThreadPoolExecutor(2) as pool:
        counts = dict(zip(runs, pool.map(lambda r: _callgrind(r[0], r[1], steps, r[2]), runs)))
    rows = []
    for env_id in env_ids:
        base = gym.make(env_id).unwrapped
        ticks = steps * base.ticks_per_step
        none, bare = counts["none", env_id, False], counts["bare", env_id, False]
        for pure in loops:
            env = counts["env", env_id, pure]
            rows.append([env_id.split("/")[-1], "Python" if pure else "C",
                         f"{(env - none) / ticks / 1e3:.0f}",
                         f"{(bare - none) / (ticks * base.substeps) / 1e3:.1f}",
                         f"{(env - none) / (bare - none):.2f}"])
    return rows


def machine() -> str:
    load = os.getloadavg()
    return (f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, Python "
            f"{platform.python_version()}, MuJoCo {mujoco.__version__}, NumPy {np.__version__}, "
            f"Gymnasium {gym.__version__}; load average {load[0]:.1f} / {load[1]:.1f} / "
            f"{load[2]:.1f} (1 / 5 / 15 min)")


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=5, help="repetitions (median, spread)")
    parser.add_argument("--steps", type=int, default=300, help="env steps per repetition")
    parser.add_argument("--env", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    parser.add_argument("--no-scaling", action="store_true", help="skip table 2")
    parser.add_argument("--scaling-env", default="drrac_gym/TwoLink-v0", choices=list(CONFIGS))
    parser.add_argument("--scaling-reps", type=int, default=3, help="repetitions of table 2")
    parser.add_argument("--episodes", type=int, default=40, help="evaluate: episodes per pair")
    parser.add_argument("--instructions", action="store_true",
                        help="instead: overhead ratios in instructions, under valgrind (slow)")
    parser.add_argument("--no-batched", action="store_true", help="skip tables 3 and 4")
    parser.add_argument("--count-only", nargs=3, metavar=("MODE", "ENV", "STEPS"),
                        help=argparse.SUPPRESS)
    batched.add_arguments(parser)
    args = parser.parse_args(argv)
    if args.count_only:
        _workload_only(args.count_only[0], args.count_only[1], int(args.count_only[2]))
        return
    if args.instructions:
        print(f"command: python benchmarks/bench.py {' '.join(sys.argv[1:])}")
        print(tabulate(instruction_table(args.env, 200), tablefmt="github", headers=(
            "env (drrac)", "physics loop", "k instructions per tick", "bare: k per mj_step",
            "overhead ratio (instructions)")))
        return
    print(f"command: python benchmarks/bench.py {' '.join(sys.argv[1:])}".rstrip())
    print(f"machine: {machine()}\n")
    rows = []
    for env_id in args.env:
        rows += [env_row(env_id, controller, args.reps, args.steps) for controller in CONTROLLERS]
        if RUN is not None:
            rows.append(env_row(env_id, "drrac", args.reps, args.steps, python_loop=True))
    rows.append(reacher_row(args.reps, args.steps))
    print(tabulate(rows, tablefmt="github", headers=(
        "env", "controller", "physics loop", "env steps/s", "real-time factor", "µs/tick", "law",
        "computed torque", "physics", "bookkeeping", "bare µs per sim ms", "overhead ratio",
        "failures", "min σ_min")))
    if not args.no_scaling:
        print(f"\nscaling, {args.scaling_env} ({VEC_KWARGS} for the vectorised envs), "
              "1 vs 2 processes:\n")
        print(tabulate(scaling_table(args.scaling_env, args.scaling_reps, args.steps,
                                     args.episodes),
                       tablefmt="github",
                       headers=("runner", "unit", "1 process", "2 processes", "ratio", "")))
    if not args.no_batched:
        print("\nthe batched vector env (table 3) and PPO through it (table 4):\n")
        batched.print_tables(args.batched_env, args.sizes, args.batched_reps, args.batched_steps,
                             None if args.no_ppo else args.scaling_env, args.ppo_timesteps)
    print(f"\nmachine at the end: {machine()}")


if __name__ == "__main__":
    main()
