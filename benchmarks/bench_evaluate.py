"""Evaluation throughput (episodes/s) of ``drrac_gym.evaluation.evaluate`` with 1 and 2 workers.

    python benchmarks/bench_evaluate.py [--episodes N] [--env ID] [--workers 1 2]

Runs the same paired comparison (DARAC and DRRAC × goal, projected, detour) for each worker
count, checks the episode rows are identical, and prints a table. Wall time includes the worker
start-up (spawn), which is what a user of ``drrac-gym evaluate --workers W`` pays.
"""

from __future__ import annotations

import argparse
import os
import time

from tabulate import tabulate

from drrac_gym.evaluation import EvalConfig, evaluate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="drrac_gym/TwoLink-v0")
    parser.add_argument("--episodes", type=int, default=10, help="episodes per pair")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args()
    rows, reference = [], None
    for workers in args.workers:
        config = EvalConfig(env_id=args.env, episodes=args.episodes, workers=workers)
        start = time.perf_counter()
        result = evaluate(config)
        wall = time.perf_counter() - start
        if reference is None:
            reference = result
        same = result == reference
        steps = sum(r["steps"] for r in result)
        rows.append((workers, len(result), f"{wall:.2f}", f"{len(result) / wall:.1f}",
                     f"{steps / wall:.0f}", "yes" if same else "NO"))
    print(f"{args.env}: {len(reference)} episodes per run "
          f"(2 controllers × 3 baselines × {args.episodes}); {os.cpu_count()} CPUs")
    print(tabulate(rows, headers=("workers", "episodes", "wall (s)", "episodes/s", "env steps/s",
                                  "rows identical to first")))


if __name__ == "__main__":
    main()
