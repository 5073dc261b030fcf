"""``vehicle-sim``: the command-line entry point; one module per subcommand."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from ..errors import VehicleSimError

# subcommand -> (module, one-line help)
SUBCOMMANDS = {
    'simulate': ('vehicle_sim.cli.simulate', 'run a scenario in-process (no ROS) and write CSV'),
    'run': ('vehicle_sim.cli.run', 'run a scenario through the live ROS 2 node graph'),
    'live': ('vehicle_sim.cli.live', 'start the node graph in live mode (steer with topics)'),
    'analyse': ('vehicle_sim.cli.analyse', 'plots, metrics and CSV from a recorded bag'),
    'compare': ('vehicle_sim.cli.compare', 'overlay two bags and print the largest differences'),
    'report': ('vehicle_sim.cli.report', 'run the course cases and write one HTML report'),
    'bag': ('vehicle_sim.cli.bag', 'bag utilities: info, recover'),
    'fit-tyre': ('vehicle_sim.cli.fit_tyre', 'fit Magic Formula D, C, E to measured data'),
    'scenarios': ('vehicle_sim.cli.scenarios', 'list the shipped scenarios and vehicle presets'),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='vehicle-sim',
        description='Vehicle-dynamics simulation on a ROS 2 node graph: run scenarios, record '
        'bags, analyse them. Start with `vehicle-sim scenarios`, then '
        '`vehicle-sim run ex4_step_steer_small` and `vehicle-sim analyse bags/<run>`.',
    )
    sub = parser.add_subparsers(dest='command', metavar='COMMAND', required=True)
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as err:
            if err.name != module_name:
                raise
            continue
        p = sub.add_parser(
            name,
            help=help_text,
            description=module.__doc__,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        module.add_arguments(p)
        p.set_defaults(_main=module.main)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._main(args) or 0)
    except VehicleSimError as err:
        print(f'error: {err}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print('interrupted', file=sys.stderr)
        return 130
    except BrokenPipeError:
        # Output piped into `head` and the like: stop quietly, as the usual tools do.
        sys.stderr.close()
        return 0


if __name__ == '__main__':
    sys.exit(main())
