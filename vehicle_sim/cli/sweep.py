"""Run many variants of one scenario on Dask distributed: one table row per case.

Examples:
  vehicle-sim sweep ex4_mass_mu --out out/sweep            # the shipped example sweep
  vehicle-sim sweep my_sweep.yaml --out out/s --workers 2
  vehicle-sim sweep my_sweep.yaml --out out/s --scheduler tcp://10.0.0.5:8786
  vehicle-sim sweep my_sweep.yaml --out out/s --engine graph --domains 150:40

Writes OUT/results.parquet (a row per case: case id, the swept keys, status and error, the
metrics `analyse` prints) and OUT/summary.html. A rerun into the same OUT runs only the cases
not done there. The sweep file: docs/guide/sweep.md.
"""

from __future__ import annotations

import argparse
import atexit
import gc
import sys
from pathlib import Path

from vehicle_sim.sweep.choices import DEFAULT_ENGINE, ENGINES, worker_modules

from .checks import UsageError, output_path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the sweep options to ``parser``."""
    parser.add_argument('spec', metavar='SPEC', help='sweep file (YAML) or a shipped sweep name')
    parser.add_argument('--out', type=output_path, required=True, help='output folder')
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        '--workers',
        type=int,
        default=None,
        metavar='N',
        help='worker processes of the embedded Dask cluster (default: one per core)',
    )
    where.add_argument(
        '--scheduler',
        metavar='ADDRESS',
        default=None,
        help='a running Dask scheduler (tcp://HOST:8786) instead of the embedded cluster',
    )
    parser.add_argument(
        '--engine',
        choices=tuple(ENGINES),
        default=DEFAULT_ENGINE,
        help='how a case runs: the in-process runner, the batch engine (cases stepped '
        f'together) or a node graph per case (default: {DEFAULT_ENGINE})',
    )
    parser.add_argument(
        '--domains',
        metavar='FIRST:COUNT',
        default=None,
        help="--engine graph: the ROS domains the cases' graphs reserve theirs from "
        "(default: the launcher's, as `run` picks one)",
    )


def domain_range(text: str | None) -> range | None:
    """The ``--domains FIRST:COUNT`` range (None: not given); UsageError if it is not one."""
    if text is None:
        return None
    from vehicle_sim.graph.domain import DOMAIN_ID_MAX

    first, _, count = text.partition(':')
    if first.isdigit() and count.isdigit() and int(count) > 0:
        span = range(int(first), int(first) + int(count))
        if span.stop - 1 <= DOMAIN_ID_MAX:
            return span
    raise UsageError(
        f'--domains {text!r}: must be FIRST:COUNT, COUNT >= 1, within 0..{DOMAIN_ID_MAX}'
    )


def main(args: argparse.Namespace) -> int:
    """Run the sweep and print where its table and page are; 0 when it ran (failed cases are
    rows of the table, not a failed sweep)."""
    if args.workers is not None and args.workers < 1:
        raise UsageError(f'--workers {args.workers}: must be >= 1')
    domains = domain_range(args.domains)
    # The interpreter's exit collects none of what the sweep's imports left (NumPy, Arrow,
    # Dask: 0.2-0.6 s of the collector at the exit, after every file is written and closed).
    atexit.unregister(gc.freeze)
    atexit.register(gc.freeze)
    from vehicle_sim.sweep import worker_start

    # The fork server's imports (Dask, the engine, matplotlib: about 1 CPU-s, what the
    # workers' start waits for) begin now, beside this process's own and the sweep file's.
    with worker_start.fork_server_for(args.scheduler, worker_modules(args.engine)):
        from vehicle_sim.sweep import run, spec

        sweep = spec.load_spec(args.spec)
        done = run.sweep(
            sweep, Path(args.out), engine=args.engine, workers=args.workers,
            scheduler=args.scheduler, domains=domains,
        )  # fmt: skip
    print(
        f'{done.cases} cases: {done.ran} run, {done.kept} kept from an earlier run, '
        f'{done.failed} failed'
    )
    print(f'results in {done.results}, summary in {done.summary}')
    if done.failed:
        print(f'note: the failed cases have status and error in {done.results}', file=sys.stderr)
    return 0
