"""The MCAP side that the bag writer and ``bag recover`` share: profile, library string, the
chunk compressions, what is used of mcap's ``Writer``, typed, and :class:`MessageAppender`,
which adds many messages to its open chunk at once."""

from __future__ import annotations

import struct
from collections.abc import Sequence
from itertools import chain
from typing import Any, Protocol

from mcap import __version__ as mcap_version
from mcap.opcode import Opcode
from mcap.records import MessageIndex
from mcap.writer import CompressionType

from vehicle_sim.bag import chunks
from vehicle_sim.bag.compressions import COMPRESSION_NAMES

PROFILE = 'ros2'
LIBRARY = f'vehicle_sim bag writer (python mcap {mcap_version})'
COMPRESSIONS = {name: CompressionType[name.upper()] for name in COMPRESSION_NAMES}


class McapWriter(Protocol):
    """What is used of mcap's ``Writer``, typed (mcap annotates neither ``flush``, ``finish``
    nor what ``register_schema`` returns)."""

    def start(self, profile: str, library: str) -> None:
        """Write the magic and the header."""

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Add a metadata record."""

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Add a schema.

        Args:
            name: The message type, ``pkg/msg/Name``.
            encoding: The schema encoding (``ros2msg``).
            data: The schema text.

        Returns:
            The schema's id."""

    def register_channel(
        self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str]
    ) -> int:
        """Add a channel.

        Args:
            topic: The topic name.
            message_encoding: The message encoding (``cdr``).
            schema_id: The id ``register_schema`` returned.
            metadata: The channel's metadata (QoS profiles, type hash).

        Returns:
            The channel's id."""

    def add_message(
        self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int
    ) -> None:
        """Add a message to the current chunk.

        Args:
            channel_id: The id ``register_channel`` returned.
            log_time: When it was recorded [ns].
            data: The serialized message.
            publish_time: When it was published [ns].
            sequence: Its sequence number in the channel."""

    def flush(self) -> None:
        """Write the current chunk out."""

    def finish(self) -> None:
        """Write the last chunk, the summary and the footer."""


# A Message record's head: the record head (opcode, length [bytes]) then the message's fields
# (channel id, sequence, log time [ns], publish time [ns]), as mcap's ``Message.write`` packs
# it (the data follows); the two layouts are the reader's (:mod:`.chunks`).
_MESSAGE_HEAD = struct.Struct(chunks.HEAD.format + chunks.MESSAGE.format.lstrip('<'))
MESSAGE_OVERHEAD = _MESSAGE_HEAD.size  # bytes of a message record besides its data (31)
_HEAD_REST = MESSAGE_OVERHEAD - 9  # the record length counts what follows opcode and length


class _PackedIndex(MessageIndex):
    """A chunk's message index of one channel, written as mcap's ``MessageIndex.write`` writes
    it (channel id, length, (log time, offset) pairs) but its pairs in one ``struct.pack``."""

    def write(self, stream: Any) -> None:
        """Write the record to mcap's ``RecordBuilder`` ``stream``."""
        records = self.records
        stream.start_record(Opcode.MESSAGE_INDEX)
        stream.write2(self.channel_id)
        stream.write4(len(records) * 16)
        stream.write(struct.pack(f'<{2 * len(records)}Q', *chain.from_iterable(records)))
        stream.finish_record()


class MessageAppender:
    """Adds messages to the open chunk of mcap's ``Writer`` ``writer`` many at a time.

    ``Writer.add_message`` costs about 5 us of Python per message (a ``Message`` record, a
    dozen small writes, the index and statistics updated one by one). :meth:`add` writes the
    same records (sequence 0, publish time = log time) into the chunk in one buffer write and
    updates the chunk's message index (written at the chunk's end in one ``struct.pack`` per
    channel, not two writes per message) and the file's statistics as ``add_message`` would, so
    the file is byte for byte the one ``add_message`` writes (``test/bag/test_mcap_writer.py``
    checks it against mcap's own). It reaches into the ``Writer``'s chunk builder and
    statistics; with an mcap that has them under other names, or with a ``writer`` that chunks
    on its own (its ``chunk_size`` reached: the caller's job here), it falls back to
    ``add_message`` per message.
    """

    def __init__(self, writer: Any, *, bulk: bool = True) -> None:
        self._writer = writer
        self._stats = getattr(writer, '_Writer__statistics', None)
        self._chunk = getattr(writer, '_Writer__chunk_builder', None)
        record_writer = getattr(self._chunk, 'record_writer', None)
        self.bulk = bulk and all(
            hasattr(holder, name)
            for holder, name in (
                (self._stats, 'channel_message_counts'),
                (record_writer, '_buffer'),
                (self._chunk, 'message_indices'),
                (self._chunk, 'num_messages'),
            )
        )

    def add(
        self, channel_ids: Sequence[int], log_times: Sequence[int], datas: Sequence[bytes]
    ) -> None:
        """Add messages (channel id, log time [ns] = publish time, data; sequence 0), in order.

        Args:
            channel_ids: Each message's channel (ids the ``Writer`` registered).
            log_times: Each one's log time, also its publish time [ns].
            datas: Each one's serialized bytes."""
        if not log_times:
            return
        if not self.bulk:
            add = self._writer.add_message
            for channel_id, log_time, data in zip(channel_ids, log_times, datas, strict=True):
                add(channel_id, log_time, data, log_time, 0)
            return
        chunk, stats = self._chunk, self._stats
        assert chunk is not None and stats is not None
        buffer = chunk.record_writer._buffer  # private: see the class docstring
        offset = buffer.tell()
        indices = chunk.message_indices
        counts = stats.channel_message_counts
        pack, opcode, rest = _MESSAGE_HEAD.pack, int(Opcode.MESSAGE), _HEAD_REST
        parts: list[bytes] = []
        for channel_id, log_time, data in zip(channel_ids, log_times, datas, strict=True):
            index = indices.get(channel_id)
            if index is None:
                index = indices[channel_id] = _PackedIndex(channel_id=channel_id, records=[])
            index.records.append((log_time, offset))
            size = len(data)
            parts += (pack(opcode, rest + size, channel_id, 0, log_time, log_time), data)
            offset += MESSAGE_OVERHEAD + size
            counts[channel_id] += 1
        buffer.write(b''.join(parts))
        low, high = min(log_times), max(log_times)
        for span, count in ((chunk, 'num_messages'), (stats, 'message_count')):
            before = getattr(span, count)
            span.message_start_time = min(span.message_start_time, low) if before else low
            span.message_end_time = max(span.message_end_time, high)
            setattr(span, count, before + len(log_times))
