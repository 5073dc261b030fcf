"""How the embedded cluster's worker processes start and end: Dask's settings for them, and the
fork server they are forked from (multiprocessing's ``forkserver``: it imports Dask and the
``preload`` modules once, then forks each worker).

The server starts as early as the caller can name its modules (:func:`fork_server`, before
this process imports Dask: the two imports run on two cores side by side) and is killed at
the end, after its workers have ended (an idle server has nothing to finish; its interpreter's
own exit took about 1 s of wall on this machine, docs/BENCHMARKS.md).
"""

from __future__ import annotations

import contextlib
import os
import signal
from collections.abc import Iterator, Sequence
from typing import Any

BLAS_ENVIRON = {'MALLOC_TRIM_THRESHOLD_': 65536}
"""What the embedded cluster's nannies set in a worker's environment: Dask's default less its
``OMP_NUM_THREADS``, ``MKL_NUM_THREADS``, ``OPENBLAS_NUM_THREADS`` = 1, so a worker's BLAS
runs as this process's does (OpenBLAS on one thread or two sums in another order: the preview
driver's runs differed in the 14th digit), and a case's numbers are those of a sequential run."""

QUIET_WORKER = {
    'distributed.worker.profile.enabled': False,
    'distributed.admin.tick.interval': '1s',
    'distributed.admin.system-monitor.interval': '5s',
}
"""The workers' own threads, quieter: no statistical profiler (every 10 ms), the loop's check
every 1 s (20 ms), the system monitor every 5 s (0.5 s): beside a report's case they used
17-21 % more CPU than the task, 6 % so (docs/BENCHMARKS.md)."""


START_METHOD = 'forkserver'
"""How the embedded cluster's workers start: forked from one server that imported Dask and
the ``preload`` modules once (a spawned worker imports them all again, and the main module)."""

NO_INTERRUPT = 'vehicle_sim.sweep.no_interrupt'  # imported last: the server ignores SIGINT


def _modules(preload: Sequence[str]) -> list[str]:
    """What the fork server imports: Dask, ``preload``, the main module (multiprocessing's
    default preload; without it each worker imports the main module again) and
    :mod:`.no_interrupt` (the handlers the server has after its imports are its children's)."""
    return ['__main__', 'distributed', *preload, NO_INTERRUPT]


def start_fork_server(preload: Sequence[str]) -> None:
    """Start the fork server now (unless one runs), importing :func:`_modules` of ``preload``
    in its own process while this one goes on."""
    import multiprocessing
    from multiprocessing import forkserver

    multiprocessing.get_context('forkserver').set_forkserver_preload(_modules(preload))
    forkserver.ensure_running()


def stop_fork_server() -> None:
    """Kill the fork server, if one runs, and wait for it (its workers have ended)."""
    from multiprocessing import forkserver

    server: Any = forkserver._forkserver
    with server._lock:
        if server._forkserver_pid is not None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(server._forkserver_pid, signal.SIGTERM)
            server._stop_unlocked()


def stop_resource_tracker() -> None:
    """Stop multiprocessing's resource tracker, which the fork server or the cluster's spawned
    workers started in this process and which would otherwise outlive the sweep until this
    process ends (it starts again when something needs it)."""
    from multiprocessing import resource_tracker

    stop = getattr(resource_tracker._resource_tracker, '_stop', None)
    if stop is not None:
        stop()


@contextlib.contextmanager
def fork_server(preload: Sequence[str]) -> Iterator[None]:
    """A fork server importing ``preload`` from now until the context ends (or an embedded
    cluster inside it ends, which stops it too); the resource tracker it started is stopped
    with it."""
    start_fork_server(preload)
    try:
        yield
    finally:
        stop_fork_server()
        stop_resource_tracker()


def fork_server_for(
    scheduler: str | None, preload: Sequence[str]
) -> contextlib.AbstractContextManager[None]:
    """:func:`fork_server` of ``preload`` when an embedded cluster will fork its workers from
    one (no ``scheduler``, :data:`START_METHOD` forkserver), else a context of nothing."""
    if scheduler is not None or START_METHOD != 'forkserver':
        return contextlib.nullcontext()
    return fork_server(preload)


@contextlib.contextmanager
def worker_start(method: str, preload: Sequence[str]) -> Iterator[None]:
    """Dask's settings for the embedded cluster's workers while the context lasts (the nanny
    reads them again when it restarts a worker); a fork server started for them (or before,
    by :func:`fork_server`) is stopped at the end, as its workers are."""
    if method == 'forkserver':
        start_fork_server(preload)
    try:
        import dask
        from distributed import utils

        # distributed's own preload would import every optional package of it here first
        utils._forkserver_preload_set = True
        settings = {
            'distributed.nanny.pre-spawn-environ': BLAS_ENVIRON,
            'distributed.worker.multiprocessing-method': method,
            **QUIET_WORKER,
        }
        with dask.config.set(settings):
            yield
    finally:
        if method == 'forkserver':
            stop_fork_server()
