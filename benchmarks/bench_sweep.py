"""A sweep of 200 Exercise-4 variants (ex4_step_steer_small, 10 chassis masses x 20 front
frictions, 10 s each), five ways in one run: sequential scalar (the in-process engine's blocks
in this process), the batch engine (in this process, one core; skipped with a note while
``vehicle_sim.physics.batch`` is not installed), an embedded ``LocalCluster`` of 1 and of 2
workers, and an external scheduler with 2 worker processes this script starts on loopback.

Usage: ./vsim python benchmarks/bench_sweep.py [--cases N] [--duration S] [--rounds R]
[--methods M,...] [--base TREE]

The cluster ways are the sweep as a user waits for it: ``vehicle-sim sweep SPEC --out DIR
--workers N`` (or ``--scheduler ADDRESS``) as a fresh process, timed from its start to its
exit (the interpreter, the imports, the cluster's start and close, the table and the summary
page all in). ``--rounds``: the 1- and 2-worker ways that many times, alternating.
``--methods``: the embedded cluster's worker start methods (default: the shipped one,
``worker_start.START_METHOD``; e.g. ``forkserver,spawn``). ``--base TREE``: the same ways of
another source tree (``PYTHONPATH=TREE``, this venv), alternating with this tree's in each
round.

Prints cases per second of each way: over the whole run and from the first block's rows to the
last (the steady rate), then 2 workers / 1 worker per round. Every way's table must equal the
sequential one (checked).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from importlib.util import find_spec
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import yaml

from vehicle_sim.sweep import table, worker_start
from vehicle_sim.sweep.batch_engine import BATCH_MODULE
from vehicle_sim.sweep.engines import ResultRow, run_block
from vehicle_sim.sweep.run import blocks_of
from vehicle_sim.sweep.spec import SweepSpec, parse_spec

MASSES = [1100.0 + 50.0 * i for i in range(10)]
FRICTIONS = [0.6 + 0.025 * i for i in range(20)]


def _grid(cases: int, duration: float | None) -> dict[str, list[float]]:
    """The grid of about ``cases`` cases (frictions cut)."""
    grid = {'chassis.mass': MASSES, 'front_tyre.brush.mu': FRICTIONS[: max(1, cases // 10)]}
    if duration is not None:
        grid['duration'] = [duration]
    return grid


def _spec(cases: int, duration: float | None) -> SweepSpec:
    body = {'scenario': 'ex4_step_steer_small', 'grid': _grid(cases, duration)}
    return parse_spec(body, 'bench', Path('.'))


Timed = tuple[float, float, pa.Table]  # whole [s], first to last [s], the table


def _here(spec: SweepSpec, engine: str) -> Timed:
    start = time.perf_counter()
    rows: list[ResultRow] = []
    first = None
    for block in blocks_of(spec, engine, spec.cases(), range(0)):
        rows += run_block(block)
        first = first or time.perf_counter()
    end = time.perf_counter()
    return end - start, end - (first or end), table.to_table(rows, spec.keys)


# The child: the CLI's main, with the time each block's rows came back written to a file;
# ``cluster.map_blocks`` wrapped as the CLI imports the module (an import hook: the child
# imports no more than the CLI does before its work starts).
_CHILD = """
import importlib.util, json, sys, time
stamps = []
def patch(cluster):
    inner = cluster.map_blocks
    def timed(client, blocks, on_rows, *args, **kwargs):
        def on(rows):
            on_rows(rows)
            stamps.append(time.time())
        inner(client, blocks, on, *args, **kwargs)
    cluster.map_blocks = timed
    if sys.argv[2] != '-':
        cluster.START_METHOD = sys.argv[2]  # older trees' place of it
class Hook:
    @staticmethod
    def find_spec(name, path=None, target=None):
        if name != 'vehicle_sim.sweep.cluster':
            return None
        sys.meta_path.remove(Hook)
        spec = importlib.util.find_spec(name)
        run = spec.loader.exec_module
        def exec_module(module):
            run(module)
            patch(module)
        spec.loader.exec_module = exec_module
        return spec
sys.meta_path.insert(0, Hook)
if sys.argv[2] != '-':
    from vehicle_sim.sweep import worker_start
    worker_start.START_METHOD = sys.argv[2]
from vehicle_sim.cli.main import main
code = main(sys.argv[3:])
open(sys.argv[1], 'w').write(json.dumps(stamps))
sys.exit(code)
"""


def _cli(spec_file: Path, out: Path, where: list[str], *, tree: Path | None, method: str) -> Timed:
    """``vehicle-sim sweep`` of ``spec_file`` into ``out`` as a fresh process (``tree``: with
    that source tree first on the path); its wall from start to exit."""
    env = dict(os.environ)
    if tree is not None:
        env['PYTHONPATH'] = str(tree.resolve())
    stamps_file = out.with_suffix('.stamps')
    argv = [sys.executable, '-c', _CHILD, str(stamps_file), method, 'sweep', str(spec_file),
            '--out', str(out), *where]  # fmt: skip
    start = time.time()
    # cwd: not a source tree (``-c`` puts the current folder first on the path, before TREE)
    null = subprocess.DEVNULL
    subprocess.run(argv, env=env, check=True, cwd=out.parent, stdout=null, stderr=null)
    whole = time.time() - start
    stamps = json.loads(stamps_file.read_text())
    rows = pq.read_table(out / 'results.parquet')
    steady = (stamps[-1] - stamps[0]) * rows.num_rows / max(1, rows.num_rows - 1)
    return whole, steady, rows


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


def _cluster_ways(spec_file: Path, tmp: Path, args: argparse.Namespace) -> dict[str, list[Timed]]:
    """The embedded cluster's ways, each tree, method and worker count in turn, per round."""
    trees: dict[str, Path | None] = {'': None}
    if args.base is not None:
        trees['base '] = args.base
    results: dict[str, list[Timed]] = {}
    for r in range(args.rounds):
        for label, tree in trees.items():
            for method in args.methods.split(','):
                for workers in (1, 2):
                    name = f'{label}LocalCluster, {workers} worker(s), {method}'
                    out = tmp / f'{label.strip() or "this"}-{method}-{workers}-{r}'
                    go = _cli(spec_file, out, ['--workers', str(workers)], tree=tree,
                              method=method)  # fmt: skip
                    results.setdefault(name, []).append(go)
    return results


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--cases', type=int, default=200)
    parser.add_argument('--duration', type=float, default=None, help='[s] (default: 10)')
    parser.add_argument('--rounds', type=int, default=1)
    parser.add_argument('--methods', default=worker_start.START_METHOD)
    parser.add_argument('--base', type=Path, default=None)
    args = parser.parse_args(argv)
    spec = _spec(args.cases, args.duration)
    n = len(spec.cases())
    print(f'{n} cases; load average at the start: {_load()}', flush=True)
    results: dict[str, list[Timed]] = {'sequential scalar': [_here(spec, 'inprocess')]}
    if find_spec(BATCH_MODULE) is not None:
        results['batch engine (1 core)'] = [_here(spec, 'batch')]
    else:
        print(f'batch engine: skipped, {BATCH_MODULE} is not installed')
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        spec_file = tmp / 'bench.yaml'
        body = {'scenario': 'ex4_step_steer_small', 'grid': _grid(args.cases, args.duration)}
        spec_file.write_text(yaml.safe_dump(body, sort_keys=False))
        results.update(_cluster_ways(spec_file, tmp, args))
        with _external(tmp) as address:
            results['external scheduler, 2 workers'] = [
                _cli(spec_file, tmp / 'ext', ['--scheduler', address], tree=None, method='-')
            ]
    _print(results, n)
    return 0


def _print(results: dict[str, list[Timed]], n: int) -> None:
    reference = results['sequential scalar'][0][2]
    print(f'{"way":42s} {"whole [cases/s]":>22s} {"steady [cases/s]":>22s}  same table')
    for name, goes in results.items():
        same = all(t.equals(reference) for _, _, t in goes)
        whole = ' '.join(f'{n / w:.2f}' for w, _, _ in goes)
        steady = ' '.join(f'{n / s:.2f}' for _, s, _ in goes)
        print(f'{name:42s} {whole:>22s} {steady:>22s}  {same}')
    for name, goes in results.items():
        if ', 1 worker(s), ' in name:
            two = results[name.replace(', 1 worker(s), ', ', 2 worker(s), ')]
            whole = [a[0] / b[0] for a, b in zip(goes, two, strict=True)]
            steady = [a[1] / b[1] for a, b in zip(goes, two, strict=True)]
            print(f'2 workers / 1 worker, {name.replace(", 1 worker(s)", "")}: whole '
                  f'{" ".join(f"{x:.2f}" for x in whole)} (median {statistics.median(whole):.2f}),'
                  f' steady {" ".join(f"{x:.2f}" for x in steady)}')  # fmt: skip
    print(f'load average at the end: {_load()}')


def _load() -> str:
    return ' '.join(f'{x:.1f}' for x in os.getloadavg())


if __name__ == '__main__':
    sys.exit(main())
