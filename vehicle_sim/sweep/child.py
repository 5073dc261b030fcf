"""``python -m vehicle_sim.sweep.child PARENT_PID ARGS...``: ``vehicle-sim ARGS`` that the
kernel stops (SIGTERM: the launcher then stops its nodes cleanly) when the worker that started
it dies, so a closed cluster leaves no graph behind."""

from __future__ import annotations

import ctypes
import os
import signal
import sys

PR_SET_PDEATHSIG = 1  # linux/prctl.h


def main(argv: list[str]) -> int:
    """Ask for SIGTERM on the parent's death, then run ``vehicle-sim argv[1:]``; exit 143 at
    once if the parent ``argv[0]`` is already gone."""
    if sys.platform.startswith('linux'):
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != int(argv[0]):  # the parent died before the request took effect
        return 128 + signal.SIGTERM
    from vehicle_sim.cli.main import main as cli_main

    return cli_main(argv[1:])


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
