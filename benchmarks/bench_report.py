"""The full in-process report (every default case: run, figures, analysis, page), in one
process (``--jobs 1``) and on the sweep engine (an embedded Dask cluster of N workers, its
start and close included), alternating in one run.

Usage: ./vsim python benchmarks/bench_report.py [--jobs N] [--repeat R] [--cases A,B,...]
[--base TREE] [--before TREE] [--methods M,...]

``--base TREE`` adds a way: the report of another source tree (e.g. a worktree of the commit
an issue was filed against), in one process, run as ``python -c`` with ``PYTHONPATH`` set to
TREE (this venv's packages), so old and new code are timed in one run. ``--before TREE`` the
same with TREE's default workers (one per core: on its Dask cluster, if it has one).
``--methods`` the embedded cluster's worker start methods to time (default: the shipped one,
``worker_start.START_METHOD``; e.g. ``forkserver,spawn``), a Dask way each.

Prints per go the wall seconds and the CPU seconds (this process and its workers), then the
medians and the ratio sequential / Dask. Each go writes into a fresh temporary directory,
and the pages of the two ways are compared file for file (they must be equal).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

from vehicle_sim.report import course
from vehicle_sim.sweep import worker_start


def _cpu_s() -> float:
    """CPU seconds (user + system) of this process and its finished children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob('*') if p.is_file()}


def _go(names: Sequence[str], jobs: int, out: Path, method: str) -> tuple[float, float]:
    worker_start.START_METHOD = method
    cpu, wall = _cpu_s(), time.perf_counter()
    course.run_report(names, 'inprocess', out, jobs=jobs, stamp='bench')
    return time.perf_counter() - wall, _cpu_s() - cpu


_BASE_GO = (
    'import sys; from pathlib import Path; from vehicle_sim.report import course; '
    "course.run_report(sys.argv[1].split(','), 'inprocess', Path(sys.argv[2]))"
)


def _go_base(tree: Path, names: Sequence[str], out: Path) -> tuple[float, float]:
    """Wall and CPU seconds of ``tree``'s own report of ``names`` into ``out`` (its default
    workers), as a process of its own."""
    env = dict(os.environ, PYTHONPATH=str(tree.resolve()))
    cpu, wall = _cpu_s(), time.perf_counter()
    subprocess.run(
        [sys.executable, '-c', _BASE_GO, ','.join(names), str(out)],
        env=env, check=True, stdout=subprocess.DEVNULL, cwd=tree,
    )  # fmt: skip
    return time.perf_counter() - wall, _cpu_s() - cpu


def _load() -> str:
    return ' '.join(f'{x:.1f}' for x in os.getloadavg())


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--repeat', type=int, default=1)
    parser.add_argument('--cases', help='comma-separated case names (default: the default list)')
    parser.add_argument('--base', type=Path, help='another source tree, timed in one process')
    parser.add_argument('--before', type=Path, help='another tree, on its default workers')
    parser.add_argument('--methods', default=worker_start.START_METHOD)
    args = parser.parse_args(argv)
    names, _ = course.select_cases(None, args.cases)
    # way -> (jobs, start method) here, or (0, tree) another tree's report
    ways: dict[str, tuple[int, str | Path]] = {'sequential': (1, '')}
    for method in args.methods.split(','):
        ways[f'Dask {args.jobs}w {method}'] = (args.jobs, method)
    if args.before is not None:
        ways['before, its default'] = (0, args.before)
    if args.base is not None:
        ways['base, one process'] = (0, args.base)
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in ways}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            pages = {}
            for index, (name, (jobs, how)) in enumerate(ways.items()):
                out = Path(tmp) / f'{k}-{index}'
                if jobs:
                    wall, cpu = _go(names, jobs, out, str(how))
                else:
                    wall, cpu = _go_base(Path(how), names, out)
                times[name].append((wall, cpu))
                print(f'go {k + 1} {name:22s}: wall {wall:7.1f} s, CPU {cpu:7.1f} s '
                      f'(load average {_load()})', flush=True)  # fmt: skip
                pages[name] = _files(out)
            ours = [p for name, p in pages.items() if ways[name][0]]
            same = len({tuple(sorted(p.items())) for p in ours}) == 1
            print(f'go {k + 1}: pages and figures of this tree identical: {same}', flush=True)
            for name, other in pages.items():
                if not ways[name][0]:  # its page's stamp is the time: the figures only
                    pngs = {f: b for f, b in other.items() if f.endswith('.png')}
                    same = pngs == {f: b for f, b in ours[0].items() if f.endswith('.png')}
                    print(f'go {k + 1}: figures of {name} identical: {same}', flush=True)
    print(f'{len(names)} cases, {args.repeat} alternating goes (medians):')
    medians = {}
    for name, goes in times.items():
        medians[name] = (statistics.median(w for w, _ in goes),
                         statistics.median(c for _, c in goes))  # fmt: skip
        print(f'  {name:22s}: wall {medians[name][0]:7.1f} s, CPU {medians[name][1]:7.1f} s')
    for fast in (name for name, (jobs, _) in ways.items() if jobs > 1):
        for slow in (name for name in medians if name != fast):
            print(f'  {slow} / {fast}: wall {medians[slow][0] / medians[fast][0]:.2f}x, '
                  f'CPU {medians[slow][1] / medians[fast][1]:.2f}x')  # fmt: skip
    return 0


if __name__ == '__main__':
    sys.exit(main())
