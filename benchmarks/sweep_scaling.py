"""Wall time of one sweep on a local Ray instance with 1 and with 2 workers, in the same run.

    python benchmarks/sweep_scaling.py [--seeds 4] [--timesteps 2e4] [--eval-episodes 20]

The same runs (TwoLink-v1 × {darac, drrac} × PPO × seeds, no baselines) into two fresh folders,
each sweep timed from the command's start to its last file (Ray's start and the statistics
included). Prints both wall times, their ratio (2 workers ÷ 1) and whether the two
``aggregate.json`` are identical. Run it alone: the two cores are the measurement.
"""

from __future__ import annotations

import argparse
import filecmp
import os
import sys
import tempfile
import time

from drrac_gym.cli import main


def timed_sweep(out: str, workers: int, args: argparse.Namespace) -> float:
    start = time.perf_counter()
    code = main(["sweep", "--env", "TwoLink-v1", "--controller", "darac", "drrac", "--algo", "ppo",
                 "--seeds", str(args.seeds), "--timesteps", str(args.timesteps),
                 "--eval-episodes", str(args.eval_episodes), "--baselines", "--backend", "ray",
                 "--workers", str(workers), "--quiet", "--out", out])
    if code != 0:
        sys.exit(f"sweep with {workers} worker(s) exited {code}")
    return time.perf_counter() - start


def run() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--timesteps", default="2e4")
    parser.add_argument("--eval-episodes", type=int, default=20)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        one, two = os.path.join(tmp, "one"), os.path.join(tmp, "two")
        t1 = timed_sweep(one, 1, args)
        t2 = timed_sweep(two, 2, args)
        same = filecmp.cmp(os.path.join(one, "aggregate.json"), os.path.join(two, "aggregate.json"),
                           shallow=False)
    runs = 2 * args.seeds
    print(f"{runs} PPO runs of {args.timesteps} steps, {args.eval_episodes} held-out episodes each")
    print(f"1 worker: {t1:.1f} s; 2 workers: {t2:.1f} s; ratio 2 ÷ 1: {t2 / t1:.3f}; "
          f"aggregate.json identical: {same}")


if __name__ == "__main__":
    run()
