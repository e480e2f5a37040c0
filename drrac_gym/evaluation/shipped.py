"""The policies shipped in the package, found as data: the index of the manifests
(``NAME.json`` beside each ``NAME.zip``) in the ``pretrained/`` folder of the installed
``drrac_gym.agents`` package (``agents/pretrained/`` in a checkout).

The folder is located through the import system's spec of ``drrac_gym.agents``, which does not run
that package: the evaluation reads the policies the training code wrote without depending on
the training code (which depends on the evaluation).
"""

from __future__ import annotations

import functools
import importlib.util
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from drrac_gym.errors import EvaluationError

__all__ = ["ShippedPolicy", "pretrained_folder", "shipped_policies", "shipped_policy"]

#: The package whose data holds the shipped policies.
AGENTS_PACKAGE = "drrac_gym.agents"


@dataclass(frozen=True)
class ShippedPolicy:
    """One shipped policy: its name, model file and manifest (env id and kwargs, algorithm,
    hyperparameters, seed, timesteps, provenance, evaluation)."""

    name: str
    model: str
    manifest: Mapping[str, Any]


def pretrained_folder() -> str | None:
    """The ``pretrained/`` folder of the installed ``drrac_gym.agents``, or None without it."""
    spec = importlib.util.find_spec(AGENTS_PACKAGE)
    for root in (spec.submodule_search_locations or []) if spec else []:
        folder = os.path.join(root, "pretrained")
        if os.path.isdir(folder):
            return folder
    return None


@functools.cache
def shipped_policies() -> dict[str, ShippedPolicy]:
    """The index of the shipped policies, by name (sorted): every ``NAME.zip`` with its
    ``NAME.json``."""
    folder = pretrained_folder()
    if folder is None:
        return {}
    index = {}
    for entry in sorted(os.listdir(folder)):
        stem, ext = os.path.splitext(entry)
        manifest_path = os.path.join(folder, f"{stem}.json")
        if ext == ".zip" and os.path.isfile(manifest_path):
            with open(manifest_path) as f:
                index[stem] = ShippedPolicy(stem, os.path.join(folder, entry), json.load(f))
    return index


def shipped_policy(name: str) -> ShippedPolicy:
    """The shipped policy ``name``; :class:`EvaluationError` (a ``ValueError``) listing the
    shipped ones if there is none."""
    index = shipped_policies()
    if name not in index:
        raise EvaluationError(f"no pretrained policy {name!r}; shipped: "
                              f"{', '.join(index) or 'none'} (drrac-gym list shows them)")
    return index[name]
