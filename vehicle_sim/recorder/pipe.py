"""Messages through a pipe: the framing between a chassis and its recorder process (no ROS).

The chassis that records through a pipe (:mod:`.piped`) hands every message it publishes or
receives on a recorded topic to a :class:`FrameWriter`, which queues it; once per ``flush``
(every few steps) the queue is framed and goes to the pipe in one ``os.write``. The recorder
process (:mod:`.pipe_recorder`) reads the pipe in chunks of any size and a
:class:`FrameReader` cuts them back into messages.

A frame is a header (``HEADER``: the topic's index, uint16, and the payload's length [bytes],
uint32, little-endian) and the payload. The first frame (index ``NAMES_INDEX``) carries the
topic names, one a line, in index order: the writer alone defines the numbering. Log times are
not sent: the recorder derives them from the bytes as it does for what it reads from DDS (one
rule for both). A pipe blocks its writer when full: that is the flow control of a recorder
that falls behind (the chassis' window on the recorder's progress bounds what is in flight).
"""

from __future__ import annotations

import contextlib
import os
import struct
from collections.abc import Sequence

from vehicle_sim.errors import BagError

HEADER = struct.Struct('<HI')  # topic index, payload length [bytes]
NAMES_INDEX = 0xFFFF  # the first frame: the topic names
PIPE_BYTES = 1 << 20  # the pipe's buffer asked for (Linux F_SETPIPE_SZ; the default is 64 KiB)
_F_SETPIPE_SZ = 1031  # fcntl.F_SETPIPE_SZ (Python >= 3.10 names it on Linux only)


def widen(fd: int, size: int = PIPE_BYTES) -> int:
    """Ask for a pipe buffer of ``size`` bytes on pipe ``fd``; the size it got (0: unknown)."""
    try:
        import fcntl

        return fcntl.fcntl(fd, getattr(fcntl, 'F_SETPIPE_SZ', _F_SETPIPE_SZ), size)
    except (ImportError, OSError):
        return 0


class FrameWriter:
    """Frames messages of ``names`` (topics) into a buffer; :meth:`flush` writes it to ``fd``."""

    def __init__(self, fd: int, names: Sequence[str]) -> None:
        self._fd: int | None = fd
        self._index = {name: i for i, name in enumerate(names)}
        self.topics = frozenset(names)
        table = '\n'.join(names).encode()
        self._head = HEADER.pack(NAMES_INDEX, len(table)) + table  # written with the first flush
        # (topic, data) in the order put: framed at the flush, not per message (a put is on the
        # chassis' critical path: the forces it receives, the /clock before the tyre inputs)
        self._queued: list[tuple[str, bytes]] = []
        self.bytes_written = 0

    def put(self, topic: str, data: bytes) -> None:
        """Queue one serialized message of ``topic`` (one of ``names``; KeyError at the flush
        otherwise)."""
        self._queued.append((topic, data))

    def _frames(self) -> bytes:
        """What was put since the last flush, framed (the topic names first, once)."""
        index, pack = self._index, HEADER.pack
        queued, self._queued = self._queued, []
        parts = [self._head] if self._head else []
        self._head = b''
        for topic, data in queued:
            parts += (pack(index[topic], len(data)), data)
        return b''.join(parts)

    def flush(self) -> None:
        """Write what was put since the last flush, in one buffer (blocks while the pipe is
        full); BrokenPipeError once the reader is gone."""
        if not (self._queued or self._head) or self._fd is None:
            return
        view = memoryview(self._frames())
        while view:  # a pipe takes a large buffer in parts only when a signal interrupts
            sent = os.write(self._fd, view)
            self.bytes_written += sent
            view = view[sent:]

    def close(self) -> None:
        """Flush what is left (unless the reader is gone), then close the pipe; safe twice."""
        fd = self._fd
        if fd is None:
            return
        try:
            with contextlib.suppress(BrokenPipeError):
                self.flush()
        finally:
            self._fd = None
            self._queued, self._head = [], b''
            os.close(fd)


class FrameReader:
    """Cuts chunks read from a pipe (of any size) back into (topic, payload) messages."""

    def __init__(self) -> None:
        self._rest = b''  # the start of a frame not complete yet
        self.names: tuple[str, ...] | None = None

    def feed(self, chunk: bytes) -> list[tuple[str, bytes]]:
        """The messages completed by ``chunk``; a partial frame waits for the next chunk.

        Raises:
            BagError: A frame of an unknown topic index, or before the topic names."""
        data = self._rest + chunk if self._rest else chunk
        out: list[tuple[str, bytes]] = []
        at, size, head = 0, len(data), HEADER.size
        unpack = HEADER.unpack_from
        names = self.names
        while size - at >= head:
            index, length = unpack(data, at)
            end = at + head + length
            if end > size:
                break
            payload = data[at + head : end]
            at = end
            if index == NAMES_INDEX:
                names = self.names = tuple(payload.decode().split('\n')) if payload else ()
            elif names is None or index >= len(names):
                self._rest = b''
                known = 'no topic names yet' if names is None else f'{len(names)} topics'
                raise BagError(f'recorder pipe: frame of topic index {index} ({known})')
            else:
                out.append((names[index], payload))
        self._rest = data[at:]
        return out

    def pending(self) -> int:
        """Bytes of a frame begun but not complete."""
        return len(self._rest)

    def finish(self) -> None:
        """At the end of the pipe: BagError if it ended inside a frame (the writer died while
        writing it: what came before is whole, that frame is lost)."""
        if self._rest:
            raise BagError(
                f'recorder pipe: ended inside a frame ({len(self._rest)} bytes of it); '
                'the messages before it are recorded'
            )
