"""Paired evaluation of policies × controllers, and the ``drrac-gym evaluate`` command's logic.

Design: for every controller and every policy, episode i starts from ``reset(seed=seed + i)``, so
start state and goal are the same across the whole comparison (paired design). Each episode runs
under :class:`~drrac_gym.wrappers.EpisodeMetrics` to its end (the env's ``TimeLimit``, or
``max_episode_steps``) with deterministic actions. Policies are the scripted baselines
(:data:`drrac_gym.baselines.BASELINES`: ``goal``, ``projected``, ``detour``), the shipped policies
(``pretrained:NAME``) or Stable-Baselines3 models saved as ``.zip`` (algorithm read from the file,
given by ``--algo``, or by an ``ALGO:`` prefix such as ``sac:runs/model.zip``), each optionally
named by ``LABEL=...`` (:mod:`~drrac_gym.evaluation.policies`). A model trained under
``VecNormalize`` is evaluated on normalised observations when its statistics lie beside it as
``<stem>_vecnormalize.pkl`` (what ``drrac-gym train`` writes), and in the env it was trained in:
the env kwargs its manifest records are applied (:func:`apply_policy_env_kwargs`), and a
conflicting ``--env-kwargs`` value is refused naming the kwarg.

Episodes are independent tasks; with ``workers > 1`` they run in a ``spawn`` process pool and
are collected in task order, so the results are bitwise identical for any number of workers
(each env is fully re-seeded at reset; torch runs with one thread when an SB3 model is used).

Outputs (:func:`~drrac_gym.evaluation.report.write_outputs`): ``episodes.csv`` (one row per episode: env, controller, policy,
episode, seed, goal components, reachable, optimal_distance, every metric of
:data:`drrac_gym.metrics.METRIC_NAMES`, return, steps), ``summary.csv`` / ``summary.json``
(per controller × policy × metric: n, mean, std, 95 % Student-t interval; and the paired
differences policy − reference policy per controller, same statistics) and ``summary.md`` (the
table printed in the terminal). Missing values (e.g. ``settling_time`` of an episode that never
settles) are left out of a statistic, and its ``n`` says how many remained; booleans count as 0/1.

Modules: :mod:`~drrac_gym.evaluation.config` (:class:`EvalConfig` and its checks),
:mod:`~drrac_gym.evaluation.policies` (baselines and SB3 models), :mod:`~drrac_gym.evaluation.episode`
(one episode), :mod:`~drrac_gym.evaluation.runner` (all of a config's episodes, videos),
:mod:`~drrac_gym.evaluation.log` (``episodes.csv`` as it grows; ``--resume``),
:mod:`~drrac_gym.evaluation.shipped` (the index of the shipped policies' manifests),
:mod:`~drrac_gym.evaluation.stats`, :mod:`~drrac_gym.evaluation.report` (files and tables) and
:mod:`~drrac_gym.evaluation.command` (``drrac-gym evaluate``). Everything public is importable from
``drrac_gym.evaluation`` itself.
"""

from drrac_gym.evaluation.command import run_cli
from drrac_gym.evaluation.config import (
    EvalConfig,
    EvaluationError,
    apply_policy_env_kwargs,
    check_env_id,
    parse_env_kwargs,
    trained_env_id,
    validate_config,
)
from drrac_gym.evaluation.episode import run_episode
from drrac_gym.evaluation.policies import (
    ALGOS,
    NormalizedPolicy,
    PolicySource,
    detect_algo,
    policy_label,
    resolve_policy,
    split_policy_spec,
    vecnormalize_path,
)
from drrac_gym.evaluation.report import TABLE_METRICS, format_table, markdown_report, write_outputs
from drrac_gym.evaluation.runner import available_cores, evaluate, record_episodes
from drrac_gym.evaluation.shipped import ShippedPolicy, shipped_policies, shipped_policy
from drrac_gym.evaluation.stats import SUMMARY_METRICS, summarize, t_quantile_975

__all__ = [
    "ALGOS",
    "SUMMARY_METRICS",
    "TABLE_METRICS",
    "EvalConfig",
    "EvaluationError",
    "NormalizedPolicy",
    "PolicySource",
    "ShippedPolicy",
    "apply_policy_env_kwargs",
    "available_cores",
    "check_env_id",
    "detect_algo",
    "evaluate",
    "format_table",
    "markdown_report",
    "parse_env_kwargs",
    "policy_label",
    "record_episodes",
    "resolve_policy",
    "run_cli",
    "run_episode",
    "shipped_policies",
    "shipped_policy",
    "split_policy_spec",
    "summarize",
    "t_quantile_975",
    "trained_env_id",
    "validate_config",
    "vecnormalize_path",
    "write_outputs",
]
