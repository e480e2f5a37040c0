"""The batched env's episode traces: every sub-env's ticks of its current episode, in arrays over
the batch, and its episode metrics at the episode's end.

A step writes the tick records of all the sub-envs it stepped at once (one indexed assignment
per field, whatever N); a finished episode's trace is its sub-env's rows, read as
:class:`~drrac_gym.wrappers.EpisodeRecorder` would concatenate them from the steps'
``info["ticks"]`` (invalid ticks dropped), so its metrics are the single env's bit for bit.
Only the fields that :func:`~drrac_gym.metrics.episode_metrics` reads are kept.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from drrac_gym.control.tick_loop import TickRecords
from drrac_gym.metrics import concatenate_ticks
from drrac_gym.wrappers import EpisodeRecorder

__all__ = ["TRACE_FIELDS", "EpisodeTraces"]

#: The :class:`~drrac_gym.control.tick_loop.TickRecords` fields a trace keeps.
TRACE_FIELDS = ("time", "ee", "ee_quat", "qpos", "qvel", "sigma", "singular_speed", "v_min",
                "torque", "valid")

#: Steps of room per sub-env when the episode length is not bounded (doubled when full).
_DEFAULT_STEPS = 64


class EpisodeTraces:
    """The current episodes' ticks of ``num_envs`` sub-envs of one kind.

    Args:
        recorder: an :class:`~drrac_gym.wrappers.EpisodeRecorder` of one sub-env (all share its
            settings): it computes the metrics.
        num_envs: N.
        ticks_per_step: T, the control ticks of an env step.
        max_steps: the longest episode in steps (the time limit), or None (unbounded: the
            arrays grow as needed).
    """

    def __init__(self, recorder: EpisodeRecorder, num_envs: int, ticks_per_step: int,
                 max_steps: int | None) -> None:
        self._recorder = recorder
        self._ticks = ticks_per_step
        self._room = (max_steps or _DEFAULT_STEPS) * ticks_per_step
        self._arrays: dict[str, np.ndarray] = {}
        self._length = np.zeros(num_envs, dtype=np.int64)

    def start(self, i: int) -> None:
        """Sub-env i begins an episode."""
        self._length[i] = 0

    def add(self, rows: slice | np.ndarray, records: TickRecords) -> None:
        """One step of the sub-envs ``rows`` (a slice, or indices), whose ``records`` have one
        row each (k, T, ...)."""
        start = self._length[rows]
        if not self._arrays:
            self._allocate(records)
        elif start.max() + self._ticks > self._room:
            self._grow(int(start.max()) + self._ticks)
        if (start == start[0]).all():  # in step: one block of rows and ticks
            first = int(start[0])
            where: tuple = (rows, slice(first, first + self._ticks))
        else:
            arms = np.arange(self._length.size)[rows]
            where = (arms[:, None], start[:, None] + np.arange(self._ticks))
        for name, array in self._arrays.items():
            array[where] = getattr(records, name)
        self._length[rows] = start + self._ticks

    def compute(self, i: int, info: dict[str, Any]) -> dict[str, Any]:
        """The metrics of sub-env i's episode so far, ``info`` its last step's info."""
        n = int(self._length[i])
        fields = {name: None for name in TickRecords._fields}
        fields.update((name, array[i, :n]) for name, array in self._arrays.items())
        trace = concatenate_ticks([TickRecords(**fields).as_info()]) if n else {}
        return self._recorder.compute(info, trace)

    def _allocate(self, records: TickRecords) -> None:
        n = self._length.size
        for name in TRACE_FIELDS:
            value = getattr(records, name)
            if value is not None:
                self._arrays[name] = np.zeros((n, self._room, *value.shape[2:]), value.dtype)

    def _grow(self, needed: int) -> None:
        while self._room < needed:
            self._room *= 2
        for name, array in self._arrays.items():
            grown = np.zeros((array.shape[0], self._room, *array.shape[2:]), array.dtype)
            grown[:, : array.shape[1]] = array
            self._arrays[name] = grown
