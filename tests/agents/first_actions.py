"""The first actions of each shipped policy on its first held-out episode, for a cross-machine
check that does not wait for a chaotic episode to amplify an ulp.

``python -m tests.agents.first_actions record`` writes ``tests/agents/data/first_actions.json``
from the code as it stands; ``tests/agents/test_pretrained.py`` compares within
:data:`ACTION_ATOL`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
from drrac_gym.agents import pretrained_manifest, pretrained_names, pretrained_path

from drrac_gym.evaluation.episode import make_env
from drrac_gym.evaluation.policies import make_policy

DATA = Path(__file__).parent / "data" / "first_actions.json"
STEPS = 5
#: An action is a float32 MLP output squashed into [-1, 1]: other CPUs' torch/MKL kernels move it
#: by about 1e-7; 1e-4 is a thousandth of a step of the action box's resolution that matters.
ACTION_ATOL = 1e-4


def first_actions(name: str, steps: int = STEPS) -> np.ndarray:
    """(steps, action_dim): shipped policy ``name``'s deterministic actions from the reset of its
    manifest's evaluation seed, in the env it was trained in."""
    manifest = pretrained_manifest(name)
    kwargs = {k: v for k, v in manifest["env_kwargs"].items() if k != "controller"}
    env = make_env(manifest["env_id"], kwargs, manifest["env_kwargs"]["controller"], None)
    policy = make_policy(pretrained_path(name), env, None, None)
    obs, _ = env.reset(seed=int(manifest["evaluation"]["seed"]))
    actions: list[Any] = []
    for _ in range(steps):
        action, _ = policy.predict(obs, deterministic=True)
        actions.append(np.asarray(action, dtype=float))
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    env.close()
    return np.array(actions)


if __name__ == "__main__":
    if sys.argv[1:] != ["record"]:
        sys.exit("usage: python -m tests.agents.first_actions record")
    DATA.parent.mkdir(exist_ok=True)
    DATA.write_text(json.dumps({n: first_actions(n).tolist() for n in pretrained_names()},
                               indent=1) + "\n")
    print(f"wrote {DATA}")
