"""``vehicle-sim``: the parser and the one error edge (the console script, :mod:`.entry`, runs
:func:`main`); one module per subcommand.

Building the parser imports every subcommand's module, so each imports at its top only what
its options need (argparse, the checks of :mod:`.checks`, constants of modules that import
nothing heavy) and its work when it runs: ``--help``, ``scenarios`` and a refused option load
no numpy, scipy, matplotlib, ROS or mcap (``test/cli/test_startup.py``).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import sys
from collections.abc import Sequence

from ..errors import (
    AnalysisError,
    BagError,
    BagWriteError,
    LaunchError,
    OutputError,
    ParameterError,
    ScenarioError,
    SimulationError,
    VehicleSimError,
)
from ..launcher.signals import Interrupted
from .checks import UsageError
from .exits import BAD_INPUT, FAILED, OK, interrupted
from .exits import INTERRUPTED as INTERRUPTED  # the documented table reads it here

# The one table of exit codes by error type, first match wins.
EXIT_CODES: tuple[tuple[type[VehicleSimError], int], ...] = (
    (UsageError, BAD_INPUT),
    (ParameterError, BAD_INPUT),
    (ScenarioError, BAD_INPUT),
    (BagWriteError, FAILED),  # before BagError: the disk, not the bag, is at fault
    (BagError, BAD_INPUT),
    (AnalysisError, BAD_INPUT),  # the input run, not the work, is at fault: as bad as a bag
    (SimulationError, FAILED),
    (OutputError, FAILED),
    (LaunchError, FAILED),
    (VehicleSimError, FAILED),
)

# subcommand -> (module, one-line help)
SUBCOMMANDS = {
    'simulate': ('vehicle_sim.cli.simulate', 'run a scenario in-process (no ROS) and write CSV'),
    'run': ('vehicle_sim.cli.run', 'run a scenario through the live ROS 2 node graph'),
    'live': ('vehicle_sim.cli.live', 'start the node graph in live mode (steer with topics)'),
    'drive': ('vehicle_sim.cli.drive', 'drive the live graph from the keyboard (teleop + panel)'),
    'replay': ('vehicle_sim.cli.replay', "replay a bag's applied commands (exact, or a what-if)"),
    'analyse': ('vehicle_sim.cli.analyse', 'plots, metrics and CSV from a recorded bag'),
    'compare': ('vehicle_sim.cli.compare', 'overlay two bags and print the largest differences'),
    'report': ('vehicle_sim.cli.report', 'run the course cases and write one HTML report'),
    'bag': ('vehicle_sim.cli.bag', 'bag utilities: info, recover'),
    'fit-tyre': ('vehicle_sim.cli.fit_tyre', 'fit Magic Formula D, C, E to measured data'),
    'dlc-sweep': ('vehicle_sim.cli.dlc_sweep', 'ISO 3888-2 double lane change entry-speed sweep'),
    'sweep': (
        'vehicle_sim.cli.sweep',
        'run many variants of a scenario on Dask: a table row each',
    ),
    'sine-dwell': (
        'vehicle_sim.cli.sine_dwell',
        'FMVSS 126 / UN R140 sine-with-dwell test series',
    ),
    'scenarios': ('vehicle_sim.cli.scenarios', 'list the shipped scenarios and vehicle presets'),
}


def build_parser() -> argparse.ArgumentParser:
    """The ``vehicle-sim`` parser with one subparser per :data:`SUBCOMMANDS` entry."""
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


def exit_code(err: VehicleSimError) -> int:
    """The exit code of ``err``: the first entry of :data:`EXIT_CODES` it is an instance of."""
    return next(code for kind, code in EXIT_CODES if isinstance(err, kind))


def main(argv: Sequence[str] | None = None) -> int:
    """Run one subcommand; the one place that turns its errors into an ``error:`` line on
    stderr and the exit code (:data:`EXIT_CODES`; argparse exits 2 on a usage error)."""
    try:
        args = build_parser().parse_args(argv)  # Ctrl-C in its imports is caught here too
        return int(args._main(args) or 0)
    except VehicleSimError as err:
        print(f'error: {err}', file=sys.stderr)
        return exit_code(err)
    except Interrupted as stop:  # a run stopped by a signal: the graph was stopped cleanly
        with contextlib.suppress(OSError):  # SIGHUP: the terminal may be gone
            print(stop, file=sys.stderr)
        return stop.exit_code
    except KeyboardInterrupt:
        return interrupted()
    except BrokenPipeError:
        # Output piped into `head` and the like: stop quietly, as the usual tools do.
        sys.stderr.close()
        return OK


if __name__ == '__main__':
    sys.exit(main())
