"""A sweep of 200 Exercise-4 variants (ex4_step_steer_small, 10 chassis masses x 20 front
frictions, 10 s each), five ways in one run: sequential scalar (the in-process engine's blocks
in this process), the batch engine (in this process, one core; skipped with a note while
``vehicle_sim.physics.batch`` is not installed), an embedded ``LocalCluster`` of 1 and of 2
workers, and an external scheduler with 2 worker processes this script starts on loopback.

Usage: ./vsim python benchmarks/bench_sweep.py [--cases N] [--duration S] [--methods M,...]

``--methods``: the embedded cluster's worker start methods (default: the shipped one,
``cluster.START_METHOD``; e.g. ``forkserver,spawn``), the 1- and 2-worker ways each (a fork
server preloads the in-process engine, as ``sweep`` does).

Prints cases per second of each way: over the whole run (cluster start-up included) and from
the first case done to the last (the steady rate), then 2 workers / 1 worker. Every way's
table must equal the sequential one (checked).
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from importlib.util import find_spec
from pathlib import Path
from typing import Any

from vehicle_sim.sweep import cluster, table
from vehicle_sim.sweep.batch_engine import BATCH_MODULE
from vehicle_sim.sweep.choices import ENGINES
from vehicle_sim.sweep.engines import ResultRow, run_block
from vehicle_sim.sweep.run import blocks_of
from vehicle_sim.sweep.spec import SweepSpec, parse_spec

MASSES = [1100.0 + 50.0 * i for i in range(10)]
FRICTIONS = [0.6 + 0.025 * i for i in range(20)]


def _spec(cases: int, duration: float | None) -> SweepSpec:
    grid: dict[str, list[float]] = {'chassis.mass': MASSES, 'front_tyre.brush.mu': FRICTIONS}
    if duration is not None:
        grid['duration'] = [duration]
    spec = parse_spec({'scenario': 'ex4_step_steer_small', 'grid': grid}, 'bench', Path('.'))
    return spec if cases >= 200 else _first(spec, cases)


def _first(spec: SweepSpec, cases: int) -> SweepSpec:
    """The spec with the grid cut to about ``cases`` cases (frictions cut)."""
    grid = list(spec.grid)
    grid[1] = (grid[1][0], grid[1][1][: max(1, cases // len(MASSES))])
    return SweepSpec(spec.base, tuple(grid), spec.samples, spec.source)


Timed = tuple[float, float, list[ResultRow]]  # whole [s], first to last [s], rows


def _here(spec: SweepSpec, engine: str) -> Timed:
    start = time.perf_counter()
    rows: list[ResultRow] = []
    first = None
    for block in blocks_of(spec, engine, spec.cases(), range(0)):
        rows += run_block(block)
        first = first or time.perf_counter()
    end = time.perf_counter()
    return end - start, end - (first or end), rows


def _on_cluster(spec: SweepSpec, client_of: Callable[[], Any]) -> Timed:
    start = time.perf_counter()
    rows: list[ResultRow] = []
    stamps: list[float] = []

    def add(new: list[ResultRow]) -> None:
        rows.extend(new)
        stamps.append(time.perf_counter())

    with client_of() as client:
        cluster.map_blocks(client, blocks_of(spec, 'inprocess', spec.cases(), range(0)), add)
    # the steady rate over the cases after the first
    steady = (stamps[-1] - stamps[0]) * len(rows) / max(1, len(rows) - 1)
    return time.perf_counter() - start, steady, rows


@contextmanager
def _external(folder: Path) -> Iterator[str]:
    """A `dask scheduler` and a `dask worker` of 2 processes on loopback; its address."""
    info = folder / 'scheduler.json'
    common = ['--no-dashboard', '--host', '127.0.0.1']
    procs = [
        subprocess.Popen([sys.executable, '-m', 'distributed.cli.dask_scheduler', *common,
                          '--port', '0', '--scheduler-file', str(info)],
                         stderr=subprocess.DEVNULL),
        subprocess.Popen([sys.executable, '-m', 'distributed.cli.dask_worker', *common,
                          '--scheduler-file', str(info), '--nworkers', '2', '--nthreads', '1'],
                         stderr=subprocess.DEVNULL),
    ]  # fmt: skip
    try:
        from dask.distributed import Client

        with Client(scheduler_file=str(info), timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
            yield client.scheduler.address
    finally:
        for proc in reversed(procs):
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=60)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--cases', type=int, default=200)
    parser.add_argument('--duration', type=float, default=None, help='[s] (default: 10)')
    parser.add_argument('--methods', default=cluster.START_METHOD)
    args = parser.parse_args(argv)
    spec = _spec(args.cases, args.duration)
    n = len(spec.cases())
    results: dict[str, Timed] = {'sequential scalar': _here(spec, 'inprocess')}
    if find_spec(BATCH_MODULE) is not None:
        results['batch engine (1 core)'] = _here(spec, 'batch')
    else:
        print(f'batch engine: skipped, {BATCH_MODULE} is not installed (the hook: _here(spec, '
              "'batch'))")  # fmt: skip
    methods = args.methods.split(',')
    for method in methods:
        for workers in (1, 2):
            results[f'LocalCluster, {workers} worker(s), {method}'] = _on_cluster(
                spec, lambda w=workers, m=method: cluster.dask_client(
                    workers=w, preload=[ENGINES['inprocess']], method=m)
            )  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp, _external(Path(tmp)) as address:
        results['external scheduler, 2 workers'] = _on_cluster(
            spec, lambda: cluster.dask_client(scheduler=address)
        )
    reference = table.to_table(results['sequential scalar'][2], spec.keys)
    print(f'{n} cases of {spec.base.source}')
    print(f'{"way":34s} {"whole [cases/s]":>16s} {"steady [cases/s]":>17s}  same table')
    for name, (whole, steady, rows) in results.items():
        same = table.to_table(rows, spec.keys).equals(reference)
        print(f'{name:34s} {n / whole:16.2f} {n / steady:17.2f}  {same}')
    for method in methods:
        one = results[f'LocalCluster, 1 worker(s), {method}']
        two = results[f'LocalCluster, 2 worker(s), {method}']
        print(f'2 workers / 1 worker, {method}: {one[0] / two[0]:.2f} whole, '
              f'{one[1] / two[1]:.2f} steady')  # fmt: skip
    print(f'load average at the end: {" ".join(f"{x:.1f}" for x in os.getloadavg())}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
