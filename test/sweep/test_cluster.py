"""Tasks on the sweep engine (vehicle_sim/sweep/cluster.py): a task taking other tasks' results
(a handle or a list of them), run in this process in the order a sequential program runs them
or on the embedded cluster, whose workers are forked from a fork server that imported the
preloaded modules, and no process left when the context ends."""

from __future__ import annotations

import os
import sys

import pytest

from sweep.test_ordered_map import _children
from vehicle_sim.errors import ScenarioError
from vehicle_sim.sweep import cluster

PRELOADED = 'vehicle_sim.report.course'  # imported by no module of this test


_SEEN: list[int] = []  # the values _square ran on, in this process


def _square(value: int) -> int:
    _SEEN.append(value)
    if value == 3:
        raise ScenarioError(f'case {value}: refused')
    return value * value


def _total(values: list[int]) -> int:
    return sum(values)


def _where() -> tuple[int, int, bool]:
    """This worker's pid, its parent's, and whether the preloaded module was imported."""
    return os.getpid(), os.getppid(), PRELOADED in sys.modules


def test_tasks_here_run_when_asked_in_the_sequential_order() -> None:
    seen = _SEEN
    seen.clear()
    with cluster.task_graph(workers=1) as tasks:
        squares = [tasks.submit(_square, v) for v in (1, 2)]
        total = tasks.submit(_total, squares)
        assert seen == []  # nothing ran yet: a sequential run's progress comes as asked
        assert tasks.result(squares[0]) == 1 and seen == [1]
        assert tasks.result(total) == 1 + 4 and seen == [1, 2]
        assert tasks.result(squares[1]) == 4 and seen == [1, 2]  # each ran once
        failed = tasks.submit(_total, [tasks.submit(_square, 3)])
        with pytest.raises(ScenarioError, match=r'^case 3: refused$'):
            tasks.result(failed)


@pytest.mark.slow  # a Dask cluster of two workers starts (a few s)
def test_tasks_on_the_cluster_take_results_on_forked_preloaded_workers() -> None:
    before = _children()
    with cluster.task_graph(workers=2, preload=[PRELOADED]) as tasks:
        squares = [tasks.submit(_square, v) for v in range(3)]
        total = tasks.submit(_total, squares, priority=-1)
        failed = tasks.submit(_total, [tasks.submit(_square, 3), squares[0]])
        where = [tasks.submit(_where, priority=v) for v in range(4)]
        assert tasks.result(total) == 0 + 1 + 4
        with pytest.raises(ScenarioError, match=r'^case 3: refused$'):
            tasks.result(failed)
        places = [tasks.result(w) for w in where]
    assert all(pid != os.getpid() for pid, _, _ in places)
    # forked from the fork server (spawned workers are this process's children), which had
    # imported the preloaded module (a spawned worker imports it only when a task needs it)
    assert os.getpid() not in {parent for _, parent, _ in places}
    assert all(preloaded for _, _, preloaded in places)
    assert _children() - before == set()  # workers, nannies and the fork server ended
