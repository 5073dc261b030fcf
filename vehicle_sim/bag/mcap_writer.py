"""The MCAP side that the bag writer and ``bag recover`` share: profile, library string, the
chunk compressions, what is used of mcap's ``Writer``, typed, and a message record's size."""

from __future__ import annotations

import struct
from typing import Protocol

from mcap import __version__ as mcap_version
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
