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

from drrac_gym.evaluation.ray_tasks import ray_map, ray_session, require_ray
from drrac_gym.sweep.run import execute, failed_payload
from drrac_gym.sweep.spec import RunSpec

__all__ = ["BACKENDS", "require_ray", "run_local", "run_ray"]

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


def run_ray(specs: Sequence[RunSpec], on_done: OnDone, workers: int | None = None,
            address: str | None = None) -> None:
    """Run ``specs`` as Ray tasks of one CPU each (see the module docstring): at most
    ``workers`` in flight; a local instance started here gets ``workers`` CPUs (None: all)."""

    def on_result(spec: RunSpec, payload: Any, error: BaseException | None) -> None:
        if error is not None:
            payload = failed_payload(spec, f"Ray: {type(error).__name__}: "
                                     f"{' '.join(str(error).split())[:500]}")
        on_done(spec, payload)

    with ray_session(address, num_cpus=workers):
        ray_map(execute, specs, on_result, in_flight=workers)
