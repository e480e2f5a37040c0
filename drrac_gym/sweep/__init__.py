"""Sweeps of training runs: many seeds × envs × controllers × algorithms, locally or on Ray,
compared with the best scripted baseline by paired differences, with rliable statistics as the
secondary summaries (``drrac-gym sweep``).

Every (env, controller, algorithm, seed) is one run of the ``drrac-gym train`` code (PPO on the
batched vector env, SAC / TD3 on one env) followed by an evaluation of its final model on the
held-out reset seeds ``eval_seed … eval_seed + E − 1``; the scripted baselines are evaluated once
per (env, controller) on the same seeds. Each run has its own folder under ``DIR/runs``; a
finished run is skipped when the sweep is run again, a failed one is recorded with its error and
run again next time. Then ``runs.csv``, ``aggregate.json``, ``improvement.json``,
``paired.json``, ``aggregate.md`` and the figures are regenerated from the runs folder.

Modules, one job each: :mod:`~drrac_gym.sweep.spec` (what runs, and where its files go),
:mod:`~drrac_gym.sweep.run` (one run, a pure function), :mod:`~drrac_gym.sweep.backends`
(local processes, Ray), :mod:`~drrac_gym.sweep.store` (the runs folder, runs.csv),
:mod:`~drrac_gym.sweep.paired` (the paired differences and verdicts),
:mod:`~drrac_gym.sweep.stats` (rliable statistics), :mod:`~drrac_gym.sweep.tables` (their
Markdown tables and sentences), :mod:`~drrac_gym.sweep.figures`,
:mod:`~drrac_gym.sweep.report` (the output files), :mod:`~drrac_gym.sweep.publish` (the README
block, the shipped best seeds), :mod:`~drrac_gym.sweep.driver`
(:func:`sweep`) and :mod:`~drrac_gym.sweep.command` (the command line). The statistics need the
``sweep`` extra (``rliable``; ``ray`` for the Ray backend), the runs the ``train`` extra.
"""

from drrac_gym.sweep.driver import sweep, validate
from drrac_gym.sweep.report import aggregate
from drrac_gym.sweep.spec import RunSpec, SweepConfig, SweepError, expand, parse_seeds

__all__ = ["RunSpec", "SweepConfig", "SweepError", "aggregate", "expand", "parse_seeds", "sweep",
           "validate"]
