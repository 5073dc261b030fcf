"""Sweeps on real Dask clusters: an embedded one of 1 and 2 workers, and a scheduler with two
workers started here on loopback (stopped after)."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from dask.distributed import Client

from sweep.conftest import write_spec
from sweep.test_ordered_map import _children
from vehicle_sim.errors import OutputError, ParameterError
from vehicle_sim.sweep import cluster, page, run, table
from vehicle_sim.sweep.engines import FAILED, OK, run_block
from vehicle_sim.sweep.spec import SweepSpec, load_spec

pytestmark = pytest.mark.slow


def _table(path: Path) -> pa.Table:
    return pq.read_table(path / 'results.parquet')


def _here(spec: SweepSpec) -> pa.Table:
    """The table of the sweep's blocks run in this process, no Dask."""
    blocks = run.blocks_of(spec, 'inprocess', spec.cases(), range(0))
    return table.to_table([r for block in blocks for r in run_block(block)], spec.keys)


def test_the_table_is_the_same_on_one_and_two_workers(
    tmp_path: Path, mixed_spec: SweepSpec
) -> None:
    before = _children()
    one = run.sweep(mixed_spec, tmp_path / 'one', workers=1)
    two = run.sweep(mixed_spec, tmp_path / 'two', workers=2)
    assert _children() - before == set()  # workers, fork server: closed beside the page, ended
    page = 'summary.html'
    assert (tmp_path / 'one' / page).read_bytes() == (tmp_path / 'two' / page).read_bytes()
    assert (one.cases, one.ran, one.failed) == (two.cases, two.ran, two.failed) == (6, 6, 4)
    assert _table(tmp_path / 'one').equals(_table(tmp_path / 'two'))
    assert _table(tmp_path / 'one').equals(_here(mixed_spec))
    rows = _table(tmp_path / 'one').to_pylist()
    assert [r['status'] for r in rows] == [OK, FAILED, OK, FAILED, FAILED, FAILED]
    assert (tmp_path / 'one' / 'summary.html').read_text().count('<img ') == 2


def test_the_figures_are_tasks_on_the_workers_drawing_this_processs_page(
    tmp_path: Path, mixed_spec: SweepSpec, monkeypatch: pytest.MonkeyPatch
) -> None:
    mapped: list[tuple[Callable[[Any], Any], int]] = []
    inner = cluster.ordered_results

    def spy(client: Any, work: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        mapped.append((work, len(items)))
        yield from inner(client, work, items)

    monkeypatch.setattr(cluster, 'ordered_results', spy)
    run.sweep(mixed_spec, tmp_path / 'two', workers=2)
    assert mapped == [(page.draw, 2)]  # a task per swept key's figure
    drawn_here = page.render(_table(tmp_path / 'two'), mixed_spec)
    assert (tmp_path / 'two' / 'summary.html').read_text() == drawn_here


def test_a_rerun_runs_only_the_cases_not_done(tmp_path: Path) -> None:
    out = tmp_path / 'out'
    first = load_spec(write_spec(tmp_path, {'grid': {'chassis.mass': [1200.0, 1400.0]}}))
    assert run.sweep(first, out, workers=1).ran == 2
    before = _table(out)
    again = run.sweep(first, out, workers=1)
    assert (again.ran, again.kept) == (0, 2)
    assert _table(out).equals(before)
    grown = load_spec(write_spec(tmp_path, {'grid': {'chassis.mass': [1200.0, 1400.0, 1600.0]}}))
    done = run.sweep(grown, out, workers=1)
    assert (done.ran, done.kept, done.cases) == (1, 2, 3)
    assert _table(out).equals(_here(grown))


def test_the_batch_engine_needs_the_batch_module(tmp_path: Path, mixed_spec: SweepSpec) -> None:
    if run.find_spec(run.BATCH_MODULE) is not None:
        pytest.skip('the batch engine is installed')
    with pytest.raises(ParameterError, match='is not installed'):
        run.sweep(mixed_spec, tmp_path / 'out', engine='batch')
    assert not (tmp_path / 'out').exists()


@pytest.fixture
def scheduler(tmp_path: Path) -> Iterator[str]:
    """A `dask scheduler` and `dask worker` with two worker processes on loopback; their
    address. Both are stopped (SIGTERM, then waited for) after the test."""
    info = tmp_path / 'scheduler.json'
    dask = [sys.executable, '-m', 'distributed.cli.dask_scheduler']
    common = ['--no-dashboard', '--host', '127.0.0.1']
    started = [subprocess.Popen([*dask, *common, '--port', '0', '--scheduler-file', str(info)])]
    try:
        worker = [sys.executable, '-m', 'distributed.cli.dask_worker', '--scheduler-file']
        started.append(
            subprocess.Popen(
                [
                    *worker,
                    str(info),
                    '--nworkers',
                    '2',
                    '--nthreads',
                    '1',
                    '--no-dashboard',
                    '--host',
                    '127.0.0.1',
                ]
            )  # fmt: skip
        )
        with Client(scheduler_file=str(info), timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
            address = client.scheduler.address
        yield address
    finally:
        for proc in reversed(started):
            proc.send_signal(signal.SIGTERM)
            assert proc.wait(timeout=60) is not None


def test_an_external_scheduler_gives_the_same_table(
    tmp_path: Path, mixed_spec: SweepSpec, scheduler: str
) -> None:
    assert scheduler.startswith('tcp://127.0.0.1:')
    done = run.sweep(mixed_spec, tmp_path / 'ext', scheduler=scheduler)
    assert (done.ran, done.failed) == (6, 4)
    assert _table(tmp_path / 'ext').equals(_here(mixed_spec))
    assert os.path.exists(tmp_path / 'ext' / 'summary.html')


def test_the_stack_closes_while_the_body_runs_and_the_end_waits_for_it() -> None:
    body_ran, closed = threading.Event(), threading.Event()
    seen: list[bool] = []

    def close() -> None:  # the cluster's close: it sees the body begin (no deadlock: timeout)
        seen.append(body_ran.wait(timeout=60))
        closed.set()

    stack = contextlib.ExitStack()
    stack.callback(close)
    with run._closed_beside(stack):
        body_ran.set()
    assert closed.is_set() and seen == [True]


def test_an_error_of_the_close_is_raised_after_the_body() -> None:
    def close() -> None:
        raise OutputError('close failed')

    done = []
    stack = contextlib.ExitStack()
    stack.callback(close)
    with pytest.raises(OutputError, match='^close failed$'), run._closed_beside(stack):
        done.append(True)
    assert done == [True]
    stack = contextlib.ExitStack()
    stack.callback(close)
    with pytest.raises(ParameterError, match='^the body$'), run._closed_beside(stack):
        raise ParameterError('the body')  # the body's error wins
