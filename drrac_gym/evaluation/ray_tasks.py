"""Ray as a backend of many independent tasks (``drrac-gym evaluate --backend ray``, and the runs
of ``drrac-gym sweep --backend ray``): a session on a local instance or a cluster, and tasks of
one CPU each whose results come back to this process as they finish.

A local instance (no ``address``) is started for the session with ``num_cpus`` CPUs (None: all)
and shut down at its end; an instance this process has already initialised is used as it is;
``address`` joins a running cluster (``ray start --head`` on one machine, ``ray start
--address=HEAD:6379`` on the others; every node needs the same drrac-gym with the ``sweep``
extra, and the files the tasks read at the same paths).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from drrac_gym.errors import InvalidArgumentError, MissingExtraError

__all__ = ["ray_map", "ray_session", "require_ray"]


def require_ray(what: str = "--backend ray") -> Any:
    """The ``ray`` module; :class:`~drrac_gym.errors.MissingExtraError` naming the ``sweep``
    extra if it is not installed."""
    try:
        import ray  # the 'sweep' extra
    except ImportError as err:
        raise MissingExtraError("sweep", what, err.name) from None
    return ray


@contextmanager
def ray_session(address: str | None = None, num_cpus: int | None = None) -> Iterator[Any]:
    """A Ray session (see the module docstring); yields the ``ray`` module.
    :class:`~drrac_gym.errors.InvalidArgumentError` (one line) if Ray cannot start or join."""
    ray = require_ray()
    started = not ray.is_initialized()
    if started:
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address is not None:
            kwargs["address"] = address
        elif num_cpus is not None:
            kwargs["num_cpus"] = num_cpus
        try:
            ray.init(**kwargs)
        except Exception as err:  # noqa: BLE001 (ConnectionError, RuntimeError, ValueError ...)
            where = f"the Ray cluster at {address!r}" if address else "a local Ray instance"
            raise InvalidArgumentError(f"cannot start or join {where}: "
                                       f"{' '.join(str(err).split())[:300]}") from None
    try:
        yield ray
    finally:
        if started:
            ray.shutdown()


def ray_map(function: Callable[[Any], Any], items: Sequence[Any],
            on_result: Callable[[Any, Any, BaseException | None], None],
            in_flight: int | None = None) -> None:
    """Run ``function(item)`` for every item as a Ray task of one CPU (no retries), at most
    ``in_flight`` at once (None: all submitted, Ray queues them), in the current Ray session;
    ``on_result(item, result, error)`` is called here as each finishes (``error``: what
    ``ray.get`` raised, e.g. a crashed worker, else None)."""
    ray = require_ray()
    task = ray.remote(num_cpus=1, max_retries=0)(function)
    queue, pending = list(items), {}
    limit = in_flight or len(queue) or 1
    try:
        while queue or pending:
            while queue and len(pending) < limit:
                item = queue.pop(0)
                pending[task.remote(item)] = item
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                item = pending.pop(ref)
                try:
                    result, error = ray.get(ref), None
                except Exception as err:  # noqa: BLE001 (a lost task is reported, not raised)
                    result, error = None, err
                on_result(item, result, error)
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
