"""``vehicle-sim drive``: the live graph (:func:`.sessions.run_live`) and the teleop terminal UI
(:mod:`vehicle_sim.teleop.app`) in the same terminal.

The teleop runs in a process of its own, started with the nodes' environment (their domain),
on the terminal: its stdout and stderr (rcl, Fast DDS) go to its log, and Textual draws on a
copy of the terminal it is handed. The nodes never see the terminal (their output goes to the
log directory); their warnings and the status lines go to the teleop through a pipe, shown
under its panel (those that come after it quit are printed once it left the terminal).
Quitting the teleop stops the graph cleanly (the bag finalized); a graph that stops first
(``--duration``, a failure, a stop signal) closes the pipe, on which the teleop quits. The
terminal's settings are restored whatever way the teleop ended.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import termios
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from .logs import ros_log_root
from .processes import LaunchError
from .sessions import LIVE_VEHICLE, LiveRun, run_live

TELEOP_MODULE = 'vehicle_sim.teleop.app'
TELEOP_LOG = 'teleop.log'  # the teleop's stdout and stderr, in the run's log directory
QUIT_WAIT_S = 10.0  # how long the teleop may take to quit once the graph stopped
# A teleop killed leaves the terminal as it drew it: leave the alternate screen, show the
# cursor, stop mouse reports.
_RESET = '\x1b[?1049l\x1b[?25h\x1b[?1000l\x1b[?1002l\x1b[?1003l\x1b[?1006l\x1b[?1015l'


class Messages(io.StringIO):
    """The launcher's messages (a text stream): to the teleop through the pipe ``fd`` while
    ``running()``; what comes once it quit (the graph's last warnings) is kept here, for the
    terminal after the teleop has left it."""

    def __init__(self, fd: int, running: Callable[[], bool]) -> None:
        super().__init__()
        self._pipe: TextIO | None = os.fdopen(fd, 'w', buffering=1, encoding='utf-8')
        self._running = running

    def write(self, text: str) -> int:
        """To the teleop while it runs, else kept."""
        if self._pipe is not None and self._running():
            try:
                self._pipe.write(text)
                self._pipe.flush()
                return len(text)
            except OSError:  # the teleop went away
                self.close_pipe()
        return super().write(text)

    def close_pipe(self) -> None:
        """Close the pipe (the teleop quits on it); safe to call twice."""
        if self._pipe is not None:
            with contextlib.suppress(OSError):
                self._pipe.close()
            self._pipe = None


@dataclass(frozen=True)
class DriveRun:
    """A finished ``drive``: the live run and the teleop's log."""

    live: LiveRun
    teleop_log: Path


class TeleopProcess:
    """The teleop process on this process's terminal (stdin and stdout); ``messages_fd`` is
    the read end of the pipe of the launcher's messages; its log is a new file in the ROS log
    directory's ``vehicle_sim/`` until moved. A context manager: leaves no process and the
    terminal's settings as they were."""

    def __init__(self, vehicle_ref: str, messages_fd: int) -> None:
        self.vehicle_ref, self.messages_fd = vehicle_ref, messages_fd
        self.log: Path | None = None
        self.proc: subprocess.Popen[bytes] | None = None
        self._tty = termios.tcgetattr(sys.stdin.fileno())

    def __enter__(self) -> TeleopProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self, env: Mapping[str, str]) -> None:
        """Start the teleop with the nodes' environment ``env``."""
        root = ros_log_root() / 'vehicle_sim'
        root.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix='drive-teleop-', suffix='.log', dir=root)
        self.log = Path(name)
        terminal = os.dup(sys.stdout.fileno())
        try:
            with os.fdopen(fd, 'ab') as log:
                self.proc = subprocess.Popen(
                    [
                        *(sys.executable, '-m', TELEOP_MODULE),
                        *('--vehicle', self.vehicle_ref),
                        *('--messages-fd', str(self.messages_fd)),
                        *('--terminal-fd', str(terminal)),
                    ],
                    env=dict(env),
                    stdout=log,
                    stderr=log,
                    pass_fds=(self.messages_fd, terminal),
                )
        finally:
            os.close(terminal)
            self._close_messages()

    def exited(self) -> bool:
        """Whether the teleop quit (or never started)."""
        return self.proc is None or self.proc.poll() is not None

    def _close_messages(self) -> None:
        if self.messages_fd >= 0:
            os.close(self.messages_fd)
            self.messages_fd = -1

    def close(self) -> int | None:
        """Wait for the teleop to quit (then SIGTERM, SIGKILL), restore the terminal; its exit
        code (None: never started). Safe to call twice."""
        self._close_messages()
        proc, code = self.proc, None
        if proc is not None:
            for sig in (None, signal.SIGTERM, signal.SIGKILL):
                if sig is not None and proc.poll() is None:
                    proc.send_signal(sig)
                with contextlib.suppress(subprocess.TimeoutExpired):
                    code = proc.wait(QUIT_WAIT_S if sig is None else 3.0)
                    break
            if code is None or code < 0:
                with contextlib.suppress(OSError):
                    sys.stdout.write(_RESET)
                    sys.stdout.flush()
        with contextlib.suppress(termios.error):
            termios.tcsetattr(sys.stdin.fileno(), termios.TCSADRAIN, self._tty)
        return code


def run_drive(
    options: Mapping[str, Any],
    *,
    greeting: Callable[[Mapping[str, str]], list[str]] | None = None,
) -> DriveRun:
    """Run the live graph with ``options`` (:func:`.sessions.run_live`'s keyword arguments, as
    the live options give them) and the teleop on this terminal until either stops.

    Args:
        options: The live session's keyword arguments.
        greeting: The lines to show in the teleop when the nodes start (given their
            environment: the domain, the Foxglove address).

    Returns:
        The live run and the teleop's log.

    Raises:
        LaunchError: The teleop failed (or a node, as in ``live``)."""
    read_fd, write_fd = os.pipe()
    vehicle_ref = str(options.get('vehicle_ref', LIVE_VEHICLE))
    with TeleopProcess(vehicle_ref, read_fd) as teleop:
        messages = Messages(write_fd, lambda: not teleop.exited())

        def started(env: Mapping[str, str]) -> None:
            teleop.start(env)
            for line in greeting(env) if greeting is not None else ():
                messages.write(f'{line}\n')

        try:
            done = run_live(
                **options, on_start=started, echo=messages, stop=teleop.exited, label='drive'
            )
        finally:
            messages.close_pipe()
            code = teleop.close()
            with contextlib.suppress(OSError):
                sys.stderr.write(messages.getvalue())
    log = kept = done.log_dir / TELEOP_LOG
    if teleop.log is not None:
        try:
            shutil.move(teleop.log, kept)
        except OSError:
            log = teleop.log
    if code:
        tail = '\n'.join('    ' + line for line in _tail(log))
        raise LaunchError(f'the teleop exited with code {code}; its log {log}:\n{tail}')
    return DriveRun(done, log)


def _tail(path: Path, lines: int = 15) -> list[str]:
    try:
        return path.read_text(errors='replace').strip().splitlines()[-lines:]
    except OSError:
        return []
