"""A chunk's messages as arrays, one batch per channel: no Python object per message.

The message records of a chunk are found from the message index records that follow it (one per
channel: each message's log time and offset in the decompressed chunk), checked against the
chunk's bytes: every indexed record is a message of that channel lying inside the chunk, none
overlaps another, and what lies between them walks (:func:`vehicle_sim.bag.chunks.walk`) as
records that are not messages, ending exactly where the next indexed message starts. So the
records found are the ones a walk of the whole chunk finds, in the same order; a chunk without
such an index (a file cut after it, an index that does not check out) is walked whole. Each
channel's heads are then read as one NumPy structured array, and its payloads, when they all
have one size, as one ``(messages, size)`` byte array (the fixed-layout CDR messages of the
graph's topics); payloads of different sizes stay ``bytes``.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from typing import BinaryIO

import numpy as np
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, McapRecord
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import NDArray

from vehicle_sim.bag.chunks import HEAD, MESSAGE, content, walk

# A message record's head: opcode, length, channel id, sequence, log time, publish time.
_RECORD = np.dtype(
    {
        'names': ['opcode', 'length', 'channel', 'log_time'],
        'formats': ['u1', '<u8', '<u2', '<u8'],
        'offsets': [0, 1, HEAD.size, HEAD.size + 6],
        'itemsize': HEAD.size + MESSAGE.size,
    }
)
_INDEX_HEAD = struct.Struct('<HI')  # a message index: channel id, its entries' size [bytes]
_ENTRY = 16  # an entry: log time, offset (u64 each)

Wanted = Callable[[int], bool]  # whether a channel's messages are to be read, by its id


@dataclass(frozen=True)
class MessageBatch:
    """Messages of one channel read from one chunk, in file order."""

    channel_id: int
    log_time: NDArray[np.uint64]  # [ns], one per message
    payloads: NDArray[np.uint8] | list[bytes]  # (messages, size) if all of one size

    def __len__(self) -> int:
        return int(self.log_time.size)

    def rows(self) -> list[bytes]:
        """Each message's payload as ``bytes``."""
        if isinstance(self.payloads, list):
            return self.payloads
        return [row.tobytes() for row in self.payloads]


Item = McapRecord | MessageBatch  # what a chunk is read as


def peek_indexes(stream: BinaryIO, size: int) -> list[bytes]:
    """The bodies of the message index records at ``stream``'s position (after a chunk), up to
    the first other record or one that does not fit the file of ``size`` bytes; the stream is
    left where it was."""
    here = stream.tell()
    bodies = []
    try:
        while True:
            head = stream.read(HEAD.size)
            if len(head) < HEAD.size:
                break
            opcode, length = HEAD.unpack(head)
            if opcode != Opcode.MESSAGE_INDEX or length > size - stream.tell():
                break
            bodies.append(stream.read(length))
    finally:
        stream.seek(here)
    return bodies


def _indexed(bodies: list[bytes]) -> tuple[NDArray[np.uint64], NDArray[np.uint16]] | None:
    """(offsets, channel ids) of every entry of the message indexes ``bodies``; None if one
    does not read."""
    offsets, channels = [], []
    for body in bodies:
        if len(body) < _INDEX_HEAD.size:
            return None
        channel, length = _INDEX_HEAD.unpack_from(body)
        if length != len(body) - _INDEX_HEAD.size or length % _ENTRY:
            return None
        entries = np.frombuffer(body, dtype='<u8', offset=_INDEX_HEAD.size).reshape(-1, 2)
        offsets.append(entries[:, 1])
        channels.append(np.full(entries.shape[0], channel, dtype=np.uint16))
    if not offsets:
        return None
    return np.concatenate(offsets), np.concatenate(channels)


def _heads(buf: NDArray[np.uint8], starts: NDArray[np.int64]) -> NDArray[np.void]:
    """The message record heads at ``starts`` (each inside ``buf``)."""
    if starts.size == 0:
        return np.empty(0, dtype=_RECORD)
    window = sliding_window_view(buf, _RECORD.itemsize)
    return np.ascontiguousarray(window[starts]).reshape(-1).view(_RECORD)


def _from_index(
    data: bytes, buf: NDArray[np.uint8], bodies: list[bytes]
) -> tuple[NDArray[np.int64], list[tuple[int, McapRecord]]] | None:
    """Where the message records start and the other records (module docstring); None if
    the index does not account for the chunk's records exactly."""
    indexed = _indexed(bodies)
    if indexed is None:
        return None
    offsets, channels = indexed
    size = len(data)
    if offsets.size and (size < _RECORD.itemsize or offsets.max() > size - _RECORD.itemsize):
        return None
    order = np.argsort(offsets, kind='stable')
    starts = offsets[order].astype(np.int64)
    heads = _heads(buf, starts)
    lengths = heads['length']
    if np.any(heads['opcode'] != Opcode.MESSAGE) or np.any(lengths < MESSAGE.size):
        return None
    if np.any(lengths > size) or np.any(heads['channel'] != channels[order]):
        return None
    ends = starts + HEAD.size + lengths.astype(np.int64)
    if np.any(ends > size) or np.any(starts[1:] < ends[:-1]):
        return None
    gap_from = np.concatenate(([0], ends))
    gap_to = np.concatenate((starts, [size]))
    others: list[tuple[int, McapRecord]] = []
    for a, b in zip(*(x[gap_from != gap_to].tolist() for x in (gap_from, gap_to)), strict=True):
        try:
            messages, found = walk(data, a, b)
        except McapError:
            return None
        if messages:
            return None
        others += found
    return starts, others


def _batch(data: bytes, starts: NDArray[np.int64], heads: NDArray[np.void]) -> MessageBatch:
    """The batch of the messages at ``starts`` of ``data`` (heads ``heads``, one channel's)."""
    buf = np.frombuffer(data, dtype=np.uint8)
    first = starts + _RECORD.itemsize
    sizes = heads['length'].astype(np.int64) - MESSAGE.size
    payloads: NDArray[np.uint8] | list[bytes]
    if sizes.size and np.all(sizes == sizes[0]):
        size = int(sizes[0])
        if size:
            payloads = np.ascontiguousarray(sliding_window_view(buf, size)[first])
        else:
            payloads = np.zeros((sizes.size, 0), dtype=np.uint8)
    else:
        payloads = [data[a : a + n] for a, n in zip(first.tolist(), sizes.tolist(), strict=True)]
    return MessageBatch(int(heads['channel'][0]), heads['log_time'].copy(), payloads)


def _segment(data: bytes, starts: NDArray[np.int64], wanted: Wanted) -> list[MessageBatch]:
    """The batches of the consecutive message records at ``starts`` of ``data``, a channel's
    in the order its first message comes."""
    heads = _heads(np.frombuffer(data, dtype=np.uint8), starts)
    ids, first = np.unique(heads['channel'], return_index=True)
    found = []
    for channel in ids[np.argsort(first)].tolist():
        if wanted(channel):
            mine = np.flatnonzero(heads['channel'] == channel)
            found.append(_batch(data, starts[mine], heads[mine]))
    return found


def read(
    chunk: Chunk,
    indexes: list[bytes],
    channels: Mapping[int, Channel],
    topics: Collection[str] | None = None,
) -> list[Item]:
    """The records of ``chunk`` as :func:`vehicle_sim.bag.chunks.breakup` reads them, but each
    run of messages between two other records as a batch per channel, of ``topics`` only.

    Args:
        chunk: The chunk.
        indexes: The bodies of the message index records after it (:func:`peek_indexes`).
        channels: The channels known before the chunk (those it records are added).
        topics: The topics whose messages are read (None: all; a channel not known when its
            messages come is read whatever its topic).

    Returns:
        Schema and channel records and message batches, in the order of the chunk.

    Raises:
        McapError: A record is cut short (as ``breakup``), or the CRC or decompression fails."""
    data = content(chunk)
    buf = np.frombuffer(data, dtype=np.uint8)
    found = _from_index(data, buf, indexes) if indexes else None
    if found is None:
        positions, others = walk(data, 0, len(data))
        found = np.array(positions, dtype=np.int64), others
    starts, others = found
    known = {key: channel.topic for key, channel in channels.items()}

    def wanted(channel_id: int) -> bool:
        topic = known.get(channel_id)
        return topics is None or topic is None or topic in topics

    cuts = np.searchsorted(starts, [pos for pos, _ in others]).tolist()
    items: list[Item] = []
    begin = 0
    for cut, (_, record) in zip([*cuts, starts.size], [*others, (0, None)], strict=True):
        if cut > begin:
            items += _segment(data, starts[begin:cut], wanted)
        begin = cut
        if record is not None:
            items.append(record)
            if isinstance(record, Channel):
                known[record.id] = record.topic
    return items
