"""Learned agents for drrac-gym: Stable-Baselines3 training, hyperparameters, pretrained policies.

This folder ships in the wheel as the subpackage ``drrac_gym.agents`` (see pyproject.toml), and
an editable install (``make test``, ``pip install -e '.[train]'``) maps it there too, so
``drrac-gym train`` and ``python -m drrac_gym.agents.train`` run the same code,
:mod:`drrac_gym.agents.train`, from a checkout and from a wheel. It depends on :mod:`drrac_gym`
(the library, and the lab's evaluation); nothing in the package imports it but the ``drrac-gym``
command (whose ``train`` parser takes its arguments from :mod:`drrac_gym.agents.arguments`) and
the sweep, which trains. The evaluation finds the shipped policies as data
(:mod:`drrac_gym.evaluation.shipped`), without importing this package.

* ``train.py`` — PPO / SAC / TD3 on any registered env id (see its module docstring).
* ``arguments.py`` — the command-line arguments of ``drrac-gym train``.
* ``demonstrations.py`` — warm start of SAC / TD3 from a scripted baseline (``train --demo``).
* ``hyperparams/{ppo,sac,td3}.yml`` — hyperparameters in rl-zoo3's format, keyed by env id;
  :func:`hyperparams_path` gives a file's path, and the modules
  ``drrac_gym.agents.hyperparams.{ppo,sac,td3}`` hold them for rl-zoo3's ``--conf-file``.
* ``pretrained/`` — shipped policies (``NAME.zip``) with a manifest each (``NAME.json``) and
  their ``VecNormalize`` statistics; :func:`pretrained_names`, :func:`pretrained_path`,
  :func:`pretrained_manifest` (over :func:`drrac_gym.evaluation.shipped.shipped_policies`, the
  index of their manifests). ``drrac-gym evaluate --policy pretrained:NAME`` evaluates one
  from any directory.

The files are found through :mod:`importlib.resources`, so the paths are those of the installed
package wherever it is (an installed package is a directory: the paths are real files).
"""

from __future__ import annotations

from importlib import resources
from typing import Any

from drrac_gym.evaluation.shipped import shipped_policies, shipped_policy

__all__ = ["HYPERPARAMS_DIR", "PRETRAINED_DIR", "hyperparams_path", "load_hyperparams_table",
           "pretrained_manifest", "pretrained_names", "pretrained_path"]

_FILES = resources.files(__name__)
HYPERPARAMS_DIR = str(_FILES / "hyperparams")
PRETRAINED_DIR = str(_FILES / "pretrained")


def pretrained_names() -> list[str]:
    """The names of the shipped policies (the stems of ``pretrained/*.zip``), sorted."""
    return list(shipped_policies())


def pretrained_path(name: str) -> str:
    """Path of the shipped policy ``name`` (e.g. ``"sac_TwoLink-v1_darac"``); ``ValueError``
    listing the shipped ones if there is none."""
    return shipped_policy(name).model


def pretrained_manifest(name: str) -> dict[str, Any]:
    """The manifest of the shipped policy ``name``: env id and kwargs, algorithm,
    hyperparameters, seed, timesteps, wall time, git commit, command, evaluation."""
    return dict(shipped_policy(name).manifest)


def hyperparams_path(algo: str) -> str:
    """Path of the shipped rl-zoo3 hyperparameter file of ``algo`` (``ppo``, ``sac``, ``td3``);
    ``ValueError`` listing them if there is none."""
    entry = _FILES / "hyperparams" / f"{algo.lower()}.yml"
    if "/" in algo or not entry.is_file():
        shipped = sorted(e.name[:-4] for e in (_FILES / "hyperparams").iterdir()
                         if e.name.endswith(".yml"))
        raise ValueError(f"no hyperparameters for {algo!r}; shipped: {', '.join(shipped)}")
    return str(entry)


def load_hyperparams_table(algo: str) -> dict[str, dict[str, Any]]:
    """The whole ``hyperparams/<algo>.yml``: env id -> rl-zoo3 hyperparameters (needs PyYAML)."""
    import yaml  # the 'train' extra

    with open(hyperparams_path(algo)) as f:
        return yaml.safe_load(f)
