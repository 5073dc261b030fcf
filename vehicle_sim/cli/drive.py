"""Drive the car from this terminal: the live graph (every option of `vehicle-sim live`) and a
teleop with a status panel, e.g.

  vehicle-sim drive --bag bags/mydrive

Keys: left/right arrow (or a/d) steer, up (w) throttle, down (s) brake, each while held (a key
counts as released 0.6 s after a single press, 0.15 s after its last autorepeat); space zeroes
every command; q or Ctrl-C quits, stopping the graph and finalizing the bag. The teleop
publishes on the same command topics as anyone else (`ros2 topic pub` still works beside it).
The nodes' warnings and the status lines appear under the panel; their logs and the teleop's
stay in DIR/log, or without --bag in the directory the last line names.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Mapping

from . import live
from .checks import UsageError
from .run import split_line


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The live options (``vehicle-sim live --help``)."""
    live.add_arguments(parser)


def main(args: argparse.Namespace) -> int:
    """Drive until quit, ``--duration`` or a stop signal: exit code 0."""
    if not (sys.stdin.isatty() and sys.stdout.isatty()):
        raise UsageError('drive needs a terminal: stdin and stdout must be a tty')
    from ..launcher.drive import run_drive

    options = live.session_options(args)
    split = options['graph'].split  # --nodes: this side's nodes and the run id, as live says

    def greeting(env: Mapping[str, str]) -> list[str]:
        return [*live.start_lines('drive', args, env), *split_line('drive', split)]

    done = run_drive(options, greeting=greeting)
    with contextlib.suppress(OSError):  # SIGHUP: the terminal may be gone
        here = split is None or split.chassis
        print(live.stopped_line('drive', done.live, chassis_here=here), flush=True)
    return 0
