"""The exit codes of ``vehicle-sim`` (docs/interfaces.md renders them, with the error types of
``vehicle_sim.cli.main.EXIT_CODES``); a module of no imports but the standard library's
built-ins, so the console script's guard (:mod:`.entry`) has them before anything else loads.

A node's own codes (nodes/lockstep.py) follow the same scheme; under ``run`` and ``live`` any
node failing is a LaunchError, so FAILED.
"""

from __future__ import annotations

import signal
import sys

OK = 0
FAILED = 1  # the work failed: a node failed or hung, the physics diverged, an output unwritten
BAD_INPUT = 2  # refused: an option, parameter, scenario, bag (argparse too), unanalysable run
INTERRUPTED = 128  # + the signal number: a run stopped cleanly by SIGINT, SIGTERM or SIGHUP


def interrupted() -> int:
    """Say ``interrupted`` on stderr (when it is still there) and return the exit code of a
    command stopped by Ctrl-C (KeyboardInterrupt): 128 + SIGINT, 130."""
    try:
        print('interrupted', file=sys.stderr)
    except OSError:
        pass
    return INTERRUPTED + signal.SIGINT
