"""Where a sweep's wall and CPU go: ``run.sweep`` (what ``vehicle-sim sweep`` runs) of the
bench's 200 Exercise-4 variants on an embedded cluster of 1 and 2 workers, alternating, each
go timed by phase and its processes' CPU read.

Usage: ./vsim python benchmarks/profile_sweep.py [--cases N] [--duration S] [--rounds R]
[--workers 1,2]

Phases (wall seconds from the call of ``run.sweep``): the spec's cases and the done rows read
(``before``), the cluster started (``start``: the scheduler, the fork server importing Dask and
the engine, the workers forked and registered), each worker's first task begun and the compute
time of its tasks (Dask's task stream), the last block's rows back (``run``), the client and
cluster closed (``close``), ``results.parquet`` and ``summary.html`` written. CPU seconds per
process (psutil) over the ``run`` phase: this process by thread (the client's main thread, the
event-loop thread that runs the scheduler and the nannies), the fork server, each worker.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import psutil
from bench_sweep import _spec

from vehicle_sim.sweep import cluster, page, run, table

Marks = dict[str, float]


def _cpu_by_process() -> dict[str, float]:
    """CPU seconds (user + system) so far of this process's threads (by name) and of every
    process below it (by role: the fork server, its workers, others)."""
    me = psutil.Process()
    names = {t.native_id: t.name for t in threading.enumerate()}
    out: dict[str, float] = {}
    for t in me.threads():
        name = names.get(t.id, 'other threads')
        name = 'main: ' + ('client (main thread)' if name == 'MainThread' else name)
        out[name] = out.get(name, 0.0) + t.user_time + t.system_time
    for child in me.children(recursive=True):
        with contextlib.suppress(psutil.Error):
            role = _role(child, me.pid)
            times = child.cpu_times()
            out[role] = out.get(role, 0.0) + times.user + times.system
    return out


def _role(proc: psutil.Process, root: int) -> str:
    cmd = ' '.join(proc.cmdline())
    if 'forkserver' in cmd and proc.ppid() == root:
        return 'fork server'
    if 'resource_tracker' in cmd:
        return 'resource tracker'
    return f'worker {proc.pid}'


def _patched(marks: Marks, t0: float, tasks: list[Any], cpu: dict[str, dict[str, float]]):
    """Timing wrappers of what ``run.sweep`` calls, writing into ``marks``/``tasks``/``cpu``."""
    client_of, map_blocks, write_table, write_page = (
        cluster.dask_client, cluster.map_blocks, table.write, page.write,
    )  # fmt: skip

    @contextlib.contextmanager
    def timed_client(**kwargs: Any) -> Iterator[Any]:
        marks['before'] = time.time() - t0
        with client_of(**kwargs) as client:
            marks['start'] = time.time() - t0
            yield client
            marks['close from'] = time.time() - t0
        marks['close'] = time.time() - t0

    def timed_map(client: Any, *args: Any, **kwargs: Any) -> None:
        from dask.distributed import get_task_stream

        cpu['start'] = _cpu_by_process()
        with get_task_stream(client) as stream:
            map_blocks(client, *args, **kwargs)
        marks['run'] = time.time() - t0
        cpu['end'] = _cpu_by_process()
        tasks.extend(stream.data)

    def timed(name: str, work: Callable[..., Any]) -> Callable[..., Any]:
        def inner(*args: Any, **kwargs: Any) -> Any:
            value = work(*args, **kwargs)
            marks[name] = time.time() - t0
            return value

        return inner

    return {
        (cluster, 'dask_client'): timed_client,
        (cluster, 'map_blocks'): timed_map,
        (table, 'write'): timed('table', write_table),
        (page, 'write'): timed('page', write_page),
    }


def _go(spec: Any, workers: int, out: Path) -> tuple[Marks, list[Any], dict[str, float]]:
    marks: Marks = {}
    tasks: list[Any] = []
    cpu: dict[str, dict[str, float]] = {}
    t0 = time.time()
    patches = _patched(marks, t0, tasks, cpu)
    saved = {key: getattr(*key) for key in patches}
    try:
        for (module, name), value in patches.items():
            setattr(module, name, value)
        run.sweep(spec, out, workers=workers)
    finally:
        for (module, name), value in saved.items():
            setattr(module, name, value)
    marks['whole'] = time.time() - t0
    used = {k: cpu['end'][k] - cpu['start'].get(k, 0.0) for k in cpu['end']}
    return marks, [_task(t, t0) for t in tasks], used


def _task(info: Any, t0: float) -> tuple[str, float, float]:
    compute = [s for s in info['startstops'] if s['action'] == 'compute']
    return info['worker'], compute[0]['start'] - t0, compute[-1]['stop'] - t0


def _report(workers: int, marks: Marks, tasks: list[Any], cpu: dict[str, float]) -> None:
    print(f'--- {workers} worker(s): whole {marks["whole"]:.2f} s')
    order = ['before', 'start', 'run', 'close from', 'close', 'table', 'page']
    print('  phases [s from the call]: ' + ', '.join(f'{k} {marks[k]:.2f}' for k in order))
    per: dict[str, list[tuple[float, float]]] = {}
    for worker, start, stop in tasks:
        per.setdefault(worker, []).append((start, stop))
    for worker, spans in sorted(per.items()):
        spans.sort()
        busy = sum(b - a for a, b in spans)
        print(f'  {worker}: {len(spans)} tasks, first begun {spans[0][0]:.2f}, last done '
              f'{spans[-1][1]:.2f}, computing {busy:.2f} s, median task '
              f'{statistics.median(b - a for a, b in spans):.3f} s')  # fmt: skip
    print('  CPU over the run phase [s]: ' + ', '.join(
        f'{k} {v:.2f}' for k, v in sorted(cpu.items(), key=lambda kv: -kv[1]) if v >= 0.005
    ))  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--cases', type=int, default=200)
    parser.add_argument('--duration', type=float, default=None, help='[s] (default: 10)')
    parser.add_argument('--rounds', type=int, default=2)
    parser.add_argument('--workers', default='1,2')
    args = parser.parse_args(argv)
    spec = _spec(args.cases, args.duration)
    counts = [int(w) for w in args.workers.split(',')]
    wholes: dict[int, list[float]] = {w: [] for w in counts}
    print(f'{len(spec.cases())} cases; load average {os.getloadavg()[0]:.1f} at the start')
    for _ in range(args.rounds):
        for workers in counts:
            with tempfile.TemporaryDirectory() as tmp:
                marks, tasks, cpu = _go(spec, workers, Path(tmp) / 'out')
            wholes[workers].append(marks['whole'])
            _report(workers, marks, tasks, cpu)
    if 1 in wholes and 2 in wholes:
        ratios = [a / b for a, b in zip(wholes[1], wholes[2], strict=True)]
        print('2 workers / 1 worker, whole, per round: ' + ', '.join(f'{r:.2f}' for r in ratios))
    print(f'load average at the end: {" ".join(f"{x:.1f}" for x in os.getloadavg())}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
