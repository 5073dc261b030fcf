"""Run a scenario in-process (pure Python, no ROS) and write the full time series as CSV.

Example: vehicle-sim simulate ex4_braking --csv out/ex4_braking.csv
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from scenario_player.scenario import load_scenario

from ..runner import run
from ..studies import time_to_distance
from .checks import UsageError, writable_file


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        'scenario',
        help='shipped scenario name (see `vehicle-sim scenarios`) or path to a scenario YAML file',
    )
    parser.add_argument(
        '--csv', metavar='OUT', type=Path, help='write one row per step to this CSV file'
    )
    parser.add_argument(
        '--vehicle',
        metavar='PRESET|FILE',
        help="vehicle preset or params file instead of the scenario's own",
    )


def main(args: argparse.Namespace) -> int:
    if args.csv:
        writable_file(args.csv, '--csv')  # before the run, not after it
    scenario = load_scenario(args.scenario)
    vehicle = scenario.load_vehicle(args.vehicle) if args.vehicle else None
    start = time.perf_counter()
    result = run(scenario, vehicle)
    wall = time.perf_counter() - start
    if args.csv:
        try:
            result.to_csv(args.csv)
        except OSError as err:
            raise UsageError(f'--csv {args.csv}: cannot write: {err.strerror}') from err
    cols = result.columns
    t100 = time_to_distance(result)
    reach = f'; 100 m after {t100:.3f} s' if t100 is not None else ''
    print(
        f'{scenario.name}: {scenario.duration:g} s sim in {wall:.3f} s wall '
        f'(real-time factor {scenario.duration / wall:.0f}); final u = {cols["u"][-1]:.3f} m/s, '
        f'r = {cols["r"][-1]:.4f} rad/s{reach}' + (f'; wrote {args.csv}' if args.csv else '')
    )
    return 0
