"""Bag utilities: ``info`` (topics, counts, time span) and ``recover`` (after a crash).

Examples: vehicle-sim bag info bags/run1 ; vehicle-sim bag recover bags/run1
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``info`` and ``recover`` actions to ``parser``."""
    sub = parser.add_subparsers(dest='bag_command', metavar='ACTION', required=True)
    show = sub.add_parser(
        'info',
        help='topics, types, message counts, time span, gaps and the run (scenario, vehicle) '
        'of a bag',
    )
    show.add_argument('dir', help='bag directory (or one .mcap file)')
    rec = sub.add_parser(
        'recover',
        help='finalize the .mcap files of a bag whose recorder was killed and rewrite '
        'metadata.yaml with the real counts (originals kept as <file>.orig)',
    )
    rec.add_argument('dir', help='bag directory')


def main(args: argparse.Namespace) -> int:
    """Print the bag's description (``info``) or recover it and print what was kept."""
    from ..analysis import bag_info as info
    from ..bag.recover import recover

    if args.bag_command == 'info':
        lines = info.info_lines(args.dir)
    else:
        lines = info.recovery_lines(recover(args.dir))
    print('\n'.join(lines))
    return 0
