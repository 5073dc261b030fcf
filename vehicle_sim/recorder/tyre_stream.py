"""The tyres' recorded messages handed to the piped recorder through a stream of their own.

With ``--recorder piped`` and the tyres on this host, the launcher starts each tyre as
:class:`StreamingTyre` with ``record_stream:=NAME`` and lists the names in the recorder's
parameters file (``TYRE_STREAMS_KEY``: wheel -> name). The tyre listens on the abstract Unix socket
NAME (:func:`address`: no file, gone with the process) from its start; the piped recorder
process connects to it (:class:`StreamSource`, retrying until the tyre listens) and reports
ready only once every stream is connected. Every slip and wheel state the tyre publishes
(``stream_topics``) it also frames (:class:`~vehicle_sim.recorder.pipe.FrameWriter`, the
chassis' framing: the topic names first, then each message's bytes as published), and every
``FLUSH_EVERY`` steps, at the end of the run and at its exit, the frames go to the stream in
one write. So those topics have no reader of the recorder's over DDS (their publishes no
remote delivery), and the recorder writes the same bytes with the same log times (from their
stamps, as from DDS). A stream full blocks the tyre: the flow control of a recorder that falls
behind, as the chassis' pipe. A recorder gone (its stream broken) leaves the tyre stepping
(the chassis ends the run with the recorder's error).

A tyre started without the parameter (``ros2 run``, ``ros2 launch``, a tyre on another host)
is the plain tyre node, and the recorder reads its topics from DDS as before.
"""

from __future__ import annotations

import contextlib
import socket
import sys
import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from vehicle_sim.errors import ParameterError
from vehicle_sim.graph import topics
from vehicle_sim.graph.process import TYRE_STREAM_PARAM as PARAM
from vehicle_sim.graph.process import TYRE_STREAMS_KEY as STREAMS
from vehicle_sim.nodes.lockstep import run_node
from vehicle_sim.nodes.ros_params import declare
from vehicle_sim.nodes.tyre import TyreNode
from vehicle_sim.recorder.feed import Feed
from vehicle_sim.recorder.pipe import FLUSH_EVERY, FrameReader, FrameWriter
from vehicle_sim.recorder.pipe_source import PipeSource
from vehicle_sim.recorder.tee import tee
from vehicle_sim.yaml_file import read_yaml

ACCEPT_TIMEOUT_S = 30.0  # wall time a tyre waits at step 0 for its recorder's connection
CONNECT_RETRY_S = 0.02  # wall time between the recorder's attempts to connect


def address(name: str) -> str:
    """The abstract Unix socket address of stream ``name`` (Linux: a leading NUL byte)."""
    return '\0' + name


def stream_topics(wheel: str) -> tuple[str, ...]:
    """The topics a tyre of ``wheel`` streams: its slip and wheel state (the chassis pipes its
    force)."""
    return topics.tyre_slip(wheel), topics.wheel_joint_state(wheel)


def stream_names(path: str) -> dict[str, str]:
    """The tyre streams (wheel -> name) of the recorder's parameters file ``path`` ({}: none)."""
    values = read_yaml(Path(path), ParameterError, f'recorder parameters {path}')
    streams = values.get(STREAMS, {}) if isinstance(values, dict) else {}
    if not isinstance(streams, dict) or not set(streams) <= set(topics.WHEELS):
        raise ParameterError(f'{path}: {STREAMS} = {streams!r}, must map front/rear to names')
    return {str(wheel): str(name) for wheel, name in streams.items()}


class StreamServer:
    """The tyre's side: listens on stream ``name`` at once, accepts its recorder at the first
    :meth:`flush`, frames what is put (messages of ``names``)."""

    def __init__(self, name: str, names: tuple[str, ...]) -> None:
        self.name = name
        self._listener: socket.socket | None = socket.socket(
            socket.AF_UNIX, socket.SOCK_STREAM | socket.SOCK_CLOEXEC
        )
        try:
            self._listener.bind(address(name))
            self._listener.listen(1)
        except OSError as err:
            self._listener.close()
            raise ParameterError(f'parameter {PARAM} = {name!r}: cannot listen: {err}') from err
        self._writer = FrameWriter(None, names)
        self.topics = self._writer.topics
        self.open = True  # False once the stream ended (closed, or its recorder gone)

    def put(self, topic: str, data: bytes) -> None:
        """Frame one serialized message of ``topic`` (dropped once the stream ended)."""
        if self.open:
            self._writer.put(topic, data)

    def flush(self) -> None:
        """Write what was framed (the first time, accept the recorder's connection first:
        TimeoutError after ``ACCEPT_TIMEOUT_S``). A recorder gone ends the stream quietly: the
        chassis fails the run with the recorder's error."""
        if not self.open:
            return
        if self._listener is not None:
            self._accept()
        try:
            self._writer.flush()
        except OSError:  # BrokenPipeError, ConnectionResetError: the recorder is gone
            self.close()

    def _accept(self) -> None:
        listener = self._listener
        assert listener is not None
        listener.settimeout(ACCEPT_TIMEOUT_S)
        try:
            conn, _ = listener.accept()
        except TimeoutError:
            raise TimeoutError(
                f'no recorder connected to stream {self.name!r} within {ACCEPT_TIMEOUT_S:g} s'
            ) from None
        finally:
            listener.close()
            self._listener = None
        conn.settimeout(None)  # blocking: a full stream holds the tyre
        self._writer.attach(conn.detach())

    def close(self) -> None:
        """Write what is left (if connected), end the stream; safe twice."""
        self.open = False
        if self._listener is not None:
            self._listener.close()
            self._listener = None
        with contextlib.suppress(OSError):  # the recorder gone (a reset connection)
            self._writer.close()


class StreamingTyre(TyreNode):
    """The tyre node that also hands its slips and wheel states to its recorder's stream."""

    def __init__(self, **node_options: Any) -> None:
        """``node_options`` as :class:`~vehicle_sim.nodes.tyre.TyreNode`'s."""
        super().__init__(**node_options)
        name = declare(self, {PARAM: ('', "the piped recorder's stream (set by the launcher)")})
        if not isinstance(name[PARAM], str) or not name[PARAM]:
            raise ParameterError(f'parameter {PARAM}: required (a stream name)')
        self.stream = StreamServer(name[PARAM], stream_topics(self.wheel))
        tee([self], self.stream)

    def _on_inputs(self, data: bytes) -> None:
        """Step (:class:`~vehicle_sim.nodes.tyre.TyreNode`), writing the stream at step 0 and
        every ``FLUSH_EVERY`` steps."""
        before = self.next_k
        super()._on_inputs(data)
        if self.next_k != before and before % FLUSH_EVERY == 0:
            self.stream.flush()

    def run(self) -> int:
        """Step until the run ends (:class:`~vehicle_sim.nodes.tyre.TyreNode`), then write the
        rest of the stream."""
        code = super().run()
        self.stream.flush()
        return code

    def destroy_node(self) -> None:
        """End the stream (what is framed is written), then destroy the node."""
        self.stream.close()
        super().destroy_node()


class StreamSource(PipeSource):
    """The recorder's side of a tyre's stream ``name``: connects (retrying until the tyre
    listens, or :meth:`close`), then reads it into ``feed`` as a pipe
    (:class:`~vehicle_sim.recorder.pipe_source.PipeSource`).
    ``connected`` is set once connected."""

    def __init__(self, name: str, feed: Feed) -> None:
        super().__init__(-1, FrameReader(), feed, label=f'tyre stream {name!r}')
        self.name = name
        self.connected = threading.Event()
        self._sock: socket.socket | None = None
        self._stop = threading.Event()

    def _run(self) -> None:
        sock = self._connect()
        if sock is None:
            self.ended.set()
            return
        self._sock, self._fd = sock, sock.fileno()
        self.connected.set()
        super()._run()

    def _connect(self) -> socket.socket | None:
        """Connect to the tyre's stream; None once closed before."""
        while not self._stop.is_set():
            sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM | socket.SOCK_CLOEXEC)
            try:
                sock.connect(address(self.name))
                return sock
            except OSError:  # not listening yet (ECONNREFUSED)
                sock.close()
            self._stop.wait(CONNECT_RETRY_S)
        return None

    def close(self) -> None:
        """Hand in nothing more, stop connecting, end the stream (the tyre sees it gone)."""
        super().close()
        self._stop.set()
        if self._sock is not None:
            try:
                self._sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass


def stream_sources(streams: Mapping[str, str], feed: Feed) -> list[StreamSource]:
    """A started :class:`StreamSource` per tyre stream of ``streams`` (wheel -> name)."""
    sources = [StreamSource(name, feed) for name in streams.values()]
    for source in sources:
        source.start()
    return sources


def main(args: list[str] | None = None) -> int:
    """Entry point: the tyre streaming to the piped recorder (``-p record_stream:=NAME``)."""
    return run_node('tyre', StreamingTyre, args)


if __name__ == '__main__':
    sys.exit(main())
