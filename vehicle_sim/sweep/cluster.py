"""Dask distributed: an embedded ``LocalCluster`` (one single-threaded worker process per core,
on loopback, no dashboard) or a running scheduler; the blocks mapped over it with a progress
line, or any items mapped over it in their order (:func:`ordered_mapper`: ``report`` and
``dlc-sweep``). Leaving the context (at the end, on an error or Ctrl-C) closes the client and
an embedded cluster, whose worker processes end with it."""

from __future__ import annotations

import contextlib
import functools
import logging
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any, Protocol, TextIO

from ..errors import ParameterError, VehicleSimError
from . import worker_start
from .engines import Block, ResultRow, lost_rows, run_block

CONNECT_TIMEOUT_S = 10.0
"""How long a ``--scheduler`` address gets to answer [s] before the sweep gives up."""
OrderedMap = Callable[[Callable[[Any], Any], Sequence[Any]], Iterator[Any]]
"""``mapped(work, items)``: ``work(item)`` of every item, yielded in the items' order."""


class ClusterError(VehicleSimError):
    """The Dask scheduler cannot be reached or the cluster cannot start (the work failed)."""


def check_address(address: str) -> None:
    """ParameterError unless ``address`` is a scheduler address Dask can connect to
    (``tcp://HOST:PORT``, or another of its schemes with a port)."""
    from distributed.comm.addressing import get_address_host_port

    try:
        get_address_host_port(address)
    except ValueError as err:
        raise ParameterError(f'--scheduler {address!r}: {err}; give tcp://HOST:PORT') from err


@contextlib.contextmanager
def dask_client(
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    preload: Sequence[str] = (),
    method: str | None = None,
) -> Iterator[Any]:
    """A Dask client: of ``scheduler`` (``tcp://HOST:PORT``) or of an embedded cluster of
    ``workers`` processes (None: one per core), started by ``method`` with the modules
    ``preload`` imported (forkserver: once, before the workers fork).

    Args:
        workers: The embedded cluster's worker processes (None: one per core).
        scheduler: A running scheduler's address instead.
        preload: Modules the workers will need (the fork server imports them).
        method: 'forkserver', 'spawn' or 'fork' (multiprocessing's start methods; None:
            :data:`.worker_start.START_METHOD`).

    Yields:
        The client.

    Raises:
        ClusterError: The scheduler cannot be reached, or the cluster cannot start."""
    with contextlib.ExitStack() as stack:
        if scheduler is None:  # the fork server's imports beside this process's of Dask
            stack.enter_context(
                worker_start.worker_start(method or worker_start.START_METHOD, preload)
            )
        from dask.distributed import Client, LocalCluster

        cluster = None
        try:
            if scheduler is not None:
                client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
            else:
                cluster = LocalCluster(
                    n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                    processes=True, host='127.0.0.1', scheduler_port=0, dashboard_address=':0',
                    silence_logs=logging.CRITICAL,
                )  # fmt: skip
                client = Client(cluster)
        except (OSError, TimeoutError, RuntimeError) as err:  # RuntimeError: no worker started
            if cluster is not None:
                cluster.close()
            raise ClusterError(_connect_failed(scheduler, err)) from err
        try:
            yield client
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
                worker_start.stop_resource_tracker()


def _connect_failed(scheduler: str | None, err: Exception) -> str:
    """The message of a cluster not had: the scheduler's address and the connect timeout, or
    the local cluster that did not start."""
    if scheduler is None:
        return f'the local cluster: cannot start the Dask scheduler and workers: {err}'
    return (
        f'--scheduler {scheduler}: no Dask scheduler answered within {CONNECT_TIMEOUT_S:g} s '
        f'(the connect timeout): {err}'
    )


class ProgressBar:
    """Cases done of all on ``stream``: a redrawn bar on a terminal, else a line every 10 %."""

    def __init__(self, total: int, stream: TextIO = sys.stderr) -> None:
        self.total, self.stream = total, stream
        self.tty = stream.isatty()
        self.start = time.monotonic()
        self.last_decile = -1

    def update(self, done: int, failed: int) -> None:
        """Show ``done`` cases finished, ``failed`` of them not ok."""
        frac = done / self.total if self.total else 1.0
        wall = time.monotonic() - self.start
        text = f'{done}/{self.total} cases ({failed} failed), {wall:.1f} s'
        if self.tty:
            bar = '#' * int(30 * frac)
            print(f'\r[{bar:<30s}] {text}', end='', file=self.stream, flush=True)
        elif int(10 * frac) > self.last_decile:
            self.last_decile = int(10 * frac)
            print(f'sweep: {text}', file=self.stream, flush=True)

    def done(self) -> None:
        """End the bar's line."""
        if self.tty:
            print(file=self.stream, flush=True)


def map_blocks(
    client: Any,
    blocks: Sequence[Block],
    on_rows: Callable[[list[ResultRow]], None],
    task: Callable[[Block], list[ResultRow]] = run_block,
) -> None:
    """Run every block on the cluster; ``on_rows`` gets each block's rows as it finishes (a
    block whose task failed as a whole, a worker that died, gives rows of lost cases).

    Args:
        client: The Dask client.
        blocks: The tasks.
        on_rows: Called with each finished block's rows, in the order they finish.
        task: What a worker runs of a block."""
    from dask.distributed import as_completed

    futures = client.map(task, blocks, pure=False)
    index = {future.key: block for future, block in zip(futures, blocks, strict=True)}
    try:
        for future in as_completed(futures):
            try:
                rows = future.result()
            except Exception as err:  # a dead worker loses its cases, not the sweep
                rows = lost_rows(index[future.key], err)
            on_rows(rows)
    finally:
        client.cancel(futures)


def worker_count(jobs: int | None, items: int) -> int:
    """The workers ``--jobs`` asks for (None or 0: one per core), at most one per item.

    Raises:
        ParameterError: ``jobs`` is negative."""
    if jobs is not None and jobs < 0:
        raise ParameterError(f'--jobs {jobs}: must be >= 0 (0: one per CPU, 1: no cluster)')
    wanted = jobs or os.cpu_count() or 1
    return max(1, min(wanted, items))


def ordered_results(
    client: Any, work: Callable[[Any], Any], items: Sequence[Any]
) -> Iterator[Any]:
    """``work(item)`` of every item as a task on ``client``'s cluster, yielded in the items'
    order as soon as each and those before it are done (``work`` a module-level function, items
    and results picklable). A task's exception is raised here, as it was raised; the tasks not
    done are cancelled when the caller stops.

    Args:
        client: The Dask client.
        work: What to do with one item.
        items: The items.

    Yields:
        Each item's result, in order.

    Raises:
        ClusterError: A worker died running an item."""
    futures = client.map(work, items, pure=False)
    try:
        for index, future in enumerate(futures):
            yield _result(future, f'item {index}')
    finally:
        client.cancel(futures)


def _result(future: Any, what: str) -> Any:
    """``future``'s result (its task's error raised); ClusterError if its worker died."""
    from distributed import KilledWorker

    try:
        return future.result()
    except KilledWorker as err:
        raise ClusterError(f'{what}: the worker running it died: {err}') from err


def _here(work: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
    return map(work, items)


@contextlib.contextmanager
def ordered_mapper(
    *, workers: int, scheduler: str | None = None, preload: Sequence[str] = ()
) -> Iterator[OrderedMap]:
    """An :data:`OrderedMap`: in this process for one worker and no ``scheduler``, else
    :func:`ordered_results` on :func:`dask_client` (``workers`` processes or ``scheduler``;
    ``preload`` the modules the workers will import), closed when the context ends.

    Args:
        workers: The embedded cluster's worker processes (1: none, this process).
        scheduler: A running scheduler's address instead.
        preload: Modules the workers will need.

    Yields:
        The map.

    Raises:
        ClusterError: The scheduler cannot be reached, or the cluster cannot start."""
    if scheduler is None and workers <= 1:
        yield _here
        return
    with dask_client(workers=workers, scheduler=scheduler, preload=preload) as client:
        yield functools.partial(ordered_results, client)


class Tasks(Protocol):
    """Tasks that may take other tasks' results as arguments (a handle, or a list of handles,
    in place of a value): :func:`task_graph`'s, on Dask or in this process."""

    def submit(self, work: Callable[..., Any], *args: Any, priority: int = 0) -> Any:
        """A handle of ``work(*args)`` (the handles among ``args`` replaced by their results).

        Args:
            work: A module-level function.
            args: Its arguments: values, handles or lists of handles.
            priority: Among ready tasks, the higher runs first.

        Returns:
            The task's handle."""

    def result(self, handle: Any) -> Any:
        """The task's result (its exception, or that of a task it needs, raised here)."""


class _Deferred:
    """A task of this process: run when its result is first asked for, kept after."""

    def __init__(self, work: Callable[..., Any], args: tuple[Any, ...]) -> None:
        self.work, self.args = work, args
        self.ran, self.value, self.error = False, None, None  # type: Any, Any, BaseException | None

    def get(self) -> Any:
        """The result (computed on the first call), or the task's exception raised again."""
        if not self.ran:
            try:
                self.value = self.work(*(_resolved(a) for a in self.args))
            except Exception as err:
                self.error = err
            self.ran, self.args = True, ()
        if self.error is not None:
            raise self.error
        return self.value


def _resolved(arg: Any) -> Any:
    if isinstance(arg, _Deferred):
        return arg.get()
    if isinstance(arg, list):
        return [_resolved(a) for a in arg]
    return arg


class _HereTasks:
    """:class:`Tasks` in this process, each run when its result (or a later task's) is asked
    for: in the order a sequential program would run them."""

    def submit(self, work: Callable[..., Any], *args: Any, priority: int = 0) -> _Deferred:
        return _Deferred(work, args)

    def result(self, handle: _Deferred) -> Any:
        return handle.get()


class _DaskTasks:
    """:class:`Tasks` on a Dask client; results stay on the workers until asked for (a task
    needing another's result gets it there, worker to worker)."""

    def __init__(self, client: Any) -> None:
        self.client, self.futures = client, []  # type: Any, list[Any]

    def submit(self, work: Callable[..., Any], *args: Any, priority: int = 0) -> Any:
        future = self.client.submit(work, *args, pure=False, priority=priority)
        self.futures.append(future)
        return future

    def result(self, handle: Any) -> Any:
        return _result(handle, handle.key)


@contextlib.contextmanager
def task_graph(
    *, workers: int, scheduler: str | None = None, preload: Sequence[str] = ()
) -> Iterator[Tasks]:
    """:class:`Tasks`: in this process for one worker and no ``scheduler``, else on
    :func:`dask_client` (``workers`` processes or ``scheduler``); the tasks not done are
    cancelled and the client closed when the context ends (``preload``: the modules the
    workers will import, :func:`dask_client`).

    Args:
        workers: The embedded cluster's worker processes (1: none, this process).
        scheduler: A running scheduler's address instead.
        preload: Modules the workers will need.

    Yields:
        The tasks.

    Raises:
        ClusterError: The scheduler cannot be reached, or the cluster cannot start."""
    if scheduler is None and workers <= 1:
        yield _HereTasks()
        return
    with dask_client(workers=workers, scheduler=scheduler, preload=preload) as client:
        tasks = _DaskTasks(client)
        try:
            yield tasks
        finally:
            client.cancel(tasks.futures)
