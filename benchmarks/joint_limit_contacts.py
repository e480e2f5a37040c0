"""Which PUMA joints reach their limits in a ``drrac-gym evaluate`` run, and on what kind of goal.

    drrac-gym evaluate --env drrac_gym/Puma560Position-v1 --controller drrac darac \\
        --policy goal --episodes 1000 --seed 5000 --workers 2 --out out/pos_v1
    python benchmarks/joint_limit_contacts.py out/pos_v1 [POLICY]

Re-runs every episode of ``episodes.csv`` (of ``POLICY``, default ``goal``) with
``joint_limit_hits`` > 0 in the run's env (``summary.json``'s config) and reads
``info["ticks"]["joint_limit"]``. Per controller it counts the episodes by the joint that touched a
limit first and by the goal's kind (reachable, inside the d3 cylinder about joint 1, beyond the
outer shell), and splits every episode of the run by two properties of its start and goal (no
simulation): whether the straight segment from the start's wrist centre to the goal passes closer
than d3 to the joint-1 axis (``goal`` drives the wrist centre along it, through the shoulder
singularity), and, for a goal beyond the shell, how far joint 2 is from its limits at the goal's
nearest point on the shell (where the stretched arm ends), on the start's IK branch.
"""

from __future__ import annotations

import csv
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np

#: Joint-2 margin bins (deg) at the nearest point on the outer shell.
MARGIN_BINS = (-np.inf, 0.0, 5.0, 10.0, 20.0, np.inf)
#: How far inside the boundary (m) its nearest point is taken (IK on it is singular).
BOUNDARY = 1e-3


def axis_distance(start: np.ndarray, goal: np.ndarray, samples: int = 401) -> float:
    """The least distance (m) from the joint-1 axis (z) of the segment start → goal."""
    t = np.linspace(0.0, 1.0, samples)[:, None]
    seg = start + t * (goal - start)
    return float(np.min(np.hypot(seg[:, 0], seg[:, 1])))


def goal_kind(goal: np.ndarray, reachable: bool) -> str:
    """``reachable``, ``cylinder`` (closer than d3 to the joint-1 axis) or ``beyond shell``."""
    from drrac_gym.robots.puma560 import D3

    if reachable:
        return "reachable"
    return "cylinder" if np.hypot(goal[0], goal[1]) < D3 else "beyond shell"


def shell_margin_joint2(q0: np.ndarray, goal: np.ndarray) -> float | None:
    """Joint 2's distance (deg) to its nearer limit at the goal's nearest point on the outer shell,
    on q0's IK branch (None if the goal is not beyond the shell)."""
    from drrac_gym.robots import puma560 as kin
    from drrac_gym.robots.puma560 import QLIM, branch_of, nearest_turn

    ws = kin.Puma560WristWorkspace()
    if ws.contains(goal) or np.hypot(goal[0], goal[1]) < ws.d3:
        return None
    q = nearest_turn(kin.ik_wrist_centre(ws.project_inside(goal, BOUNDARY), *branch_of(q0)), q0[:3])
    return float(np.rad2deg(min(q[1] - QLIM[1, 0], QLIM[1, 1] - q[1])))


def _first_contacts(env, policy, seed: int) -> dict[int, tuple[int, str]]:
    """Joint (1-based) -> (first tick, "lower"/"upper") of its limit contacts in the episode."""
    obs, _ = env.reset(seed=seed)
    flags, qpos, done = [], [], False
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        ticks = info["ticks"]
        flags.append(ticks["joint_limit"][ticks["valid"]])
        qpos.append(ticks["qpos"][ticks["valid"]])
        done = terminated or truncated
    flag, q = np.concatenate(flags), np.concatenate(qpos)
    jr = env.unwrapped.model.jnt_range
    out = {}
    for j in np.nonzero(flag.any(axis=0))[0]:
        k = int(np.argmax(flag[:, j]))
        side = "lower" if abs(q[k, j] - jr[j, 0]) < abs(q[k, j] - jr[j, 1]) else "upper"
        out[int(j) + 1] = (k, side)
    return out


def report(folder: Path, policy_name: str = "goal") -> str:
    import gymnasium as gym

    from drrac_gym.evaluation.episode import make_env
    from drrac_gym.evaluation.policies import make_policy
    from drrac_gym.robots.puma560 import D3, wrist_centre

    config = json.loads((folder / "summary.json").read_text())["config"]
    with open(folder / "episodes.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["policy"] == policy_name]
    probe = gym.make(config["env_id"], **config["env_kwargs"]).unwrapped
    lines = []
    for controller in dict.fromkeys(r["controller"] for r in rows):
        env = make_env(config["env_id"], config["env_kwargs"], controller, config["max_episode_steps"])
        policy = make_policy(policy_name, env, config["algo"], config["margin"])
        cell = [r for r in rows if r["controller"] == controller]
        first, joints, crossing, margin = Counter(), Counter(), Counter(), Counter()
        for r in cell:
            seed, reachable = int(r["seed"]), r["reachable"] == "True"
            probe.reset(seed=seed)
            q0, goal = probe.data.qpos[:6].copy(), np.asarray(probe.goal[:3], dtype=float)
            contacts = _first_contacts(env, policy, seed) if float(r["joint_limit_hits"]) > 0 else {}
            kind = goal_kind(goal, reachable)
            if contacts:
                j = min(contacts, key=lambda i: contacts[i][0])
                first[j, contacts[j][1], kind] += 1
                for i in contacts:
                    joints[i, reachable] += 1
            through = axis_distance(wrist_centre(q0[:3]), goal) < D3
            crossing[reachable, through, "joint 1" if 1 in contacts else
                     ("other" if contacts else "none")] += 1
            m2 = shell_margin_joint2(q0, goal)
            if m2 is not None:
                b = int(np.searchsorted(MARGIN_BINS, m2, side="right")) - 1
                margin[b, 2 in contacts] += 1
        env.close()
        n_hit = sum(first.values())
        lines += [(f"**{controller}** ({policy_name}): {n_hit} of {len(cell)} episodes touch a "
                  "joint limit"), "", "| first joint | side | goal | episodes |",
                  "| --- | --- | --- | --- |"]
        lines += [f"| {j} | {s} | {k} | {n} |" for (j, s, k), n in sorted(first.items())]
        lines += ["", "| joint | reachable goals | unreachable goals |", "| --- | --- | --- |"]
        lines += [f"| {j} | {joints[j, True]} | {joints[j, False]} |"
                  for j in sorted({j for j, _ in joints})]
        lines += ["", ("| goal | straight path within d3 of the joint-1 axis | episodes | "
                  "touching joint 1 | touching another joint only |"), "| --- | --- | --- | --- | --- |"]
        for reach in (True, False):
            for through in (True, False):
                n = sum(crossing[reach, through, c] for c in ("joint 1", "other", "none"))
                lines.append(f"| {'reachable' if reach else 'unreachable'} | "
                             f"{'yes' if through else 'no'} | {n} | {crossing[reach, through, 'joint 1']} "
                             f"| {crossing[reach, through, 'other']} |")
        lines += ["", ("| joint-2 margin at the shell point (deg) | beyond-shell goals | touching "
                  "joint 2 |"), "| --- | --- | --- |"]
        for b in range(len(MARGIN_BINS) - 1):
            lo, hi = MARGIN_BINS[b], MARGIN_BINS[b + 1]
            lines.append(f"| [{lo:g}, {hi:g}) | {margin[b, True] + margin[b, False]} "
                         f"| {margin[b, True]} |")
        lines.append("")
    probe.close()
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    if not argv or len(argv) > 2:
        print("usage: python benchmarks/joint_limit_contacts.py EVALUATE_OUT_DIR [POLICY]",
              file=sys.stderr)
        return 2
    folder = Path(argv[0])
    if not (folder / "episodes.csv").is_file() or not (folder / "summary.json").is_file():
        print(f"joint_limit_contacts: error: no episodes.csv and summary.json in {argv[0]!r}",
              file=sys.stderr)
        return 2
    print(report(folder, *argv[1:]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
