"""List the shipped scenarios and vehicle presets."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    del parser


def main(args: argparse.Namespace) -> int:
    del args
    from ..catalogue import preset_names, scenario_entries  # the files' fields, no numpy

    print('scenarios:')
    for entry in scenario_entries():
        print(f'  {entry.name:34s} {entry.duration:6.1f} s  {entry.description}')
    print('vehicle presets:')
    for name in preset_names():
        print(f'  {name}')
    return 0
