"""Run the course cases and write one HTML report with figures and a generated discussion.

Examples:
  vehicle-sim report                                    # every case through the node graph
  vehicle-sim report --engine inprocess --out /tmp/rep  # same numbers, no ROS, much faster
  vehicle-sim report --only exercise,drag
  vehicle-sim report --cases ex4_braking,ex4_rwd_3000 --engine inprocess
  vehicle-sim report --engine inprocess --jobs 1           # in this process, the same page
  vehicle-sim report --engine inprocess --scheduler tcp://127.0.0.1:8786   # on a Dask cluster

Each case is recorded to OUT/bags/<case> (graph engine), plotted to OUT/<case>/*.png and
discussed in OUT/report.html. In-process cases run on the sweep engine (Dask distributed: an
embedded cluster of one worker per core), their results in the cases' order. Cases of the
default lists that are not shipped are skipped with a note; a case named with --cases must
exist.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from vehicle_sim.errors import ScenarioError
from vehicle_sim.report.choices import DEFAULT_GROUPS, ENGINES, GROUPS

from .checks import add_cluster_options, output_path

DEFAULT_OUT = Path('out') / 'report'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the report options to ``parser``."""
    parser.add_argument(
        '--out',
        type=output_path,
        default=DEFAULT_OUT,
        help=f'output directory (default: {DEFAULT_OUT})',
    )
    parser.add_argument(
        '--engine',
        choices=ENGINES,
        default='graph',
        help='graph: each case through the ROS 2 node graph, recorded to a bag '
        '(default); inprocess: the same step function without ROS',
    )
    parser.add_argument(
        '--only',
        metavar='GROUP,...',
        help=f'comma-separated groups among {", ".join(GROUPS)} '
        f'(default: {",".join(DEFAULT_GROUPS)})',
    )
    parser.add_argument(
        '--cases',
        metavar='NAME,...',
        help='comma-separated scenario names instead of the default lists',
    )
    add_cluster_options(parser, '--engine inprocess, the cases')


def main(args: argparse.Namespace) -> int:
    """Run, analyse and plot every selected case, then write OUT/report.html."""
    from vehicle_sim.report import course

    names, skipped = course.select_cases(args.only, args.cases)
    if skipped:
        print(
            f'report: {len(skipped)} default cases not shipped, skipped: {", ".join(skipped)}',
            file=sys.stderr,
        )
    if not names:
        raise ScenarioError('report: no case to run (none of the selected scenarios is shipped)')
    start = time.monotonic()

    def progress(index: int, name: str, wall_s: float) -> None:
        print(
            f'[{index}/{len(names)}] {name}: {wall_s:.1f} s wall ({args.engine})',
            file=sys.stderr,
            flush=True,
        )

    path = course.run_report(
        names, args.engine, args.out, skipped, on_case=progress, jobs=args.jobs,
        scheduler=args.scheduler,
    )  # fmt: skip
    print(f'report: {path} ({len(names)} cases, {time.monotonic() - start:.1f} s)')
    return 0
