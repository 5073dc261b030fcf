"""A sweep run: its cases (those not already done in ``DIR``) over Dask, the table and the
summary page written; the library side of ``vehicle-sim sweep``."""

from __future__ import annotations

import contextlib
import functools
import sys
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from importlib.util import find_spec
from pathlib import Path
from typing import Any

from ..errors import OutputError, ParameterError
from ..graph.domain import LAUNCHER_DOMAINS
from . import cluster, worker_start
from .batch_engine import BATCH_MODULE
from .choices import BLOCK_CASES, ENGINES, RESULTS_FILE, SUMMARY_FILE, worker_modules
from .engines import OK, Block, ResultRow, run_block
from .spec import Case, SweepSpec


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did: cases in all, run now, kept from an earlier run, failed; its files."""

    cases: int
    ran: int
    kept: int
    failed: int
    results: Path
    summary: Path


def check_engine(engine: str) -> None:
    """ParameterError unless ``engine`` is known and its work is installed."""
    if engine not in ENGINES:
        raise ParameterError(f'--engine {engine!r}: must be one of {", ".join(ENGINES)}')
    if engine == 'batch' and find_spec(BATCH_MODULE) is None:
        raise ParameterError(f'--engine batch: {BATCH_MODULE} (the batch engine) is not installed')


def blocks_of(spec: SweepSpec, engine: str, todo: list[Case], domains: range) -> list[Block]:
    """The cases to run in blocks of :data:`BLOCK_CASES` (a fixed size: the blocks do not
    depend on the number of workers).

    Args:
        spec: The sweep.
        engine: The engine's name.
        todo: The cases to run, in order.
        domains: The ROS domains a graph case may reserve.

    Returns:
        The blocks."""
    size = BLOCK_CASES[engine]
    span = (domains.start, domains.stop)
    return [
        Block(engine, spec.base, tuple(todo[i : i + size]), span)
        for i in range(0, len(todo), size)
    ]


def sweep(
    spec: SweepSpec,
    out: Path,
    *,
    engine: str = 'inprocess',
    workers: int | None = None,
    scheduler: str | None = None,
    domains: range | None = None,
    task: Callable[[Block], list[ResultRow]] = run_block,
) -> SweepResult:
    """Run the sweep into ``out``: ``results.parquet`` and ``summary.html``; the cases already
    done there (same id and key) are kept, not run again. Ctrl-C writes the rows done so far
    (a rerun goes on from them), closes the cluster and raises KeyboardInterrupt.

    Args:
        spec: The checked sweep.
        out: The output folder (made if missing).
        engine: ``inprocess``, ``batch`` or ``graph``.
        workers: Worker processes of the embedded cluster (None: one per core).
        scheduler: A running Dask scheduler's address instead of an embedded cluster.
        domains: The ROS domains graph cases reserve theirs from (None: the launcher's).
        task: What a worker runs of a block (tests give another).

    Returns:
        The counts and the two files.

    Raises:
        ParameterError: The engine is unknown or not installed, or the address is none.
        OutputError: ``out`` or a file in it cannot be written.
        ClusterError: The scheduler cannot be reached or the cluster cannot start (``out``
            is left as it was)."""
    check_engine(engine)
    if scheduler is not None:
        cluster.check_address(scheduler)
    results = out / RESULTS_FILE
    with contextlib.ExitStack() as stack:
        stack.enter_context(_early_workers(engine, scheduler))
        from . import page, table  # Arrow: imported beside the fork server's imports

        cases = spec.cases()
        rows = table.done_rows(results, {c.case_id: c.key for c in cases})
        todo = [c for c in cases if c.case_id not in rows]  # the rest are kept
        if not todo:
            stack.close()  # no cluster: no fork server
        # Connect first: a cluster that cannot be had leaves ``out`` as it was.
        client = stack.enter_context(
            _client_for(todo, engine, workers=workers, scheduler=scheduler)
        )
        _make_folder(out)
        try:
            blocks = blocks_of(spec, engine, todo, domains or LAUNCHER_DOMAINS)
            _run(rows, len(cases), client, blocks, task)
        finally:
            written = table.write(results, rows.values(), spec.keys)
        drawn = _figures(written, spec, client if scheduler is None else None)
        closing = stack.pop_all()
    with _closed_beside(closing):  # the cluster's close (~0.2-1 s, mostly waiting) beside it
        summary = page.write(out / SUMMARY_FILE, written, spec, drawn)
    failed = sum(r['status'] != OK for r in rows.values())
    return SweepResult(len(cases), len(todo), len(cases) - len(todo), failed, results, summary)


@contextlib.contextmanager
def _closed_beside(stack: contextlib.ExitStack) -> Iterator[None]:
    """``stack`` closed in a thread while the context's body runs; the end of the context
    waits for it and raises its error, unless the body raised one (that one goes on)."""
    errors: list[BaseException] = []

    def close() -> None:
        try:
            stack.close()
        except BaseException as err:  # raised in the caller's thread, below
            errors.append(err)

    thread = threading.Thread(target=close, name='sweep-close')
    thread.start()
    try:
        yield
    finally:
        thread.join()
    if errors:
        raise errors[0]


def _figures(written: Any, spec: SweepSpec, client: Any) -> list[tuple[str, str]] | None:
    """The summary page's figures drawn as tasks on the embedded cluster of ``client``, one per
    figure (split over its workers: about 0.9 CPU-s each), or None (drawn here, by
    :func:`page.write`) without one. The workers are this machine's, with this process's
    matplotlib: the PNGs are those this process draws. A worker lost: drawn here."""
    from . import page

    if client is None:
        return None
    try:
        return page.figures(written, spec, functools.partial(cluster.ordered_results, client))
    except cluster.ClusterError:
        return None


def _early_workers(engine: str, scheduler: str | None) -> contextlib.AbstractContextManager[None]:
    """The embedded cluster's fork server, started now (its imports beside this process's
    reading of the cases and the done rows), when there will be one; stopped at the end of the
    context unless a cluster took it over (:func:`cluster.dask_client` stops it as it ends)."""
    return worker_start.fork_server_for(scheduler, worker_modules(engine))


def _client_for(
    todo: list[Case], engine: str, *, workers: int | None, scheduler: str | None
) -> contextlib.AbstractContextManager[Any]:
    """A :func:`cluster.dask_client` (its workers preloading ``engine``'s module) when there are
    cases ``todo``, else a context of None."""
    if not todo:
        return contextlib.nullcontext(None)
    return cluster.dask_client(
        workers=workers, scheduler=scheduler, preload=worker_modules(engine)
    )


def _make_folder(out: Path) -> None:
    """Make the output folder ``out`` (and its parents) unless it exists.

    Raises:
        OutputError: It cannot be made."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(f'{out}: cannot create the output folder: {err}') from err


def _run(
    rows: dict[int, ResultRow],
    total: int,
    client: Any,
    blocks: list[Block],
    task: Callable[[Block], list[ResultRow]],
) -> None:
    """Run the blocks (if any) on ``client``'s cluster, each finished block's rows put into
    ``rows``, with a progress bar of ``total`` cases."""
    bar = cluster.ProgressBar(total)
    try:
        if blocks:
            todo = sum(len(b.cases) for b in blocks)
            print(f'sweep: {todo} of {total} cases to run ({blocks[0].engine})', file=sys.stderr)
            _map(rows, bar, client, blocks, task)
    finally:
        bar.done()


def _map(
    rows: dict[int, ResultRow],
    bar: cluster.ProgressBar,
    client: Any,
    blocks: list[Block],
    task: Callable[[Block], list[ResultRow]],
) -> None:
    """Run the blocks on ``client``'s cluster, each finished block's rows put into ``rows``."""
    failed = [sum(r['status'] != OK for r in rows.values())]

    def add(new: list[ResultRow]) -> None:
        for r in new:
            rows[r['case_id']] = r
            failed[0] += r['status'] != OK
        bar.update(len(rows), failed[0])

    bar.update(len(rows), failed[0])
    cluster.map_blocks(client, blocks, add, task)
