"""``episodes.csv`` as an evaluation runs: a row appended (and flushed) as each episode ends, so
that an interruption or a crash keeps the episodes that ran, and ``--resume`` reads them back and
runs only the others.

Beside it, ``evaluation.json`` records what the episodes are of (the config, less the episode
count and the workers, which do not change an episode): a resumed evaluation must be the same
one, with as many episodes or more.
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Collection
from typing import IO, Any

from drrac_gym.errors import EvaluationError
from drrac_gym.evaluation.config import EvalConfig
from drrac_gym.evaluation.report import csv_value
from drrac_gym.evaluation.runner import row_key

__all__ = ["EpisodeLog", "csv_field"]

EPISODES = "episodes.csv"
IDENTITY = "evaluation.json"
#: Columns that stay text when read back (a policy may be labelled ``1``).
_TEXT_COLUMNS = ("env", "controller", "policy")


def csv_field(text: str) -> Any:
    """A value of ``episodes.csv`` as it was before :func:`~drrac_gym.evaluation.report.csv_value`
    wrote it: None, a bool, an int, a float (written by ``repr``, so exactly) or the text."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            continue
    return text


def _identity(config: EvalConfig) -> dict[str, Any]:
    record = {k: v for k, v in config.record().items() if k not in ("episodes", "workers")}
    return json.loads(json.dumps(record, default=str))


class EpisodeLog:
    """``out_dir/episodes.csv`` of ``config``, appended to row by row. With ``resume``, the rows
    already there for episodes of ``config`` are :attr:`kept` (and written back first); without
    it, the file starts anew."""

    def __init__(self, out_dir: str, config: EvalConfig, resume: bool,
                 wanted: Collection[tuple[str, str, int]]) -> None:
        self.path = os.path.join(out_dir, EPISODES)
        identity_path = os.path.join(out_dir, IDENTITY)
        identity = _identity(config)
        self.kept: list[dict[str, Any]] = []
        fields: list[str] | None = None
        if resume and os.path.isfile(self.path):
            fields, self.kept = self._read(identity_path, identity, wanted)
        os.makedirs(out_dir, exist_ok=True)
        with open(identity_path, "w") as f:
            json.dump(identity, f, indent=2)
            f.write("\n")
        self._file: IO[str] = open(self.path, "w", newline="")  # noqa: SIM115 (closed by close())
        self._writer: csv.DictWriter | None = None
        if fields is not None:
            self._start(fields)
            for row in self.kept:
                self._writer.writerow({k: csv_value(row.get(k)) for k in fields})
            self._file.flush()

    def _read(self, identity_path: str, identity: dict[str, Any],
              wanted: Collection[tuple[str, str, int]]) -> tuple[list[str], list[dict[str, Any]]]:
        try:
            with open(identity_path) as f:
                recorded = json.load(f)
        except (OSError, ValueError):
            recorded = None
        if recorded != identity:
            differ = sorted(k for k in identity if not isinstance(recorded, dict)
                            or recorded.get(k) != identity[k])
            raise EvaluationError(
                f"--resume: {self.path!r} holds episodes of another evaluation (its "
                f"{', '.join(differ) or 'record'} differ): give another --out, or leave out "
                "--resume to start again"
            )
        with open(self.path, newline="") as f:
            reader = csv.DictReader(f)
            rows = [{k: v if k in _TEXT_COLUMNS else csv_field(v) for k, v in r.items()}
                    for r in reader]
            fields = list(reader.fieldnames or [])
        return fields, [r for r in rows if row_key(r) in wanted]

    def _start(self, fields: list[str]) -> None:
        self._writer = csv.DictWriter(self._file, fieldnames=fields)
        self._writer.writeheader()

    def append(self, row: dict[str, Any]) -> None:
        """Write ``row`` and flush it to the file."""
        if self._writer is None:
            self._start(list(row))
        self._writer.writerow({k: csv_value(v) for k, v in row.items()})
        self._file.flush()

    def close(self) -> None:
        self._file.close()
