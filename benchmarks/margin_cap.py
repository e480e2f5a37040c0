"""How far the scripted baselines' own margin caps "reachable goals within 1 cm".

    python benchmarks/margin_cap.py EVALUATE_OUT_DIR

``projected`` and ``detour`` end at the goal's nearest point ``margin`` inside the reachable set
(``drrac_gym.baselines``; the run's ``--margin``, default :data:`DEFAULT_MARGIN`). For a reachable
goal nearer the boundary than that, the end point is the goal moved inwards. Per (controller,
policy) of ``episodes.csv`` this prints: the reachable goals; those whose end point is more than
:data:`NEAR` from the goal (no run of the policy can bring them within 1 cm, the cap); the share
of reachable goals within 1 cm; and that share among the goals the cap leaves.
"""

from __future__ import annotations

import csv
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

NEAR = 0.01
POLICIES = ("projected", "detour")


def table(folder: Path) -> str:
    import gymnasium as gym

    import drrac_gym  # noqa: F401 (registers the envs)
    from drrac_gym.baselines import DEFAULT_MARGIN

    config = json.loads((folder / "summary.json").read_text())["config"]
    margin = DEFAULT_MARGIN if config.get("margin") is None else float(config["margin"])
    env = gym.make(config["env_id"], **config["env_kwargs"]).unwrapped
    workspace, p = env.workspace, env.position_dim
    env.close()
    cells: dict[tuple[str, str], list[dict[str, str]]] = defaultdict(list)
    with open(folder / "episodes.csv", newline="") as f:
        for row in csv.DictReader(f):
            if row["policy"] in POLICIES and row["reachable"] == "True":
                cells[row["controller"], row["policy"]].append(row)
    header = ("| controller | policy | reachable goals | end point > 1 cm from the goal (cap) | "
              "within 1 cm | within 1 cm, goals the cap leaves |")
    lines = [f"margin {margin:g} m", "", header, "| --- | --- | --- | --- | --- | --- |"]
    for (controller, policy), rows in cells.items():
        goals = np.array([[float(r[f"goal_{i}"]) for i in range(p)] for r in rows])
        shift = np.array([np.linalg.norm(workspace.project_inside(g, margin) - g) for g in goals])
        near = np.array([float(r["final_distance"]) < NEAR for r in rows])
        capped = shift > NEAR
        left = near[~capped].mean() if (~capped).any() else float("nan")
        lines.append(f"| {controller} | {policy} | {len(rows)} | {int(capped.sum())} | "
                     f"{100 * near.mean():.1f} % | {100 * left:.1f} % |")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python benchmarks/margin_cap.py EVALUATE_OUT_DIR", file=sys.stderr)
        return 2
    folder = Path(argv[0])
    if not (folder / "episodes.csv").is_file() or not (folder / "summary.json").is_file():
        print(f"margin_cap: error: no episodes.csv and summary.json in {argv[0]!r}", file=sys.stderr)
        return 2
    print(table(folder))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
