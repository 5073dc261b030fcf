"""Run a scenario in-process (pure Python, no ROS) and write the full time series as CSV.

Example: vehicle-sim simulate ex4_braking --csv out/ex4_braking.csv

A step that produces a NaN or infinite value stops the run with an error naming the step, the
sim time and the quantity; the CSV then holds every step before it. (Memory: below.)
"""

from __future__ import annotations

import argparse
import sys

from ..physics.step import BYTES_PER_STEP
from .checks import add_vehicle_option, output_path, writable_file


def memory_note() -> str:
    """What a run keeps per step, from the step's columns (``physics/step.py`` COLUMNS)."""
    hour_gb = BYTES_PER_STEP * 3_600_000 / 1e9  # 3600 s at 1 ms
    return (
        f'Memory: {BYTES_PER_STEP} bytes per step ({BYTES_PER_STEP // 8} float64 columns), '
        f'e.g. {hour_gb:.2f} GB for 3600 s at 1 ms.'
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the simulate options to ``parser``."""
    parser.epilog = memory_note()
    parser.add_argument(
        'scenario',
        help='shipped scenario name (see `vehicle-sim scenarios`) or path to a scenario YAML file',
    )
    parser.add_argument(
        '--csv', metavar='OUT', type=output_path, help='write one row per step to this CSV file'
    )
    add_vehicle_option(parser)


def warn_on_stderr(text: str) -> None:
    """Print ``text`` as a ``warning:`` line on stderr."""
    print(f'warning: {text}', file=sys.stderr, flush=True)


def main(args: argparse.Namespace) -> int:
    """Run the scenario in-process and print its timing and final state."""
    if args.csv:
        writable_file(args.csv, '--csv')  # before the run, not after it
    from ..inprocess import simulate_scenario
    from ..studies.results import time_to_distance

    done = simulate_scenario(args.scenario, args.vehicle, args.csv, warn=warn_on_stderr)
    scenario, wall, cols = done.scenario, done.wall_s, done.result.columns
    t100 = time_to_distance(done.result)
    reach = f'; 100 m after {t100:.3f} s' if t100 is not None else ''
    print(
        f'{scenario.name}: {scenario.duration:g} s sim in {wall:.3f} s wall '
        f'(real-time factor {scenario.duration / wall:.0f}); final u = {cols["u"][-1]:.3f} m/s, '
        f'r = {cols["r"][-1]:.4f} rad/s{reach}' + (f'; wrote {args.csv}' if args.csv else '')
    )
    return 0
