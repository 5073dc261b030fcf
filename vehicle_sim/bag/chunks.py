"""A chunk's records, read with :mod:`struct` over the decompressed bytes at once.

``mcap.stream_reader.breakup_chunk`` reads each record field by field through a stream object:
about 40 us per message, most of reading a 10 s bag of 110,000 messages. This reads the same
records (messages, schemas, channels; other opcodes skipped) from one ``bytes`` object and
checks the same things: the chunk's CRC and that every record lies inside the chunk.
"""

from __future__ import annotations

import struct
from io import BytesIO

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, McapRecord, Message, Schema
from mcap.stream_reader import get_chunk_data_stream

_HEAD = struct.Struct('<BQ')  # opcode, record length
_MESSAGE = struct.Struct('<HIQQ')  # channel id, sequence, log time, publish time
_OTHERS = {Opcode.CHANNEL: Channel.read, Opcode.SCHEMA: Schema.read}


def breakup(chunk: Chunk) -> list[McapRecord]:
    """The records in ``chunk`` (decompressed, CRC checked); McapError if one is cut short."""
    stream, size = get_chunk_data_stream(chunk, validate_crc=True)
    data = stream.read(size)
    records: list[McapRecord] = []
    pos = 0
    while pos < size:
        if pos + _HEAD.size > size:
            raise McapError(f'chunk record header cut short at byte {pos} of {size}')
        opcode, length = _HEAD.unpack_from(data, pos)
        start = pos + _HEAD.size
        pos = start + length
        if pos > size:
            raise McapError(f'chunk record of {length} bytes at byte {start} exceeds {size}')
        if opcode == Opcode.MESSAGE:
            if length < _MESSAGE.size:
                raise McapError(f'message record of {length} bytes at byte {start}')
            channel_id, sequence, log_time, publish_time = _MESSAGE.unpack_from(data, start)
            records.append(
                Message(
                    channel_id=channel_id,
                    log_time=log_time,
                    data=data[start + _MESSAGE.size : pos],
                    publish_time=publish_time,
                    sequence=sequence,
                )
            )
        elif opcode in _OTHERS:
            records.append(_OTHERS[opcode](ReadDataStream(BytesIO(data[start:pos]))))
    return records
