"""The recorder process of a chassis that records through a pipe (``--recorder piped``).

Started by that chassis (:mod:`.piped`) with the read end of a pipe (``--pipe FD``), the write
end of a status pipe (``--status FD``) and the recorder's parameters (``--params FILE``, as
the hosted recorder's). It runs the same :class:`~vehicle_sim.recorder.node.Recorder` (same
log times, gaps, run start, flow control, bag): the topics named by the pipe's first frame
are handed in from the pipe (a reader thread cuts frames into the recorder's
:class:`~vehicle_sim.recorder.feed.Feed`); so are the tyres' slips and wheel states when the
parameters file lists the tyres' streams (:mod:`.tyre_stream`: a thread per stream connects
to its tyre, and the recorder reports ready once every stream is connected); the others are
read from DDS as by the recorder process (the tyres' topics without a stream, the end of the
run).

Stopping: at the end of the run as a recorder process; at the end of the pipe (the chassis
stopped, or was killed) it writes what came, and what the tyres' streams bring until they end
(``STREAM_GRACE_S`` at most), and finalizes the bag; SIGINT / SIGTERM (the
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
import time
from collections.abc import Sequence

import rclpy
from rclpy.logging import LoggingSeverity
from rclpy.signals import SignalHandlerOptions

from vehicle_sim.errors import BagError, VehicleSimError
from vehicle_sim.nodes.lockstep import prepare_process
from vehicle_sim.nodes.signals import ignore_shutdown_signals, signalled
from vehicle_sim.recorder.exit import destroy
from vehicle_sim.recorder.hosted import recorder_parameters
from vehicle_sim.recorder.node import Recorder
from vehicle_sim.recorder.pipe import FrameReader
from vehicle_sim.recorder.pipe_source import READ_BYTES, PipeSource
from vehicle_sim.recorder.tyre_stream import (
    StreamSource,
    stream_names,
    stream_sources,
    stream_topics,
)

SIGNAL_GRACE_S = 10.0  # wall time after a signal to wait for the end of the pipe
STREAM_GRACE_S = 5.0  # wall time after the end of the pipe to wait for the tyres' streams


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


class Stop:
    """When the recording stops: at the end of the pipe once the tyres' ``streams`` ended too
    (those connected; ``STREAM_GRACE_S`` after the pipe's end at the latest), or
    ``SIGNAL_GRACE_S`` after a signal."""

    def __init__(self, source: PipeSource, streams: Sequence[StreamSource] = ()) -> None:
        self._source, self._streams = source, streams
        self._signal_at: float | None = None
        self._ended_at: float | None = None

    def __call__(self) -> bool:
        """Whether to stop now."""
        if self._source.ended.is_set():
            if all(s.ended.is_set() or not s.connected.is_set() for s in self._streams):
                return True
            now = time.monotonic()
            if self._ended_at is None:
                self._ended_at = now
            return now - self._ended_at > STREAM_GRACE_S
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
    """Record from the pipe (and the tyres' streams) until it ends; the exit code (0, 1:
    failed, 2: not started)."""
    reader = FrameReader()
    node: Recorder | None = None
    sources: list[PipeSource] = []
    code = 0
    try:
        try:
            names, first = read_names(args.pipe, reader)
            streams = stream_names(args.params)
            fed = [*names.split('\n'), *(t for w in streams for t in stream_topics(w))]
            connected: list[StreamSource] = []
            node = Recorder(
                parameter_overrides=recorder_parameters(args.params),
                namespace=args.namespace,
                use_global_arguments=False,
                fed=fed,
                ready=lambda: all(s.connected.is_set() for s in connected),
            )
        except (VehicleSimError, BagError) as err:
            _say(args.status, f'recorder not started: {err}')
            return 2
        # Warnings only: its log is the chassis' stderr, whose last line is the chassis' own
        node.get_logger().set_level(LoggingSeverity.WARN)
        source = PipeSource(args.pipe, reader, node.feed)
        connected += stream_sources(streams, node.feed)
        sources = [source, *connected]
        source.start(first)
        node.run(Stop(source, connected))
        # Only a source that ended tells a failure (a pipe ending inside a frame); at the end
        # of the run the chassis' pipe is still open (it waits for the bag to be finalized: no
        # join, which would cost its whole timeout), a stream still open is cut by close()
        for each in sources:
            if each.ended.is_set() and each.error is not None:
                raise each.error
    except BagError as err:
        _say(args.status, f'recorder: {err}')
        code = 1
    finally:
        for each in sources:
            each.close()
        code = destroy(node, code, lambda text: _say(args.status, text))
    return code


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point (started by the chassis, not by hand): ``python -m
    vehicle_sim.recorder.pipe_recorder --pipe FD --params FILE [--status FD]``."""
    args = _parse(argv)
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
