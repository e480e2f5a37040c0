"""Learned agents for drrac-gym: Stable-Baselines3 training, hyperparameters, pretrained policies.

This folder ships in the wheel as the subpackage ``drrac_gym.agents`` (see pyproject.toml), and
an editable install (``make test``, ``pip install -e '.[train]'``) maps it there too, so
``drrac-gym train`` and ``python -m drrac_gym.agents.train`` run the same code,
:mod:`drrac_gym.agents.train`, from a checkout and from a wheel. It depends on :mod:`drrac_gym`
only; nothing in the rest of the package imports it except the ``train`` command (whose parser
takes its arguments from :mod:`drrac_gym.agents.arguments`) and the policy names of ``drrac-gym
evaluate`` and ``drrac-gym list`` (this module, which imports nothing heavy).

* ``train.py`` — PPO / SAC / TD3 on any registered env id (see its module docstring).
* ``arguments.py`` — the command-line arguments of ``drrac-gym train``.
* ``demonstrations.py`` — warm start of SAC / TD3 from a scripted baseline (``train --demo``).
* ``hyperparams/{ppo,sac,td3}.yml`` — hyperparameters in rl-zoo3's format, keyed by env id;
  :func:`hyperparams_path` gives a file's path, and the modules
  ``drrac_gym.agents.hyperparams.{ppo,sac,td3}`` hold them for rl-zoo3's ``--conf-file``.
* ``pretrained/`` — shipped policies (``NAME.zip``) with a manifest each (``NAME.json``) and
  their ``VecNormalize`` statistics; :func:`pretrained_names`, :func:`pretrained_path`,
  :func:`pretrained_manifest`. ``drrac-gym evaluate --policy pretrained:NAME`` evaluates one
  from any directory.

The files are found through :mod:`importlib.resources`, so the paths are those of the installed
package wherever it is (an installed package is a directory: the paths are real files).
"""

from __future__ import annotations

import json
from importlib import resources
from typing import Any

__all__ = ["HYPERPARAMS_DIR", "PRETRAINED_DIR", "hyperparams_path", "load_hyperparams_table",
           "pretrained_manifest", "pretrained_names", "pretrained_path"]

_FILES = resources.files(__name__)
HYPERPARAMS_DIR = str(_FILES / "hyperparams")
PRETRAINED_DIR = str(_FILES / "pretrained")


def pretrained_names() -> list[str]:
    """The names of the shipped policies (the stems of ``pretrained/*.zip``), sorted."""
    return sorted(entry.name[:-4] for entry in (_FILES / "pretrained").iterdir()
                  if entry.name.endswith(".zip"))


def pretrained_path(name: str) -> str:
    """Path of the shipped policy ``name`` (e.g. ``"sac_TwoLink-v1_darac"``); ``ValueError``
    listing the shipped ones if there is none."""
    entry = _FILES / "pretrained" / f"{name}.zip"
    if "/" in name or not entry.is_file():
        raise ValueError(
            f"no pretrained policy {name!r}; shipped: {', '.join(pretrained_names()) or 'none'}"
        )
    return str(entry)


def pretrained_manifest(name: str) -> dict[str, Any]:
    """The manifest of the shipped policy ``name``: env id and kwargs, algorithm,
    hyperparameters, seed, timesteps, wall time, git commit, command, evaluation."""
    pretrained_path(name)  # raises for an unknown name
    return json.loads((_FILES / "pretrained" / f"{name}.json").read_text())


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
    import yaml

    with open(hyperparams_path(algo)) as f:
        return yaml.safe_load(f)
