"""The ``vehicle-sim`` console script (setup.py): :func:`vehicle_sim.cli.main.main`, imported
inside the guard, so that Ctrl-C at any moment, while Python still imports the CLI's modules
too, ends the command with one ``interrupted`` line and exit code 130, never a traceback.

At its top it imports only :mod:`.exits` (the standard library's built-ins): the package's
modules take a tenth of a second and more to import, all of it inside the guard.
"""

from __future__ import annotations

import sys

from .exits import interrupted


def main() -> int:
    """Run ``vehicle-sim`` with this process's arguments; its exit code."""
    try:
        from .main import main as run

        return run()
    except KeyboardInterrupt:  # in an import, or anywhere the CLI's own edge did not reach
        return interrupted()


if __name__ == '__main__':
    sys.exit(main())
