"""``vehicle-sim analyse``: figures, metrics and an optional CSV from a recorded bag (or CSV)."""

from __future__ import annotations

import argparse
import atexit
import gc
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from vehicle_sim.analysis.defaults import DEFAULT_WHEELBASE_M

from .checks import output_path, positive

if TYPE_CHECKING:
    from vehicle_sim.analysis.runs import Analysis
    from vehicle_sim.analysis.timeseries import TimeSeries


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the analyse options to ``parser``."""
    parser.add_argument(
        'bag', type=Path, metavar='BAG', help='rosbag2 directory (or a runner CSV file *.csv)'
    )
    parser.add_argument(
        '--out',
        type=output_path,
        default=None,
        help='directory for the PNG figures (default: BAG/analysis; for a CSV, '
        '<name>_analysis next to it)',
    )
    parser.add_argument(
        '--csv',
        type=output_path,
        default=None,
        help='also write the uniformly resampled series here',
    )
    parser.add_argument(
        '--wheelbase',
        type=float,
        default=None,
        metavar='L',
        help='wheelbase L [m] of the neutral-steer reference, finite and > 0 (default: the '
        f"recorded vehicle's a + b; a run without one: {DEFAULT_WHEELBASE_M})",
    )
    parser.add_argument(
        '--mu',
        type=float,
        default=None,
        help='friction coefficient for axle saturation (|F| near mu*Fz), finite and > 0; '
        "default: the recorded vehicle's, else detect slip beyond the force peak",
    )
    parser.add_argument(
        '--jobs',
        type=int,
        default=0,
        metavar='N',
        help='processes drawing the figures, >= 0 (default 0: one per CPU; 1: this one, no '
        'worker); the figures are the same bytes for any N',
    )


def main(args: argparse.Namespace) -> int:
    """Analyse one run and print its metrics table; 0 on success."""
    positive(args.wheelbase, '--wheelbase', ' m')
    positive(args.mu, '--mu')
    lean_process()
    collecting = gc.isenabled()
    gc.disable()  # see lean_process
    try:
        _analyse(args)
    finally:
        if collecting:
            gc.enable()
    return 0


def _analyse(args: argparse.Namespace) -> None:
    """What main does once the options are checked."""
    from vehicle_sim.analysis import figure_pool

    # First, before the heavy imports: its worker imports matplotlib while this one reads.
    with figure_pool.FigurePool(figure_pool.worker_count(args.jobs)) as pool:
        from vehicle_sim.analysis import runs

        def draw(ts: TimeSeries, out: Path) -> Callable[[], list[Path]]:
            wait = pool.start(ts, out)
            from vehicle_sim.manoeuvres import kinds, summary  # noqa: F401 (while they draw)

            return wait

        result = runs.analyse(
            args.bag,
            out=args.out,
            csv=args.csv,
            wheelbase=args.wheelbase,
            mu=args.mu,
            draw=draw,
        )
        _print(args, result)  # before the workers are waited for: they have answered


def lean_process() -> None:
    """Spare what a short command does not need (each measured): OpenBLAS's pool of threads,
    unless the user sized it (they spin a core for about 0.05 s of CPU after NumPy's import,
    beside the figure worker then starting; the run's arrays are too small for threads);
    the cyclic garbage collector while main runs (its passes over the objects of the imports
    and the read, about a sixth of this process's CPU, free nothing it needs: main turns it
    off and back on); and its passes over every object as Python exits (about 30 ms):
    ``gc.freeze`` then, so that what is left is freed with the process (its files and the
    pool are closed before)."""
    os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
    atexit.unregister(gc.freeze)  # once, whatever the calls
    atexit.register(gc.freeze)


def _print(args: argparse.Namespace, result: Analysis) -> None:
    """The run's line, notes, metrics and outputs on stdout."""
    from vehicle_sim.manoeuvres import kinds, summary

    ts = result.series
    print(f'{args.bag}: {ts.n_samples} samples, t = {ts.t[0]:g} .. {ts.t[-1]:g} s')
    if result.reference.note:
        print(f'note: {result.reference.note}')
    shown = summary.printed(ts, result.run, result.reference.wheelbase, result.metrics)
    if shown.kinds:
        print(f'manoeuvre: {", ".join(kinds.LABELS[k] for k in shown.kinds)} (recorded scenario)')
    if shown.note:
        print(f'note: {shown.note}')
    print(summary.format_rows(shown.metrics))
    if shown.manoeuvre:
        print(summary.format_rows(shown.manoeuvre))
    print(f'{len(result.figures)} figures in {result.out}')
    if args.csv is not None:
        print(f'resampled series in {args.csv}')
