"""A chunk's records, read with :mod:`struct` over the decompressed bytes at once.

``mcap.stream_reader.breakup_chunk`` reads each record field by field through a stream object:
about 40 us per message, most of reading a 10 s bag of 110,000 messages. This reads the same
records (messages, schemas, channels; other opcodes skipped) from one ``bytes`` object and
checks the same things: the chunk's CRC and that every record lies inside the chunk.
:func:`walk` is the one reading of a chunk's record heads; :func:`breakup` makes mcap's records
of them, :mod:`vehicle_sim.bag.batches` a topic's messages as arrays.
"""

from __future__ import annotations

import struct
from io import BytesIO

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, McapRecord, Message, Schema
from mcap.stream_reader import get_chunk_data_stream

HEAD = struct.Struct('<BQ')  # opcode, record length
MESSAGE = struct.Struct('<HIQQ')  # channel id, sequence, log time, publish time
_OTHERS = {Opcode.CHANNEL: Channel.read, Opcode.SCHEMA: Schema.read}


def content(chunk: Chunk) -> bytes:
    """The chunk's records, decompressed, its CRC checked (mcap's errors if either fails)."""
    stream, size = get_chunk_data_stream(chunk, validate_crc=True)
    data: bytes = stream.read(size)
    return data


def walk(data: bytes, pos: int, end: int) -> tuple[list[int], list[tuple[int, McapRecord]]]:
    """Where the message records of ``data[pos:end]`` start, and its schema and channel records
    with where each starts.

    Args:
        data: A chunk's records, decompressed.
        pos: Where the first record starts.
        end: Where the last record must end.

    Returns:
        The message records' starts and the (start, record) of the others, in order.

    Raises:
        McapError: A record is cut short or does not end at or before ``end``."""
    messages: list[int] = []
    others: list[tuple[int, McapRecord]] = []
    while pos < end:
        if pos + HEAD.size > end:
            raise McapError(f'chunk record header cut short at byte {pos} of {end}')
        opcode, length = HEAD.unpack_from(data, pos)
        start = pos + HEAD.size
        after = start + length
        if after > end:
            raise McapError(f'chunk record of {length} bytes at byte {start} exceeds {end}')
        if opcode == Opcode.MESSAGE:
            if length < MESSAGE.size:
                raise McapError(f'message record of {length} bytes at byte {start}')
            messages.append(pos)
        elif opcode in _OTHERS:
            others.append((pos, _OTHERS[opcode](ReadDataStream(BytesIO(data[start:after])))))
        pos = after
    return messages, others


def breakup(chunk: Chunk) -> list[McapRecord]:
    """The records in ``chunk`` (decompressed, CRC checked); McapError if one is cut short."""
    data = content(chunk)
    starts, others = walk(data, 0, len(data))
    records: list[McapRecord] = []
    at = iter(others)
    other = next(at, None)
    for pos in starts:
        while other is not None and other[0] < pos:
            records.append(other[1])
            other = next(at, None)
        length = HEAD.unpack_from(data, pos)[1]
        channel_id, sequence, log_time, publish_time = MESSAGE.unpack_from(data, pos + HEAD.size)
        start = pos + HEAD.size + MESSAGE.size
        records.append(
            Message(
                channel_id=channel_id,
                log_time=log_time,
                data=data[start : pos + HEAD.size + length],
                publish_time=publish_time,
                sequence=sequence,
            )
        )
    if other is not None:
        records.append(other[1])
    records.extend(record for _, record in at)
    return records
