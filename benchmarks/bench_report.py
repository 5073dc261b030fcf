"""The full in-process report (every default case: run, figures, analysis, page), in one
process (``--jobs 1``) and on the sweep engine (an embedded Dask cluster of N workers, its
start and close included), alternating in one run.

Usage: ./vsim python benchmarks/bench_report.py [--jobs N] [--repeat R] [--cases A,B,...]
[--base TREE]

``--base TREE`` adds a third way: the report of another source tree (e.g. a worktree of the
commit an issue was filed against), in one process, run as ``python -c`` with ``PYTHONPATH``
set to TREE (this venv's packages), so old and new code are timed in one run.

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


def _cpu_s() -> float:
    """CPU seconds (user + system) of this process and its finished children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob('*') if p.is_file()}


def _go(names: Sequence[str], jobs: int, out: Path) -> tuple[float, float]:
    cpu, wall = _cpu_s(), time.perf_counter()
    course.run_report(names, 'inprocess', out, jobs=jobs, stamp='bench')
    return time.perf_counter() - wall, _cpu_s() - cpu


_BASE_GO = (
    'import sys; from pathlib import Path; from vehicle_sim.report import course; '
    "course.run_report(sys.argv[1].split(','), 'inprocess', Path(sys.argv[2]))"
)


def _go_base(tree: Path, names: Sequence[str], out: Path) -> tuple[float, float]:
    """Wall and CPU seconds of ``tree``'s own report of ``names`` into ``out``, one process."""
    env = dict(os.environ, PYTHONPATH=str(tree.resolve()))
    cpu, wall = _cpu_s(), time.perf_counter()
    subprocess.run(
        [sys.executable, '-c', _BASE_GO, ','.join(names), str(out)],
        env=env, check=True, stdout=subprocess.DEVNULL, cwd=tree,
    )  # fmt: skip
    return time.perf_counter() - wall, _cpu_s() - cpu


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--repeat', type=int, default=1)
    parser.add_argument('--cases', help='comma-separated case names (default: the default list)')
    parser.add_argument('--base', type=Path, help='another source tree, timed in one process')
    args = parser.parse_args(argv)
    names, _ = course.select_cases(None, args.cases)
    ways = {'sequential': 1, f'Dask, {args.jobs} workers': args.jobs}
    if args.base is not None:
        ways['base, one process'] = 0
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in ways}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            pages = {}
            for name, jobs in ways.items():
                out = Path(tmp) / f'{k}-{jobs}'
                if jobs:
                    wall, cpu = _go(names, jobs, out)
                else:
                    wall, cpu = _go_base(args.base, names, out)
                times[name].append((wall, cpu))
                print(f'go {k + 1} {name:18s}: wall {wall:7.1f} s, CPU {cpu:7.1f} s', flush=True)
                if jobs:
                    pages[name] = _files(out)
            same = len({tuple(sorted(p.items())) for p in pages.values()}) == 1
            print(f'go {k + 1}: pages, figures identical: {same}', flush=True)
    print(f'{len(names)} cases, {args.repeat} alternating goes (medians):')
    medians = {}
    for name, goes in times.items():
        medians[name] = (statistics.median(w for w, _ in goes),
                         statistics.median(c for _, c in goes))  # fmt: skip
        print(f'  {name:18s}: wall {medians[name][0]:7.1f} s, CPU {medians[name][1]:7.1f} s')
    (wall_s, cpu_s), (wall_p, cpu_p) = list(medians.values())[:2]
    print(f'  sequential / Dask: wall {wall_s / wall_p:.2f}x, CPU {cpu_s / cpu_p:.2f}x')
    if args.base is not None:
        wall_b, cpu_b = medians['base, one process']
        print(f'  base / Dask: wall {wall_b / wall_p:.2f}x, CPU {cpu_b / cpu_p:.2f}x')
        print(f'  base / sequential: wall {wall_b / wall_s:.2f}x, CPU {cpu_b / cpu_s:.2f}x')
    return 0


if __name__ == '__main__':
    sys.exit(main())
