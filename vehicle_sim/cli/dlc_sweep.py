"""The ISO 3888-2 double lane change at a range of entry speeds, in-process, per vehicle.

Example: vehicle-sim dlc-sweep --vehicle ex4_car --from 60 --to 100 --step 5 --csv out/dlc.csv

Each run is the scenario's double lane change (default the shipped one) with the cone lanes
laid out for the vehicle's width (chassis.track + 0.2 m), entry and target speed set to the
speed, and its speed free, steered by each driver (pure pursuit, the preview driver). Prints
pass/fail, the cones hit, peak |ay| [m/s^2], |r| [rad/s], |beta| [deg], the largest path
deviation and the clearance to the cones [m] per run, then per vehicle the physics bound (v with
v^2 kappa_max(v) = mu g, the body turned by the rear slip at v; and without body slip) and each
driver's highest passing speed (refined by bisection to --refine km/h) and its ratio to the
bound.

The runs go to the sweep engine (Dask distributed: an embedded cluster of one worker per core,
--jobs 1 in this process, --scheduler a running one): each run a task, each driver's bisection
one task; the table and CSV are those of a sequential run.
"""

from __future__ import annotations

import argparse
import math

from ..studies import dlc_defaults
from .checks import UsageError, add_cluster_options, output_path, vehicle_ref, writable_file

MIN_SPEED_KMH, MAX_SPEED_KMH = 5.0, 250.0
MAX_RUNS = 100  # speeds per vehicle


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the dlc-sweep options to ``parser``."""
    parser.add_argument(
        '--vehicle',
        action='append',
        type=vehicle_ref,
        metavar='PRESET|FILE',
        help=f'vehicle preset or params file; repeat for several (default: '
        f'{", ".join(dlc_defaults.DLC_VEHICLES)})',
    )
    parser.add_argument('--from', dest='first', type=float, default=60.0, help='km/h (60)')
    parser.add_argument('--to', dest='last', type=float, default=100.0, help='km/h (100)')
    parser.add_argument('--step', type=float, default=5.0, help='km/h (5)')
    parser.add_argument(
        '--scenario',
        default=dlc_defaults.DLC_SCENARIO,
        help='double lane change scenario (a path follower on an iso3888_2 path and a speed '
        'controller), name or file',
    )
    parser.add_argument(
        '--driver',
        choices=(*dlc_defaults.DRIVERS, 'both'),
        default='both',
        help='pure pursuit, the optimal preview driver, or both (default)',
    )
    parser.add_argument(
        '--refine',
        type=float,
        default=1.0,
        metavar='KMH',
        help='bisect the highest passing speed to this resolution [km/h] (1; 0: the sweep only)',
    )
    parser.add_argument(
        '--csv', metavar='OUT', type=output_path, help='also write the table as CSV'
    )
    add_cluster_options(parser, 'the runs')


def speeds(first: float, last: float, step: float) -> list[float]:
    """first, first + step, ... <= last [km/h]; UsageError naming the option out of range.

    Args:
        first: First speed [km/h].
        last: Highest speed [km/h].
        step: Spacing [km/h].

    Returns:
        The speeds [km/h].

    Raises:
        UsageError: A bound or the step is out of range."""
    for option, value in (('--from', first), ('--to', last)):
        if not MIN_SPEED_KMH <= value <= MAX_SPEED_KMH:
            raise UsageError(
                f'{option} = {value:g}: must be in [{MIN_SPEED_KMH:g}, {MAX_SPEED_KMH:g}] km/h'
            )
    if first > last:
        raise UsageError(f'--from = {first:g} must not exceed --to = {last:g}')
    if not math.isfinite(step) or step <= 0.0 or (last - first) / step + 1 > MAX_RUNS:
        raise UsageError(f'--step = {step:g}: must be > 0 km/h and give at most {MAX_RUNS} speeds')
    count = math.floor((last - first) / step + 1e-9) + 1
    return [round(first + i * step, 9) for i in range(count)]


MAX_REFINE_KMH = 50.0


def main(args: argparse.Namespace) -> int:
    """Run the sweep and print its table; 0 on success."""
    wanted = speeds(args.first, args.last, args.step)
    if not 0.0 <= args.refine <= MAX_REFINE_KMH:  # NaN fails too
        raise UsageError(f'--refine = {args.refine:g}: must be in [0, {MAX_REFINE_KMH:g}] km/h')
    if args.csv:
        writable_file(args.csv, '--csv')  # before the runs, not after them
    from ..studies import dlc_summary
    from ..studies import dlc_sweep as sweep
    from ..sweep.dlc import run_dlc_sweep

    vehicles = args.vehicle or list(sweep.DLC_VEHICLES)
    drivers = list(sweep.DRIVERS) if args.driver == 'both' else [args.driver]
    done = run_dlc_sweep(
        vehicles, wanted, args.scenario, drivers, refine=args.refine, jobs=args.jobs,
        scheduler=args.scheduler,
    )  # fmt: skip
    points = done.points
    _print_table(list(sweep.DLC_COLUMNS), [sweep.dlc_row(p) for p in points])
    print()
    _print_table(dlc_summary.summary_columns(drivers), done.summary)
    swept = f'{wanted[0]:g}-{wanted[-1]:g} km/h'
    print(
        f'(none: no pass in {swept}; the bound: v^2 kappa_max(v) = mu g with body slip, '
        'docs: Manoeuvres)'
    )
    if args.csv:
        sweep.write_dlc_csv(args.csv, points)
        print(f'wrote {args.csv}')
    return 0


def _print_table(header: list[str], rows: list[tuple[str | float | bool | None, ...]]) -> None:
    shown = [[_text(v, c) for v, c in zip(row, header, strict=True)] for row in rows]
    widths = [max(len(c), *(len(r[i]) for r in shown)) for i, c in enumerate(header)]
    for line in [header, *shown]:
        print('  '.join(f'{v:<{w}}' for v, w in zip(line, widths, strict=True)).rstrip())


def _text(value: str | float | bool | None, column: str) -> str:  # noqa: FBT001 (a value)
    if value is None:
        return 'none'
    if isinstance(value, bool):
        return 'pass' if value else 'FAIL'
    if isinstance(value, float):
        if column in ('speed_kmh', 'width_m'):
            return f'{value:g}'
        return f'{value:.1f}' if column.endswith('_kmh') else f'{value:.3f}'
    return value
