"""Soak test: many random-action steps over every env × controller × torque hold, checked.

The batched vector env is soaked too: every env under ``rac`` and ``drrac`` as
:data:`BATCH` sub-envs of ``gym.make_vec(..., vectorization_mode="vector_entry_point")``
(``record_ticks=True``), each sub-env checked as a single env is; its steps count sub-env steps.

Each case (env id, controller, ``torque_hold``) runs its share of the steps with actions drawn
uniformly from the action box: in the default ``"absolute"`` mode the targets jump across a box
that extends well beyond the reachable workspace, and the goals are the env's own samples (half
of them out of reach). The undamped ``rac`` is included: near a singularity it is expected to
blow up. Every step is checked:

* ``nan obs`` / ``nan reward`` / ``nan info``: a non-finite observation, reward or tick array
  (must be 0);
* ``failures``: steps with ``info["numerical_failure"]`` (counted; each must truncate the
  episode);
* ``unreported``: a failure that does not truncate, or a MuJoCo instability warning
  (``data.warning``: bad qpos / qvel / qacc / ctrl) in a step not reported as a failure (must
  be 0);
* ``exceptions``: anything raised by ``reset`` or ``step`` (must be 0).

Each worker process builds its envs, warms them up, then reads its resident set size (RSS) before
and after its steps (growth must stay below 5 %). Whether MuJoCo wrote ``MUJOCO_LOG.TXT`` in the
working directory is reported too (it must not: the envs surface MuJoCo's warnings in ``info``).

    nice -n 10 python benchmarks/soak.py [--steps 1000000] [--workers 2] [--seed 0]

Exit status 0 when every criterion holds. ``soak`` runs the same checks in-process for the tests.
"""

from __future__ import annotations

import argparse
import gc
import multiprocessing as mp
import os
import sys
import time
import traceback
from dataclasses import asdict, dataclass, field
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from tabulate import tabulate

import drrac_gym
from drrac_gym.envs.arm_env import CONTROLLERS, TORQUE_HOLDS

#: Largest allowed RSS growth of a worker between its start (after warm-up) and end.
MAX_MEMORY_GROWTH = 0.05
WARMUP_STEPS = 100
INSTABILITY_WARNINGS = tuple(
    int(w) for w in (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
                     mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADCTRL)
)
LOG_FILE = "MUJOCO_LOG.TXT"
#: Sub-envs of the batched cases.
BATCH = 3


@dataclass
class CaseResult:
    env: str
    controller: str
    torque_hold: str
    num_envs: int = 0  # sub-envs of a batched vector env; 0: the single env
    steps: int = 0
    episodes: int = 0
    failures: int = 0
    nan_obs: int = 0
    nan_reward: int = 0
    nan_info: int = 0
    unreported: int = 0
    exceptions: int = 0
    errors: list[str] = field(default_factory=list)


def cases() -> list[tuple[str, str, str, int]]:
    """(env id, controller, torque hold, sub-envs or 0) of every case."""
    single = [(e, c, h, 0) for e in drrac_gym.ENV_SPECS for c in CONTROLLERS for h in TORQUE_HOLDS]
    return single + [(e, c, "physics", BATCH) for e in drrac_gym.ENV_SPECS for c in ("rac", "drrac")]


def rss_bytes() -> int:
    """Resident set size of this process (Linux ``/proc``; elsewhere the peak RSS)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        import resource

        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _instability_count(data: mujoco.MjData) -> int:
    numbers = data.warning.number
    return int(sum(numbers[i] for i in INSTABILITY_WARNINGS))


def _finite_ticks(ticks: dict[str, np.ndarray]) -> bool:
    return all(np.all(np.isfinite(v)) for v in ticks.values() if v.dtype.kind == "f")


def run_case(env: gym.Env, result: CaseResult, steps: int, rng: np.random.Generator) -> None:
    """``steps`` checked random-action steps of ``env`` (already reset), tallied in ``result``."""
    data = env.unwrapped.data
    low, high = env.action_space.low, env.action_space.high
    for _ in range(steps):
        action = rng.uniform(low, high)
        warnings_before = _instability_count(data)
        try:
            obs, reward, terminated, truncated, info = env.step(action)
        except Exception:  # noqa: BLE001 (the soak counts every exception)
            result.exceptions += 1
            result.errors.append(traceback.format_exc(limit=3))
            _reset(env, result)
            continue
        result.steps += 1
        failed = bool(info["numerical_failure"])
        result.failures += failed
        result.nan_obs += not np.all(np.isfinite(obs))
        result.nan_reward += not np.isfinite(reward)
        result.nan_info += not (_finite_ticks(info["ticks"]) and np.all(np.isfinite(info["ee"])))
        warned = _instability_count(data) != warnings_before
        result.unreported += (failed and not terminated) or (warned and not failed)
        if terminated or truncated:
            _reset(env, result)


def run_vector_case(venv: gym.vector.VectorEnv, result: CaseResult, steps: int,
                    rng: np.random.Generator) -> None:
    """:func:`run_case` for a batched vector env (already reset): about ``steps`` sub-env steps,
    each sub-env checked as a single env is (the next-step autoreset steps are not counted)."""
    datas = [env.data for env in venv.envs]
    low, high = venv.action_space.low, venv.action_space.high
    while result.steps < steps:
        action = rng.uniform(low, high)
        before = [_instability_count(d) for d in datas]
        try:
            obs, reward, terminated, truncated, info = venv.step(action)
        except Exception:  # noqa: BLE001 (the soak counts every exception)
            result.exceptions += 1
            result.errors.append(traceback.format_exc(limit=3))
            _reset(venv, result)
            continue
        ran = info.get("_reward_distance", np.zeros(venv.num_envs, dtype=bool))
        result.steps += int(np.count_nonzero(ran))
        failed = info["numerical_failure"] & ran
        result.failures += int(np.count_nonzero(failed))
        result.nan_obs += int(np.count_nonzero(~np.isfinite(obs).all(axis=1)))
        result.nan_reward += int(np.count_nonzero(~np.isfinite(reward)))
        ticks_ok = [_finite_ticks({k: v[i] for k, v in info["ticks"].items()
                                   if isinstance(v, np.ndarray)}) for i in np.flatnonzero(ran)]
        result.nan_info += ticks_ok.count(False) + int(np.count_nonzero(~np.isfinite(info["ee"])))
        warned = np.array([_instability_count(d) != b for d, b in zip(datas, before)])
        result.unreported += int(np.count_nonzero((failed & ~terminated) | (warned & ~failed & ran)))
        result.episodes += int(np.count_nonzero(terminated | truncated))


def _make(env_id: str, controller: str, hold: str, num_envs: int) -> Any:
    if num_envs:
        return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                            controller=controller, torque_hold=hold, record_ticks=True,
                            num_threads=1)
    return gym.make(env_id, controller=controller, torque_hold=hold)


def _run(env: Any, result: CaseResult, steps: int, rng: np.random.Generator) -> None:
    (run_vector_case if result.num_envs else run_case)(env, result, steps, rng)


def _reset(env: gym.Env, result: CaseResult) -> None:
    try:
        env.reset()
        result.episodes += 1
    except Exception:  # noqa: BLE001
        result.exceptions += 1
        result.errors.append(traceback.format_exc(limit=3))


def run_worker(job: tuple[list[tuple[str, str, str, int, int]], int, int, bool]
               ) -> dict[str, Any]:
    """Run the cases ``(env, controller, torque_hold, num_envs, steps)`` of one worker with ``warmup``
    unchecked steps each first; its RSS is read after building and warming up every env, and
    again at the end. With ``progress``, a line on stderr per finished case."""
    work, seed, warmup, progress = job
    envs, results = [], []
    for k, (env_id, controller, hold, num_envs, _) in enumerate(work):
        env = _make(env_id, controller, hold, num_envs)
        result = CaseResult(env_id, controller, hold, num_envs)
        env.reset(seed=seed + k)
        result.episodes = max(num_envs, 1)
        _run(env, CaseResult(env_id, controller, hold, num_envs), warmup,
             np.random.default_rng([seed, k, 1]))
        env.reset(seed=seed + k)
        envs.append(env)
        results.append(result)
    gc.collect()
    rss_start = rss_bytes()
    start = time.perf_counter()
    for k, ((*_, steps), env, result) in enumerate(zip(work, envs, results)):
        _run(env, result, steps, np.random.default_rng([seed, k]))
        if progress:
            print(f"seed {seed}: {k + 1}/{len(work)} cases ({result.env} {result.controller} "
                  f"{result.torque_hold}) after {time.perf_counter() - start:.0f} s",
                  file=sys.stderr, flush=True)
    gc.collect()
    rss_end = rss_bytes()
    for env in envs:
        env.close()
    return {"results": [asdict(r) for r in results], "rss_start": rss_start, "rss_end": rss_end}


def soak(total_steps: int, workers: int = 1, seed: int = 0, warmup: int = WARMUP_STEPS,
         progress: bool = False) -> dict[str, Any]:
    """Spread ``total_steps`` over :func:`cases` and ``workers`` processes (1: in-process), after
    ``warmup`` steps per case.

    Returns ``{"results": [CaseResult as dict, ...], "memory": [{"rss_start", "rss_end"} per
    worker], "log_written": bool, "seconds": float}``."""
    all_cases = cases()
    per_case = [total_steps // len(all_cases) + (i < total_steps % len(all_cases))
                for i in range(len(all_cases))]
    work = [(*c, n) for c, n in zip(all_cases, per_case)]
    jobs = [(work[w::workers], seed + 1000 * w, warmup, progress) for w in range(workers)]
    log_before = os.path.exists(LOG_FILE)
    start = time.perf_counter()
    if workers == 1:
        outputs = [run_worker(jobs[0])]
    else:
        with mp.get_context("spawn").Pool(workers) as pool:
            outputs = pool.map(run_worker, jobs, chunksize=1)
    seconds = time.perf_counter() - start
    order = {c: i for i, c in enumerate(all_cases)}
    results = sorted((r for o in outputs for r in o["results"]),
                     key=lambda r: order[(r["env"], r["controller"], r["torque_hold"],
                                          r["num_envs"])])
    memory = [{"rss_start": o["rss_start"], "rss_end": o["rss_end"]} for o in outputs]
    return {"results": results, "memory": memory, "seconds": seconds,
            "log_written": not log_before and os.path.exists(LOG_FILE)}


COUNTS = ("steps", "episodes", "failures", "nan_obs", "nan_reward", "nan_info", "unreported",
          "exceptions")
MUST_BE_ZERO = ("nan_obs", "nan_reward", "nan_info", "unreported", "exceptions")


def totals(report: dict[str, Any]) -> dict[str, int]:
    return {k: sum(r[k] for r in report["results"]) for k in COUNTS}


def problems(report: dict[str, Any], check_memory: bool = True) -> list[str]:
    """The failed criteria of a report, as sentences (empty when the soak passed)."""
    out = [f"{k} = {v}" for k, v in totals(report).items() if k in MUST_BE_ZERO and v]
    for r in report["results"]:
        out += [f"{r['env']} {r['controller']} {r['torque_hold']}: {e}" for e in r["errors"][:1]]
    if check_memory:
        for w, m in enumerate(report["memory"]):
            growth = m["rss_end"] / m["rss_start"] - 1.0
            if growth >= MAX_MEMORY_GROWTH:
                out.append(f"worker {w}: RSS grew by {100 * growth:.1f} %")
    if report["log_written"]:
        out.append(f"MuJoCo wrote {LOG_FILE}")
    return out


def format_report(report: dict[str, Any]) -> str:
    rows = [(r["env"].removeprefix("drrac_gym/")
             + (f" ×{r['num_envs']} batched" if r["num_envs"] else ""),
             r["controller"], r["torque_hold"], *(f"{r[k]:,}" for k in COUNTS))
            for r in report["results"]]
    rows.append(("total", "", "", *(f"{v:,}" for v in totals(report).values())))
    headers = ("env", "controller", "torque_hold", *(k.replace("_", " ") for k in COUNTS))
    mem = [(w, f"{m['rss_start'] / 2**20:.1f}", f"{m['rss_end'] / 2**20:.1f}",
            f"{100 * (m['rss_end'] / m['rss_start'] - 1):+.2f} %")
           for w, m in enumerate(report["memory"])]
    return "\n\n".join([
        tabulate(rows, headers=headers, disable_numparse=True, colalign=("left",) * 3
                 + ("right",) * len(COUNTS)),
        tabulate(mem, headers=("worker", "RSS start (MiB)", "RSS end (MiB)", "growth")),
        (f"{totals(report)['steps']:,} steps in {report['seconds']:.0f} s; "
         f"MUJOCO_LOG.TXT written: {'yes' if report['log_written'] else 'no'}"),
    ])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000, help="total env steps")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    report = soak(args.steps, args.workers, args.seed, progress=True)
    print(format_report(report))
    failed = problems(report)
    print("\n".join(["", "FAIL:", *failed] if failed else ["", "PASS"]))
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
