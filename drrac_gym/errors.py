"""The package's exceptions: one root, :class:`DrracGymError`.

Each also derives from the built-in exception a caller would expect (``ValueError`` for a bad
value, ``TypeError`` for a wrong kind of value or an unknown keyword), so
``except ValueError`` keeps working and ``except DrracGymError`` catches only this package's own
errors.
"""

from __future__ import annotations

__all__ = ["ArgumentTypeError", "DrracGymError", "EvaluationError", "InvalidArgumentError",
           "MissingExtraError", "RenderingUnavailableError", "UnknownArgumentError",
           "without_gymnasium_suffix"]

#: What ``gymnasium.make`` appends to a ``TypeError`` of an env's constructor (it re-raises it as
#: ``type(e)(f"{e}{_GYMNASIUM_SUFFIX}{id} with kwargs (...)")``).
_GYMNASIUM_SUFFIX = " was raised from the environment creator for "


def without_gymnasium_suffix(message: str) -> str:
    """``message`` without the sentence ``gymnasium.make`` appends to a constructor's
    ``TypeError`` (our messages already name the parameter)."""
    return message.split(_GYMNASIUM_SUFFIX, 1)[0]


class DrracGymError(Exception):
    """Root of every exception raised by drrac_gym itself."""


class InvalidArgumentError(DrracGymError, ValueError):
    """A parameter, option or input has a value outside what is allowed; the message names it."""


class _OwnTypeError(DrracGymError, TypeError):
    """A ``TypeError`` whose message stays as written when ``gymnasium.make`` re-raises it."""

    def __init__(self, message: str = "") -> None:
        super().__init__(without_gymnasium_suffix(message))


class ArgumentTypeError(_OwnTypeError):
    """A parameter has the wrong kind of value (a string for a number, a float for a flag)."""


class UnknownArgumentError(_OwnTypeError):
    """A keyword argument that the callee does not take; the message names it and the allowed."""


class RenderingUnavailableError(DrracGymError, RuntimeError):
    """Rendering cannot work in this process (no display for ``render_mode="human"``, or no
    headless OpenGL backend); the message says what to install or set."""


class EvaluationError(InvalidArgumentError):
    """Bad input to an evaluation (``drrac-gym evaluate``): one line naming it and what is allowed."""


#: The extras that bring torch: PyTorch's CPU build first, which the extra then leaves in place
#: (on Linux, plain ``pip install`` takes PyPI's build, which bundles CUDA: several GB).
_CPU_FIRST = {extra: " (without a GPU, first: pip install torch --index-url "
                     "https://download.pytorch.org/whl/cpu)" for extra in ("train", "sweep")}


class MissingExtraError(DrracGymError, ImportError):
    """An optional dependency of ``what`` is not installed: the message names the extra that
    brings it and the ``pip install`` to run."""

    def __init__(self, extra: str, what: str, module: str | None = None) -> None:
        missing = f" ({module} is not installed)" if module else ""
        super().__init__(f"{what} needs the {extra!r} extra{missing}: "
                         f"pip install 'drrac-gym[{extra}]'{_CPU_FIRST.get(extra, '')}")
        self.extra, self.module = extra, module
