"""The ``type=`` of the ``drrac-gym`` commands' arguments, over the library's own checks
(:mod:`drrac_gym.validation`), so that a bad value stops the parser before any work, as one line
naming the flag and what is allowed::

    drrac-gym train: error: argument --n-envs: must be an integer >= 1, got 0

Output locations are checked the same way: an ``--out`` folder must not be a file and must be
creatable (nothing is left behind by the check), an output file's folder likewise.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from typing import Any

from drrac_gym import validation as check
from drrac_gym.errors import DrracGymError
from drrac_gym.evaluation.config import check_env_id

__all__ = ["OneLineErrorParser", "env_id", "frequency", "non_negative_float", "non_negative_int", "one_of", "output_file",
           "output_folder", "positive_float", "positive_int", "verbosity"]

class OneLineErrorParser(argparse.ArgumentParser):
    """Reports a usage error as one line on stderr (exit code 2), without the usage block."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")

    def parse_known_args(self, args=None, namespace=None):  # type: ignore[override]
        namespace, extras = super().parse_known_args(args, namespace)
        if extras:
            self.error(f"unrecognized arguments: {' '.join(extras)}")
        return namespace, extras


#: The name the checks are called with; the parser puts the flag in front of the message instead.
_NAME = "value"


def _integer(text: str) -> int:
    """``"12"``, ``"1e5"``, ``"2.0"`` -> int; ``ValueError`` for anything that is not a whole
    number."""
    try:
        return int(text)
    except ValueError:
        value = float(text)
        if not value.is_integer():
            raise ValueError(text) from None
        return int(value)


def _typed(check_value: Callable[[str, Any], Any], parse: Callable[[str], Any],
           what: str) -> Callable[[str], Any]:
    """An argparse type: ``parse`` the text, then ``check_value`` it; either failing is an
    ``argparse.ArgumentTypeError`` saying what is allowed (``what``)."""

    def convert(text: str) -> Any:
        try:
            value = parse(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}") from None
        try:
            return check_value(_NAME, value)
        except DrracGymError as err:
            raise argparse.ArgumentTypeError(str(err).removeprefix(f"{_NAME} ")) from None

    convert.__name__ = what
    return convert


positive_int = _typed(check.positive_int, _integer, "an integer >= 1")
non_negative_int = _typed(check.non_negative_int, _integer, "an integer >= 0")
frequency = _typed(check.frequency, _integer, "an integer >= 0 (0: none)")
positive_float = _typed(check.positive, float, "a finite number > 0")
non_negative_float = _typed(lambda name, v: check.positive(name, v, allow_zero=True), float,
                            "a finite number >= 0")
verbosity = _typed(lambda name, v: check.integer_in(name, v, 0, 2), _integer,
                   "an integer in [0, 2]")


def one_of(kind: str, allowed: tuple[str, ...]) -> Callable[[str], str]:
    """An argparse type: ``text``, lower-cased, if it is one of ``allowed`` (an unknown ``kind``
    otherwise)."""

    def convert(text: str) -> str:
        if text.lower() not in allowed:
            raise argparse.ArgumentTypeError(
                f"unknown {kind} {text!r}; allowed: {', '.join(allowed)}")
        return text.lower()

    convert.__name__ = kind
    return convert


def env_id(text: str) -> str:
    """A registered drrac_gym env id (:func:`~drrac_gym.evaluation.config.check_env_id`)."""
    try:
        return check_env_id(text)
    except DrracGymError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _creatable_folder(text: str) -> None:
    """``ArgumentTypeError`` unless the folder ``text`` exists or can be made; a folder made to
    find out is removed again."""
    path = os.path.abspath(text)
    made: list[str] = []
    head = path
    while not os.path.exists(head):
        made.append(head)
        head = os.path.dirname(head)
    if not os.path.isdir(head):
        raise argparse.ArgumentTypeError(f"cannot create {text!r}: {head!r} is a file")
    if not made:
        if not os.access(path, os.W_OK | os.X_OK):
            raise argparse.ArgumentTypeError(f"cannot write in {text!r} (permission denied)")
        return
    try:
        os.makedirs(path)
    except OSError as err:
        raise argparse.ArgumentTypeError(f"cannot create {text!r} ({err.strerror})") from None
    finally:
        for folder in made:
            try:
                os.rmdir(folder)
            except OSError:
                break


def output_folder(text: str) -> str:
    """An output folder: an existing folder or one that can be made (not a file)."""
    if os.path.exists(text) and not os.path.isdir(text):
        raise argparse.ArgumentTypeError(f"{text!r} is a file, not a folder")
    _creatable_folder(text)
    return text


def output_file(text: str) -> str:
    """An output file: not a folder, in a folder that exists or can be made."""
    if os.path.isdir(text):
        raise argparse.ArgumentTypeError(f"{text!r} is a folder, not a file")
    _creatable_folder(os.path.dirname(text) or ".")
    return text
