"""The recorder process of a chassis that records through a pipe (``--recorder piped``).

Started by that chassis (:mod:`.piped`) with the read end of a pipe (``--pipe FD``), the write
end of a status pipe (``--status FD``) and the recorder's parameters (``--params FILE``, as
the hosted recorder's). It runs the same :class:`~vehicle_sim.recorder.node.Recorder` (same
log times, gaps, run start, flow control, bag): the topics named by the pipe's first frame
are handed in from the pipe (a reader thread cuts frames into the recorder's
:class:`~vehicle_sim.recorder.feed.Feed`), the others are read from DDS as by the recorder
process (the tyres' slips and wheel states, the end of the run).

Stopping: at the end of the run as a recorder process; at the end of the pipe (the chassis
stopped, or was killed) it writes what came and finalizes the bag; SIGINT / SIGTERM (the
launcher signals the chassis' process group) stop it at the end of the pipe, or
``SIGNAL_GRACE_S`` after the signal at the latest. A failure is written to the status pipe as
the text of one ``error:`` line (the chassis prints it) and the exit code is 1 (2: not
started), as the recorder process's.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import threading
import time
from collections.abc import Sequence

import rclpy
from rclpy.logging import LoggingSeverity
from rclpy.signals import SignalHandlerOptions

from vehicle_sim.errors import BagError, VehicleSimError
from vehicle_sim.nodes.lockstep import prepare_process
from vehicle_sim.nodes.signals import ignore_shutdown_signals, signalled
from vehicle_sim.recorder.background import RECORDER_NICE, leave_background
from vehicle_sim.recorder.exit import destroy
from vehicle_sim.recorder.feed import Feed
from vehicle_sim.recorder.hosted import recorder_parameters
from vehicle_sim.recorder.node import Recorder
from vehicle_sim.recorder.pipe import FrameReader

READ_BYTES = 1 << 16  # bytes asked for per read of the pipe
SIGNAL_GRACE_S = 10.0  # wall time after a signal to wait for the end of the pipe


def lower_priority() -> None:
    """Run every thread of this process at nice ``RECORDER_NICE`` at least (a lockstep thread
    that wakes on a core the recorder holds gets it; its chassis also puts it in the background
    while stepping: :mod:`.background`). Linux: nice is per thread; those its imports started,
    such as numpy's, by their ids, and the threads started afterwards, such as DDS's, inherit
    it from the caller; nothing where refused."""
    with contextlib.suppress(OSError, AttributeError):
        for tid in [0, *(int(t) for t in os.listdir('/proc/self/task'))]:
            with contextlib.suppress(OSError):  # a thread that ended meanwhile
                nice = max(RECORDER_NICE, os.getpriority(os.PRIO_PROCESS, tid))
                os.setpriority(os.PRIO_PROCESS, tid, nice)


def read_names(fd: int, reader: FrameReader) -> tuple[str, tuple[tuple[str, bytes], ...]]:
    """Read ``fd`` until the pipe's first frame (the topic names) is in ``reader``; the names
    as given and any messages read with them.

    Raises:
        BagError: The pipe ended before the names."""
    got: list[tuple[str, bytes]] = []
    while reader.names is None:
        chunk = os.read(fd, READ_BYTES)
        if not chunk:
            raise BagError('recorder pipe: ended before its topic names')
        got += reader.feed(chunk)
    return '\n'.join(reader.names), tuple(got)


class PipeSource:
    """Reads the pipe ``fd`` on a thread into ``feed`` (messages of topics the feed does not
    record are dropped) until its end; ``ended`` is set then, ``error`` holds a failure."""

    def __init__(self, fd: int, reader: FrameReader, feed: Feed) -> None:
        self._fd, self._reader, self._feed = fd, reader, feed
        self.ended = threading.Event()
        self.error: BagError | None = None
        self.messages = 0
        self._closed = False
        self._thread = threading.Thread(target=self._run, name='pipe', daemon=True)

    def start(self, first: Sequence[tuple[str, bytes]] = ()) -> None:
        """Hand in ``first`` (read with the names), then start reading."""
        self._put(first)
        self._thread.start()

    def _put(self, got: Sequence[tuple[str, bytes]]) -> None:
        if not self._closed:
            self._feed.put_many(got)  # what one read brought, at once
        self.messages += len(got)

    def _run(self) -> None:
        read, fd, feed = os.read, self._fd, self._reader.feed
        try:
            while chunk := read(fd, READ_BYTES):
                self._put(feed(chunk))
            self._reader.finish()
        except BagError as err:
            self.error = err
        except OSError as err:
            self.error = BagError(f'recorder pipe: cannot read: {err}')
        except Exception:
            if not self._closed:  # else the feed's node is gone: nothing to hand in
                raise
        finally:
            self.ended.set()
            self._wake()

    def _wake(self) -> None:
        """Wake the recorder's wait (once closed, its node may be gone: then nothing)."""
        try:
            self._feed.wake.trigger()
        except Exception:
            if not self._closed:
                raise

    def close(self) -> None:
        """Hand in nothing more: the recorder node (the feed's wake-up) is being destroyed;
        the thread reads on to the end of the pipe (the chassis then sees it gone)."""
        self._closed = True

    def join(self, timeout_s: float) -> None:
        """Wait up to ``timeout_s`` for the reader thread."""
        if self._thread.is_alive():
            self._thread.join(timeout_s)


class Stop:
    """When the recording stops: at the end of the pipe, or ``SIGNAL_GRACE_S`` after a signal."""

    def __init__(self, source: PipeSource) -> None:
        self._source = source
        self._signal_at: float | None = None

    def __call__(self) -> bool:
        """Whether to stop now."""
        if self._source.ended.is_set():
            return True
        if signalled():
            now = time.monotonic()
            if self._signal_at is None:
                self._signal_at = now
            return now - self._signal_at > SIGNAL_GRACE_S
        return False


def _parse(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='pipe_recorder', description=__doc__)
    parser.add_argument('--pipe', type=int, required=True, help='read end of the message pipe')
    parser.add_argument('--status', type=int, default=-1, help='write end of the status pipe')
    parser.add_argument('--params', required=True, help='YAML file of recorder parameters')
    parser.add_argument('--namespace', default='/', help="the chassis' namespace")
    return parser.parse_args(argv)


def _say(fd: int, text: str) -> None:
    """One ``error:`` line's text: to the status pipe (the chassis prints it), else stderr."""
    if fd >= 0:
        with contextlib.suppress(OSError):
            os.write(fd, text.encode())
            return
    print(f'error: {text}', file=sys.stderr, flush=True)


def _record(args: argparse.Namespace) -> int:
    """Record from the pipe until it ends; the exit code (0, 1: failed, 2: not started)."""
    reader = FrameReader()
    node: Recorder | None = None
    source: PipeSource | None = None
    code = 0
    try:
        try:
            names, first = read_names(args.pipe, reader)
            node = Recorder(
                parameter_overrides=recorder_parameters(args.params),
                namespace=args.namespace,
                use_global_arguments=False,
                fed=names.split('\n'),
            )
        except (VehicleSimError, BagError) as err:
            _say(args.status, f'recorder not started: {err}')
            return 2
        # Warnings only: its log is the chassis' stderr, whose last line is the chassis' own
        node.get_logger().set_level(LoggingSeverity.WARN)
        source = PipeSource(args.pipe, reader, node.feed)
        source.start(first)
        node.run(Stop(source))
        leave_background()  # a chassis killed mid-run left it SCHED_IDLE: finalize unstarved
        # Only a pipe that ended tells a failure (it ended inside a frame); at the end of the
        # run the chassis' pipe is still open (the chassis waits for the bag to be finalized):
        # no join, which would cost its whole timeout
        if source.ended.is_set() and source.error is not None:
            raise source.error
    except BagError as err:
        _say(args.status, f'recorder: {err}')
        code = 1
    finally:
        if source is not None:
            source.close()
        code = destroy(node, code, lambda text: _say(args.status, text))
    return code


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point (started by the chassis, not by hand): ``python -m
    vehicle_sim.recorder.pipe_recorder --pipe FD --params FILE [--status FD]``."""
    args = _parse(argv)
    lower_priority()  # before rclpy starts DDS's threads
    if not prepare_process():
        sys.exit(2)
    rclpy.init(args=['pipe_recorder'], signal_handler_options=SignalHandlerOptions.NO)
    try:
        code = _record(args)
    finally:
        rclpy.try_shutdown()
        ignore_shutdown_signals()
    sys.exit(code)


if __name__ == '__main__':
    main()
