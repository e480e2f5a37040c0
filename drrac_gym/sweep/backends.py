"""Where the runs of a sweep execute. Both backends call :func:`drrac_gym.sweep.run.execute` on
each :class:`~drrac_gym.sweep.spec.RunSpec` and hand every payload, as it arrives, to a callback
in this process (which stores it), so a run's result is the same whichever backend ran it.

* :func:`run_local` — in this process one after the other (``workers == 1``), or in up to
  ``workers`` ``spawn`` processes at once, one fresh process per run (a run that crashes its
  process is recorded as failed; the others go on).
* :func:`run_ray` — each run a Ray task with ``num_cpus=1``: on a local Ray instance started for
  the sweep (``ray.init(num_cpus=workers or the cores here)``), on the instance this process
  already has (``ray.init`` called before, e.g. by a test), or on the cluster at ``address``
  (``ray start --head`` on one machine, ``ray start --address=HEAD:6379`` on the others; every
  node needs drrac-gym with the ``train`` and ``sweep`` extras). ``workers`` then caps the runs
  in flight (None: as many as the cluster has CPUs for).
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection, wait
from typing import Any

from drrac_gym.errors import MissingExtraError
from drrac_gym.sweep.run import execute, failed_payload
from drrac_gym.sweep.spec import RunSpec, SweepError

__all__ = ["BACKENDS", "run_local", "run_ray"]

#: Receives each run's spec and payload as the run ends (in this process).
OnDone = Callable[[RunSpec, dict[str, Any]], None]
BACKENDS = ("local", "ray")


def _child(spec: RunSpec, conn: Connection) -> None:
    conn.send(execute(spec))
    conn.close()


def run_local(specs: Sequence[RunSpec], on_done: OnDone, workers: int = 1) -> None:
    """Run ``specs`` here (``workers == 1``) or in up to ``workers`` spawned processes."""
    if workers <= 1:
        for spec in specs:
            on_done(spec, execute(spec))
        return
    ctx = mp.get_context("spawn")
    queue = list(specs)
    running: dict[Connection, tuple[RunSpec, Any]] = {}
    try:
        while queue or running:
            while queue and len(running) < workers:
                spec = queue.pop(0)
                reader, writer = ctx.Pipe(duplex=False)
                process = ctx.Process(target=_child, args=(spec, writer), daemon=True)
                process.start()
                writer.close()
                running[reader] = (spec, process)
            for reader in wait(list(running)):
                spec, process = running.pop(reader)
                try:
                    payload = reader.recv()
                except EOFError:
                    process.join()
                    payload = failed_payload(
                        spec, f"worker process died (exit code {process.exitcode})")
                reader.close()
                process.join()
                on_done(spec, payload)
    finally:
        for _, process in running.values():
            process.terminate()
            process.join()


def require_ray() -> Any:
    """The ``ray`` module; :class:`~drrac_gym.errors.MissingExtraError` naming the ``sweep``
    extra if it is not installed."""
    try:
        import ray
    except ImportError as err:
        raise MissingExtraError("sweep", "--backend ray", err.name) from None
    return ray


def run_ray(specs: Sequence[RunSpec], on_done: OnDone, workers: int | None = None,
            address: str | None = None, num_cpus: int | None = None) -> None:
    """Run ``specs`` as Ray tasks of one CPU each (see the module docstring). A local instance
    started here gets ``num_cpus`` CPUs (None: ``workers``, else Ray's count) and is shut down
    at the end; an instance already initialised is used as it is."""
    ray = require_ray()
    started = not ray.is_initialized()
    if started:
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address is not None:
            kwargs["address"] = address
        elif (num_cpus or workers) is not None:
            kwargs["num_cpus"] = num_cpus or workers
        try:
            ray.init(**kwargs)
        except Exception as err:  # noqa: BLE001 (ConnectionError, RuntimeError, ValueError ...)
            where = f"the Ray cluster at {address!r}" if address else "a local Ray instance"
            raise SweepError(f"cannot start or join {where}: "
                             f"{' '.join(str(err).split())[:300]}") from None
    task = ray.remote(num_cpus=1, max_retries=0)(execute)
    queue, pending = list(specs), {}
    limit = workers or len(queue) or 1
    try:
        while queue or pending:
            while queue and len(pending) < limit:
                spec = queue.pop(0)
                pending[task.remote(spec)] = spec
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                spec = pending.pop(ref)
                try:
                    payload = ray.get(ref)
                except Exception as err:  # noqa: BLE001 (a lost task is a failed run)
                    payload = failed_payload(spec, f"Ray: {type(err).__name__}: "
                                             f"{' '.join(str(err).split())[:500]}")
                on_done(spec, payload)
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()
