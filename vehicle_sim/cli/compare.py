"""``vehicle-sim compare``: overlay two runs and print the largest difference per signal."""

from __future__ import annotations

import argparse
from pathlib import Path

from vehicle_sim.cli.checks import output_path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the compare options to ``parser``."""
    parser.add_argument('bag_a', type=Path, metavar='BAG_A', help='first bag (or runner CSV)')
    parser.add_argument('bag_b', type=Path, metavar='BAG_B', help='second bag (or runner CSV)')
    parser.add_argument(
        '--out',
        type=output_path,
        default=None,
        help='directory for the overlaid figures (default: compare_<A>_vs_<B> next to BAG_A)',
    )


def main(args: argparse.Namespace) -> int:
    """Compare two runs and print the notes and the max-difference table; 0 on success."""
    from vehicle_sim.analysis import compare

    result = compare.compare_runs(args.bag_a, args.bag_b, args.out)
    a = result.a
    print(
        f'A = {args.bag_a}, B = {args.bag_b}: {a.n_samples} common samples, '
        f't = {a.t[0]:g} .. {a.t[-1]:g} s'
    )
    for note in result.notes:
        print(f'note: {note}')
    print(compare.format_differences(result.rows))
    print(f'{len(result.figures)} figures in {result.out}')
    return 0
