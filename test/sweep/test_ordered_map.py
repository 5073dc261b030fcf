"""The sweep engine's ordered map (vehicle_sim/sweep/cluster.py, ``ordered_mapper``, which
``dlc-sweep`` maps its runs with): results in the items' order, however long each takes, a
task's error raised in the parent as it was raised, and no process left when the map ends;
the worker count from ``--jobs``."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import pytest

from vehicle_sim.errors import ParameterError, ScenarioError
from vehicle_sim.sweep import cluster


def _ordered_map(work: Callable[[Any], Any], items: Sequence[Any], workers: int) -> Iterator[Any]:
    """``work`` of every item in order, on an ordered mapper of ``workers`` (1: this process)."""
    with cluster.ordered_mapper(workers=workers) as mapped:
        yield from mapped(work, items)


def _square_and_pid(value: int) -> tuple[int, int]:
    # the first items take the longest: a map handing results back as they finish reorders
    total = sum(range((8 - value) * 200_000))
    return value * value + 0 * total, os.getpid()


def _refuse_three(value: int) -> int:
    if value == 3:
        raise ScenarioError(f'case {value}: refused')
    return value


def _children() -> set[int]:
    """This process's descendants (from /proc: each process's parent)."""
    parents = {}
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except OSError:  # it ended while read
            continue
        parents[int(stat.parent.name)] = int(fields[1])
    found, mine = {os.getpid()}, set()
    while True:
        new = {pid for pid, parent in parents.items() if parent in found} - mine
        if not new:
            return mine
        mine |= new
        found = new


@pytest.mark.slow  # a Dask cluster of two workers starts (a few s)
def test_results_come_in_the_items_order_from_other_processes() -> None:
    before = _children()
    results = list(_ordered_map(_square_and_pid, range(8), 2))
    assert [r for r, _ in results] == [v * v for v in range(8)]
    pids = {pid for _, pid in results}
    assert os.getpid() not in pids
    assert _children() - before == set()  # the cluster's workers and nannies ended with it
    assert not any(Path(f'/proc/{pid}').exists() for pid in pids)


def test_one_worker_is_this_process() -> None:
    before = _children()
    results = list(_ordered_map(_square_and_pid, range(3), 1))
    assert results == [(v * v, os.getpid()) for v in range(3)]
    assert _children() == before


@pytest.mark.slow  # a Dask cluster of two workers starts (a few s)
def test_a_worker_error_is_raised_here_and_leaves_no_process() -> None:
    before = _children()
    with pytest.raises(ScenarioError, match=r'^case 3: refused$'):
        list(_ordered_map(_refuse_three, range(6), 2))
    assert _children() - before == set()


@pytest.mark.slow  # a Dask cluster of two workers starts (a few s)
def test_a_caller_stopping_early_closes_the_cluster() -> None:
    before = _children()
    mapped = _ordered_map(_square_and_pid, range(8), 2)
    assert next(mapped)[0] == 0
    assert len(_children() - before) >= 2  # the cluster's workers, seen while it runs
    mapped.close()  # as a report does when a case's callback raises
    assert _children() - before == set()


@pytest.mark.parametrize(('jobs', 'cases', 'expected'), [(1, 5, 1), (2, 5, 2), (4, 3, 3),
                                                         (2, 0, 1)])  # fmt: skip
def test_worker_count(jobs: int, cases: int, expected: int) -> None:
    assert cluster.worker_count(jobs, cases) == expected


@pytest.mark.parametrize('jobs', [0, None])
def test_zero_or_no_jobs_is_one_per_cpu(jobs: int | None) -> None:
    assert cluster.worker_count(jobs, 1000) == (os.cpu_count() or 1)


def test_negative_jobs_are_refused() -> None:
    with pytest.raises(ParameterError, match=r'^--jobs -2: must be >= 0 \(0: one per CPU'):
        cluster.worker_count(-2, 5)
