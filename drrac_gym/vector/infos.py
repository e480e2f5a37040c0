"""Vector infos in one pass: what Gymnasium's ``VectorEnv._add_info`` builds env by env.

``infos[key]`` holds each sub-env's value (an array of the first value's type or shape, an object
array otherwise, nested dicts recursively) and ``infos["_" + key]`` the mask of the sub-envs that
reported it. ``final_obs`` is always an object array.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["stack_infos"]


def stack_infos(infos: Sequence[dict[str, Any] | None]) -> dict[str, Any]:
    """The vector info of the sub-envs' ``infos`` (None for a sub-env with nothing to report)."""
    n = len(infos)
    keys: dict[str, None] = {}
    for info in infos:
        if info:
            keys.update(dict.fromkeys(info))
    everyone = all(infos)
    out: dict[str, Any] = {}
    for key in keys:
        if everyone and all(key in info for info in infos):
            indices: Sequence[int] = range(n)
            rows: Any = slice(None)  # the same rows, for a faster assignment
        else:
            indices = rows = [i for i, info in enumerate(infos) if info and key in info]
        values = [infos[i][key] for i in indices]
        first = values[0]
        if key != "final_obs" and isinstance(first, dict):
            array: Any = stack_infos([info.get(key) if info else None for info in infos])
        elif key != "final_obs" and (type(first) in (int, float, bool)
                                     or isinstance(first, np.number)):
            array = np.zeros(n, dtype=type(first))
            array[rows] = values
        elif key != "final_obs" and isinstance(first, np.ndarray):
            array = np.zeros((n, *first.shape), dtype=first.dtype)
            if isinstance(rows, slice) and all(v.shape == first.shape for v in values):
                array[...] = values
            else:
                for i, value in zip(indices, values):
                    array[i] = value
        else:
            array = np.full(n, None, dtype=object)
            for i, value in zip(indices, values):
                array[i] = value
        mask = np.zeros(n, dtype=np.bool_)
        mask[rows] = True
        out[key], out["_" + key] = array, mask
    return out
