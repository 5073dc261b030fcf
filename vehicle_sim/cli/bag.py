"""Bag utilities: ``info`` (topics, counts, time span) and ``recover`` (after a crash).

Examples: vehicle-sim bag info bags/run1 ; vehicle-sim bag recover bags/run1
"""

from __future__ import annotations

import argparse

from ..bag import metadata
from ..bag.reader import BagReader
from ..bag.recover import recover


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest='bag_command', metavar='ACTION', required=True)
    info = sub.add_parser(
        'info', help='topics, types, message counts, time span and gaps of a bag'
    )
    info.add_argument('dir', help='bag directory (or one .mcap file)')
    rec = sub.add_parser(
        'recover',
        help='finalize the .mcap files of a bag whose recorder was killed and rewrite '
        'metadata.yaml with the real counts (originals kept as <file>.orig)',
    )
    rec.add_argument('dir', help='bag directory')


def _info(args: argparse.Namespace) -> int:
    reader = BagReader(args.dir)
    topics = reader.scan()
    first, last = reader.time_span
    total = sum(t.message_count for t in topics.values())
    print(f'bag:       {reader.path}')
    print(f'files:     {", ".join(p.name for p in reader.files)}')
    if reader.metadata is None:
        print('metadata:  metadata.yaml missing (run `vehicle-sim bag recover`)')
    if reader.truncated:
        print(f'truncated: {", ".join(p.name for p in reader.truncated)}')
    _print_damage(reader)
    if first is not None and last is not None:
        print(f'start:     {first / 1e9:.9f} s')
        print(f'duration:  {(last - first) / 1e9:.9f} s')
    print(f'messages:  {total}')
    gaps = metadata.gaps_of(reader.metadata) if reader.metadata is not None else {}
    for name, spans in sorted(gaps.items()):
        for gap in spans:
            print(f'gap:       {name} misses {metadata.describe_gap(gap)}')
    width = max((len(n) for n in topics), default=0)
    for name, topic in sorted(topics.items()):
        print(f'  {name:<{width}}  {topic.message_count:>8}  {topic.type_name}')
    return 0


def _print_damage(reader: BagReader) -> None:
    """One ``corrupted:`` line per damaged chunk or record and for orphaned messages."""
    for scan in reader.scans:
        for damage in scan.damage:
            print(f'corrupted: {scan.path.name}: {damage.describe()}')
        if scan.orphans:
            print(f'corrupted: {scan.path.name}: {scan.orphans} messages on unknown channels')


def _recover(args: argparse.Namespace) -> int:
    report = recover(args.dir)
    for file in report.files:
        flags = (('truncated', file.truncated), ('corrupted', bool(file.damage or file.orphans)),
                 ('rewritten', file.rewritten))  # fmt: skip
        states = [name for name, on in flags if on] or ['intact']
        print(f'{file.path.name}: {file.message_count} messages ({", ".join(states)})')
        for damage in file.damage:
            print(f'  {"lost" if damage.chunk else "note"}: {damage.describe()}')
        if file.orphans:
            print(f'  lost: {file.orphans} messages on unknown channels (channel records lost)')
    print(f'{report.directory}: {report.message_count} messages, metadata.yaml rewritten')
    return 0


def main(args: argparse.Namespace) -> int:
    if args.bag_command == 'info':
        return _info(args)
    return _recover(args)
