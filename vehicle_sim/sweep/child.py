"""``python -m vehicle_sim.sweep.child PARENT_PID SCENARIO BAG``: one graph run of a case (as
``vehicle-sim run SCENARIO --bag BAG --quiet``) in a process that the kernel stops (SIGTERM:
the launcher then stops its nodes cleanly) when the worker that started it dies, so a closed
cluster leaves no graph behind. A failure is one ``error:`` line on stderr and exit code 1."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
from pathlib import Path

from ..errors import VehicleSimError
from ..launcher.run import run_graph
from ..launcher.signals import Interrupted

PR_SET_PDEATHSIG = 1  # linux/prctl.h


def main(argv: list[str]) -> int:
    """Ask for SIGTERM on the parent's death, then run the graph; exit 143 at once if the
    parent ``argv[0]`` is already gone."""
    if sys.platform.startswith('linux'):
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != int(argv[0]):  # the parent died before the request took effect
        return 128 + signal.SIGTERM
    try:
        run_graph(argv[1], bag=Path(argv[2]), progress=False)
    except VehicleSimError as err:
        print(f'error: {err}', file=sys.stderr)
        return 1
    except Interrupted as stop:
        print(stop, file=sys.stderr)
        return stop.exit_code
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
