"""The command-line arguments of ``drrac-gym train`` and ``python -m drrac_gym.agents.train``.

Kept apart from :mod:`drrac_gym.agents.train` so that the ``drrac-gym`` command builds its
``train`` parser without importing the training code (and with it Stable-Baselines3 and torch).
"""

from __future__ import annotations

import argparse

from drrac_gym import cli_types as arg
from drrac_gym.control import LAW_NAMES

#: Algorithms ``drrac-gym train`` trains, each with ``hyperparams/<algo>.yml`` (a subset of the
#: Stable-Baselines3 algorithms a saved model may be of, :data:`drrac_gym.evaluation.ALGOS`).
TRAINABLE_ALGOS = ("ppo", "sac", "td3")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``drrac-gym train`` to ``parser``: every value is checked as it is
    parsed (:mod:`drrac_gym.cli_types`); 0 means none for every frequency."""
    parser.add_argument("--algo", default="sac", type=arg.one_of("algorithm", TRAINABLE_ALGOS),
                        help="algorithm (default sac)")
    parser.add_argument("--env", default="drrac_gym/TwoLink-v0", type=arg.env_id, help="env id")
    parser.add_argument("--controller", default="drrac", choices=LAW_NAMES,
                        help="low-level controller (default drrac)")
    parser.add_argument("--env-kwargs", nargs="*", default=[], metavar="KWARGS",
                        help="env kwargs: one JSON object, or K=V pairs (Python literals)")
    parser.add_argument("--seed", type=arg.non_negative_int, default=0, help="training seed")
    parser.add_argument("--n-envs", type=arg.positive_int, default=None,
                        help="envs stepped together (the batched vector env when > 1; default: the "
                        "yml's n_envs)")
    parser.add_argument("--timesteps", type=arg.positive_int, default=None,
                        help="total timesteps (default: the yml's n_timesteps)")
    parser.add_argument("--conf-file", default=None,
                        help="hyperparameter yml (default: agents/hyperparams/<algo>.yml)")
    parser.add_argument("--hyperparams", nargs="*", default=[], metavar="K=V",
                        help="override yml entries, e.g. learning_starts=100")
    parser.add_argument("--out", default="out/train", type=arg.output_folder,
                        help="output directory")
    parser.add_argument("--save-as", default=None, metavar="PATH.zip", type=arg.output_file,
                        help="also copy the model to PATH.zip and the manifest to PATH.json")
    parser.add_argument("--eval-freq", type=arg.frequency, default=10_000,
                        help="timesteps between evaluations (0: none)")
    parser.add_argument("--eval-episodes", type=arg.positive_int, default=20, help="episodes per evaluation")
    parser.add_argument("--eval-seed", type=arg.non_negative_int, default=100_000,
                        help="evaluation episode i uses reset seed EVAL_SEED + i")
    parser.add_argument("--final-eval-episodes", type=arg.non_negative_int, default=100,
                        help="episodes of the final evaluation in the manifest (0: none)")
    parser.add_argument("--checkpoint-freq", type=arg.frequency, default=25_000,
                        help="timesteps between checkpoints (0: none)")
    parser.add_argument("--keep", choices=("final", "best"), default="final",
                        help="the model the manifest, final evaluation and --save-as describe: "
                        "the final one or the best evaluated (best_model.zip)")
    parser.add_argument("--demo", default=None, metavar="BASELINE",
                        help="warm-start SAC / TD3 from this scripted baseline (goal, projected, "
                        "detour) or the oracle: replay prefill, behaviour cloning, critic warm-up")
    parser.add_argument("--demo-margin", type=arg.non_negative_float, default=None,
                        help="margin (m) of the projected / detour baseline (default: theirs)")
    parser.add_argument("--demo-episodes", type=arg.positive_int, default=200,
                        help="demonstration episodes in the replay buffer (default 200)")
    parser.add_argument("--demo-noise", type=arg.non_negative_float, default=0.1,
                        help="std of the Gaussian noise on the demonstrated actions (default 0.1)")
    parser.add_argument("--demo-seed", type=arg.non_negative_int, default=1_000_000,
                        help="demonstration episode i uses reset seed DEMO_SEED + i")
    parser.add_argument("--demo-cache", default=None, metavar="DIR",
                        help="keep the demonstrations in DIR and reuse them in runs with the same "
                        "demonstration arguments (default: none)")
    parser.add_argument("--bc-steps", type=arg.non_negative_int, default=3000,
                        help="behaviour-cloning minibatches of the actor (default 3000)")
    parser.add_argument("--critic-warmup-steps", type=arg.non_negative_int, default=3000,
                        help="gradient steps with the actor frozen after cloning (default 3000)")
    parser.add_argument("--bc-per-rollout", type=arg.non_negative_int, default=0,
                        help="Q-filtered behaviour-cloning steps after every rollout (default 0)")
    parser.add_argument("--max-minutes", type=arg.positive_float, default=None,
                        help="stop training after this much wall time (min)")
    parser.add_argument("--threads", type=arg.positive_int, default=1, help="torch threads")
    parser.add_argument("--vec-threads", type=arg.positive_int, default=None,
                        help="threads of the batched vector env's physics with --n-envs > 1 "
                        "(default: the cores available; the results do not depend on it)")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=True,
                        help="progress bar (tqdm + rich)")
    parser.add_argument("--verbose", type=arg.verbosity, default=0,
                        help="SB3 verbosity (0, 1, 2)")
