"""List the shipped scenarios and vehicle presets."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    del parser


def main(args: argparse.Namespace) -> int:
    del args
    from ..params import preset_names
    from ..scenario import load_scenario, scenario_names

    print('scenarios:')
    for name in scenario_names():
        sc = load_scenario(name, check_vehicle=False)  # the vehicle is checked when it runs
        print(f'  {name:34s} {sc.duration:6.1f} s  {sc.description}')
    print('vehicle presets:')
    for name in preset_names():
        print(f'  {name}')
    return 0
