"""The ``drrac-gym`` command: ``list``, ``reproduce``, ``evaluate``, ``train`` and ``sweep``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from drrac_gym import __version__
from drrac_gym import cli_types as arg
from drrac_gym.agents import hyperparams_path
from drrac_gym.agents.arguments import TRAINABLE_ALGOS, add_arguments
from drrac_gym.agents.train import run as train
from drrac_gym.baselines import BASELINES
from drrac_gym.control import kernel
from drrac_gym.envs import ENV_SPECS
from drrac_gym.envs.arm_env import CONTROLLERS
from drrac_gym.evaluation import run_cli as evaluate
from drrac_gym.evaluation import shipped_policies
from drrac_gym.reproduce import reproduce
from drrac_gym.sweep.command import add_arguments as add_sweep_arguments
from drrac_gym.sweep.command import run_cli as sweep

#: What ``drrac-gym --help`` says first.
DESCRIPTION = ("Singularity-robust resolved-acceleration control (DARAC, DRRAC) on MuJoCo arms: "
               "list what is there, reproduce the paper, evaluate and train policies, sweep.")


def _list(args: argparse.Namespace) -> int:
    """Which path runs the control tick, the envs, controllers, scripted baselines, shipped
    policies and hyperparameter files."""
    print(f"control tick: {kernel.status()}")
    print("environments:")
    for env_id in ENV_SPECS:
        print(f"  {env_id}")
    print("controllers:")
    for name in CONTROLLERS:
        print(f"  {name}")
    print("baselines (--policy NAME):")
    for name in BASELINES:
        print(f"  {name}")
    print("pretrained policies (--policy pretrained:NAME; trained env and kwargs):")
    for name, shipped in shipped_policies().items():
        m = shipped.manifest
        kwargs = ", ".join(f"{k}={v!r}" for k, v in m["env_kwargs"].items())
        print(f"  {name}  {m['algorithm']} on {m['env_id']} ({kwargs})")
    print("hyperparameters (rl-zoo3 format; --conf-file drrac_gym.agents.hyperparams.ALGO):")
    for algo in TRAINABLE_ALGOS:
        print(f"  {algo}  {hyperparams_path(algo)}")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    return reproduce(args.out, quick=args.quick, only=args.only, video=args.video)


def _add_evaluate(sub: argparse._SubParsersAction) -> None:
    ev = sub.add_parser(
        "evaluate", help="paired comparison of policies × controllers (CSV, JSON, Markdown)",
        description="Run every policy under every controller on the same reset seeds and "
        "write episodes.csv, summary.csv, summary.json and summary.md.",
    )
    ev.__class__ = arg.OneLineErrorParser
    ev.add_argument("--env", default=None, type=arg.env_id,
                    help="env id (default: the one the learned policies were trained on, else "
                    "drrac_gym/TwoLink-v0)")
    ev.add_argument("--controller", nargs="+", default=["darac", "drrac"], metavar="NAME",
                    help="controllers (default: darac drrac)")
    ev.add_argument("--policy", nargs="+", default=["goal", "projected", "detour"],
                    metavar="POLICY", help="baselines (goal, projected, detour; detour:margin=0.003), "
                    "oracle (a reference: a per-episode search over the scripted family), "
                    "pretrained:NAME (drrac-gym list), SB3 .zip files (ALGO:PATH to give the "
                    "algorithm) or rl-zoo3 run folders; LABEL=... names one in the tables")
    ev.add_argument("--episodes", type=arg.positive_int, default=10, help="episodes per pair")
    ev.add_argument("--seed", type=arg.non_negative_int, default=0, help="episode i uses reset seed SEED + i")
    ev.add_argument("--workers", type=arg.positive_int, default=1,
                    help="worker processes (at most the CPU cores; the results do not depend on it)")
    ev.add_argument("--backend", default="local",
                    help="local (default: --workers processes) or ray (every episode a Ray task; "
                    "the results do not depend on it)")
    ev.add_argument("--address", default=None,
                    help="Ray cluster to join (with --backend ray; default: a local instance)")
    ev.add_argument("--out", default="out/evaluate", type=arg.output_folder,
                    help="output directory (episodes.csv grows as episodes finish)")
    ev.add_argument("--resume", action="store_true",
                    help="keep the episodes OUT/episodes.csv has of this evaluation and run only "
                    "the others")
    ev.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V",
                    help="env constructor kwargs (Python literals)")
    ev.add_argument("--max-episode-steps", type=arg.positive_int, default=None,
                    help="override the env's time limit (steps)")
    ev.add_argument("--algo", default=None, help="SB3 algorithm of the .zip policies")
    ev.add_argument("--margin", type=arg.non_negative_float, default=None,
                    help="boundary margin of projected/detour without a margin of their own (m, "
                    "default 0.003; per policy: detour:margin=0.003)")
    ev.add_argument("--reference", default=None,
                    help="reference policy of the paired differences (default: per controller, the "
                    "best scripted baseline: highest mean success rate, then return)")
    ev.add_argument("--no-progress", action="store_true", help="no progress bar")
    ev.add_argument("--video", type=arg.non_negative_int, default=0, metavar="N",
                    help="also write OUT/videos/<controller>-<policy>-ep<i>.mp4 of the first N "
                    "episodes of every pair (needs the 'video' extra; frame size from "
                    "--env-kwargs width=... height=...)")
    ev.set_defaults(run=evaluate)


def _add_train(sub: argparse._SubParsersAction) -> None:
    """``drrac-gym train``: :mod:`drrac_gym.agents.train` (``agents/train.py`` in a checkout;
    it imports the ``train`` extra only when it runs)."""
    tr = sub.add_parser(
        "train", help="train PPO / SAC / TD3 (Stable-Baselines3) on an env",
        description="Train with the hyperparameters of agents/hyperparams/<algo>.yml (rl-zoo3 "
        "format) and write the model, checkpoints, evaluations and a manifest.",
    )
    tr.__class__ = arg.OneLineErrorParser
    add_arguments(tr)
    tr.set_defaults(run=train)


def _add_sweep(sub: argparse._SubParsersAction) -> None:
    """``drrac-gym sweep``: :mod:`drrac_gym.sweep` (its extras are imported when it runs)."""
    sw = sub.add_parser(
        "sweep", help="train many seeds × envs × controllers × algorithms (local or Ray), "
        "evaluate on held-out seeds, rliable statistics",
        description="One training run per (env, controller, algo, seed), then its evaluation on "
        "held-out reset seeds with the scripted baselines; resumable. Writes OUT/runs/, runs.csv, "
        "aggregate.json, improvement.json, aggregate.md and figures.",
    )
    sw.__class__ = arg.OneLineErrorParser
    add_sweep_arguments(sw)
    sw.set_defaults(run=sweep)


def build_parser() -> argparse.ArgumentParser:
    parser = arg.OneLineErrorParser(prog="drrac-gym", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"drrac-gym {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the environments, controllers, baselines, pretrained "
                   "policies and hyperparameter files").set_defaults(run=_list)
    rep = sub.add_parser("reproduce", help="re-run the paper's scenarios and check its claims")
    rep.__class__ = arg.OneLineErrorParser
    rep.add_argument("--out", default="out/reproduce", type=arg.output_folder,
                     help="output directory")
    rep.add_argument("--quick", action="store_true", help="shorter runs (for tests)")
    rep.add_argument("--only", nargs="+", metavar="NAME", help="run only these scenario groups")
    rep.add_argument("--video", action="store_true",
                     help="also write OUT/videos/<scenario>.mp4, DARAC and DRRAC side by side "
                     "(needs the 'video' extra)")
    rep.set_defaults(run=_reproduce)
    _add_evaluate(sub)
    _add_train(sub)
    _add_sweep(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
