"""The report's cases over a pool of worker processes: each case runs, is plotted and analysed in
a worker, and the results come back in the order of the cases, so the page, its tables and
every figure are those of a sequential run (each case is a pure function of its scenario).

Workers are forked where the platform can: they start in milliseconds with the parent's modules
imported, and leave no helper process behind when the pool closes (a fork server and the
resource tracker of ``forkserver`` and ``spawn`` outlive it); elsewhere they are spawned (each
imports the package once). ``vehicle-sim report`` forks from a single thread.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from vehicle_sim.errors import ParameterError


def worker_count(jobs: int, cases: int) -> int:
    """How many workers ``jobs`` asks for (0: one per CPU), at most one per case.

    Raises:
        ParameterError: ``jobs`` is negative."""
    if jobs < 0:
        raise ParameterError(f'--jobs {jobs}: must be >= 0 (0: one per CPU, 1: no pool)')
    wanted = jobs if jobs > 0 else (os.cpu_count() or 1)
    return max(1, min(wanted, cases))


def _context() -> multiprocessing.context.BaseContext:
    fork = 'fork' in multiprocessing.get_all_start_methods()
    return multiprocessing.get_context('fork' if fork else 'spawn')


def ordered_map(work: Callable[[Any], Any], items: Sequence[Any], workers: int) -> Iterator[Any]:
    """``work(item)`` of every item, in the items' order: in this process for one worker,
    else over ``workers`` processes (``work`` a module-level function, items and results
    picklable). A worker's exception is raised here, and the cases not started are cancelled.

    Args:
        work: What to do with one item.
        items: The items.
        workers: Processes to use (1: none, in this process).

    Yields:
        Each item's result, in order, as soon as it and those before it are done."""
    if workers <= 1:
        yield from map(work, items)
        return
    with ProcessPoolExecutor(max_workers=workers, mp_context=_context()) as pool:
        futures = [pool.submit(work, item) for item in items]
        try:
            for future in futures:
                yield future.result()
        finally:
            for future in futures:
                future.cancel()
