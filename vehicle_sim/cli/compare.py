"""``vehicle-sim compare``: overlay two runs and print the largest difference per signal."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np

from vehicle_sim.analysis import plots
from vehicle_sim.analysis.timeseries import UNITS, TimeSeries
from vehicle_sim.cli.analyse import load_run
from vehicle_sim.errors import BagError, VehicleSimError


class Difference(NamedTuple):
    signal: str
    max_abs: float  # in the signal's unit
    unit: str
    t: float  # [s] where the maximum occurs


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the compare options to ``parser``."""
    parser.add_argument('bag_a', type=Path, metavar='BAG_A', help='first bag (or runner CSV)')
    parser.add_argument('bag_b', type=Path, metavar='BAG_B', help='second bag (or runner CSV)')
    parser.add_argument(
        '--out', type=Path, default=None,
        help='directory for the overlaid figures (default: compare_<A>_vs_<B> next to BAG_A)',
    )  # fmt: skip


def common_base(a: TimeSeries, b: TimeSeries) -> tuple[TimeSeries, TimeSeries]:
    """Both runs resampled onto one uniform base: the overlap of their spans, at the coarser
    of their sample spacings (so neither run is compared on interpolated detail it lacks)."""
    t0 = max(float(a.t[0]), float(b.t[0]))
    t1 = min(float(a.t[-1]), float(b.t[-1]))
    if t1 < t0:
        raise BagError(
            f'{a.source} [{a.t[0]:g}, {a.t[-1]:g}] s and {b.source} [{b.t[0]:g}, {b.t[-1]:g}] s '
            'do not overlap in time'
        )
    dt = max(a.dt, b.dt)
    return a.resample(dt, t0, t1), b.resample(dt, t0, t1)


def differences(a: TimeSeries, b: TimeSeries) -> list[Difference]:
    """Max |a - b| per common signal (``a`` and ``b`` on the same base), in ``a``'s order."""
    if not np.array_equal(a.t, b.t):
        raise ValueError('differences() needs both series on the same time base')
    rows = []
    for name in a:
        if name == 't' or name not in b:
            continue
        diff = np.abs(a[name] - b[name])
        i = int(np.argmax(diff))
        rows.append(Difference(name, float(diff[i]), UNITS.get(name, ''), float(a.t[i])))
    return rows


def format_differences(rows: list[Difference]) -> str:
    width = max([len('signal'), *(len(r.signal) for r in rows)])
    lines = [f'{"signal":<{width}}  {"max |A-B|":>12}  {"at t [s]":>9}  unit']
    lines += [f'{r.signal:<{width}}  {r.max_abs:>12.6g}  {r.t:>9.4g}  {r.unit}' for r in rows]
    return '\n'.join(lines)


def main(args: argparse.Namespace) -> int:
    """Compare two runs; 0 on success, 1 (with an ``error:`` line on stderr) on a bad input."""
    try:
        a, b = common_base(load_run(args.bag_a), load_run(args.bag_b))
        out = args.out
        if out is None:
            out = args.bag_a.parent / f'compare_{args.bag_a.stem}_vs_{args.bag_b.stem}'
        labels = [args.bag_a.name or str(args.bag_a), args.bag_b.name or str(args.bag_b)]
        if labels[0] == labels[1]:
            labels = ['A', 'B']
        figures = plots.plot_compare(a, b, labels, out)
        rows = differences(a, b)
    except VehicleSimError as err:
        print(f'error: {err}', file=sys.stderr)
        return 1
    print(f'A = {args.bag_a}, B = {args.bag_b}: {a.n_samples} common samples, '
          f't = {a.t[0]:g} .. {a.t[-1]:g} s')  # fmt: skip
    print(format_differences(rows))
    print(f'{len(figures)} figures in {out}')
    return 0
