"""The report's worker pool (vehicle_sim/report/pool.py): results in the items' order, however
long each takes, and a worker's error raised in the parent."""

from __future__ import annotations

import os

import pytest

from vehicle_sim.errors import ParameterError, ScenarioError
from vehicle_sim.report import pool


def _square_and_pid(value: int) -> tuple[int, int]:
    # the first items take the longest: a pool handing results back as they finish reorders
    total = sum(range((8 - value) * 200_000))
    return value * value + 0 * total, os.getpid()


def _refuse_three(value: int) -> int:
    if value == 3:
        raise ScenarioError(f'case {value}: refused')
    return value


def test_results_come_in_the_items_order_from_other_processes() -> None:
    results = list(pool.ordered_map(_square_and_pid, range(8), 2))
    assert [r for r, _ in results] == [v * v for v in range(8)]
    assert os.getpid() not in {pid for _, pid in results}


def test_one_worker_is_this_process() -> None:
    results = list(pool.ordered_map(_square_and_pid, range(3), 1))
    assert results == [(v * v, os.getpid()) for v in range(3)]


def test_a_worker_error_is_raised_here() -> None:
    with pytest.raises(ScenarioError, match=r'^case 3: refused$'):
        list(pool.ordered_map(_refuse_three, range(6), 2))


@pytest.mark.parametrize(('jobs', 'cases', 'expected'), [(1, 5, 1), (2, 5, 2), (4, 3, 3),
                                                         (2, 0, 1)])  # fmt: skip
def test_worker_count(jobs: int, cases: int, expected: int) -> None:
    assert pool.worker_count(jobs, cases) == expected


def test_zero_jobs_is_one_per_cpu() -> None:
    assert pool.worker_count(0, 1000) == (os.cpu_count() or 1)


def test_negative_jobs_are_refused() -> None:
    with pytest.raises(ParameterError, match=r'^--jobs -2: must be >= 0 \(0: one per CPU'):
        pool.worker_count(-2, 5)
