"""An ordered map of work items on the sweep engine (:mod:`vehicle_sim.sweep.cluster`): each item
a Dask task (an embedded ``LocalCluster`` of one worker process per core by default, or a
running scheduler), the results back in the items' order. One worker and no scheduler: in
this process, no cluster.

:func:`vehicle_sim.report.course.run_report` submits its cases and group summaries through
:func:`vehicle_sim.sweep.cluster.task_graph` instead, so that a case's series stay on its
worker; it takes its worker count from here.

Leaving the map (at the end, on a case's error or Ctrl-C) closes the client and the embedded
cluster, whose worker processes end with it: no process outlives the report.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from vehicle_sim.sweep import cluster
from vehicle_sim.sweep.cluster import worker_count as worker_count


def ordered_map(
    work: Callable[[Any], Any],
    items: Sequence[Any],
    workers: int,
    *,
    scheduler: str | None = None,
) -> Iterator[Any]:
    """``work(item)`` of every item, in the items' order: in this process for one worker and no
    ``scheduler``, else on Dask (``workers`` processes of an embedded cluster, or the running
    ``scheduler``'s workers; ``work`` a module-level function, items and results picklable). A
    task's exception is raised here, and the tasks not done are cancelled.

    Args:
        work: What to do with one item.
        items: The items.
        workers: Worker processes of the embedded cluster (1: none, in this process).
        scheduler: A running Dask scheduler's address instead (``tcp://HOST:PORT``).

    Yields:
        Each item's result, in order, as soon as it and those before it are done.

    Raises:
        ClusterError: The cluster cannot start, the scheduler cannot be reached, or a worker
            died running an item."""
    with cluster.ordered_mapper(workers=workers, scheduler=scheduler) as mapped:
        yield from mapped(work, items)
