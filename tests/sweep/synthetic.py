"""Synthetic stored results for the statistics tests of this folder: a run's ``result.json``
payload with chosen per-episode values, and a runs folder of them."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any


def result(policy: str, values: Sequence[float], fluctuation: Sequence[float] | None = None,
           seed: int = 0, learned: bool = True, success: Sequence[bool] | None = None,
           controller: str = "darac") -> dict[str, Any]:
    """A stored result of ``len(values)`` held-out episodes (reset seeds 100, 101, …) with these
    returns, fluctuation counts (default 0) and, if given, successes; self-motion 0."""
    spec = {"env": "e", "controller": controller, "algo": policy if learned else None,
            "baseline": None if learned else policy, "seed": seed if learned else None}
    fluctuation = fluctuation if fluctuation is not None else [0.0] * len(values)
    episodes = [{"seed": 100 + i, "return": v, "fluctuation_count": f, "self_motion": 0.0}
                for i, (v, f) in enumerate(zip(values, fluctuation, strict=True))]
    for episode, s in zip(episodes, success if success is not None else [None] * len(values),
                          strict=True):
        episode["success"] = s
    return {"spec": spec, "status": "ok", "episodes": episodes}


def write_runs(out: Path, results: Sequence[dict[str, Any]]) -> None:
    """Store ``results`` as ``out/runs/<k>/result.json``, the folder :func:`~drrac_gym.sweep.
    store.collect` reads."""
    for k, r in enumerate(results):
        folder = out / "runs" / str(k)
        folder.mkdir(parents=True)
        (folder / "result.json").write_text(json.dumps(r | {"timesteps": 0, "wall_s": 1.0}))
