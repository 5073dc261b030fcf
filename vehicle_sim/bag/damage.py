"""What a damaged MCAP file lost: :class:`Damage` and the chunk-index reads behind it.

Helpers of :class:`vehicle_sim.bag.scan.McapScan`: a chunk of a finished file is found by the
summary's chunk index (offset, length, log-time span) and counted by its message index records.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import KW_ONLY, dataclass
from io import BytesIO
from typing import BinaryIO

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import Chunk, ChunkIndex, McapRecord, MessageIndex
from mcap.summary import Summary

from vehicle_sim.bag.chunks import breakup


@dataclass
class Damage:
    """A record of the data section that does not read: a corrupted chunk and what it held.

    ``offset`` [bytes] is where the record starts in the file; the log-time span [ns] comes
    from the chunk's own header (or the summary's chunk index) and ``message_count`` from its
    message index records; each is None where that is unreadable too.
    """

    offset: int
    why: str
    _: KW_ONLY
    chunk: bool = True
    start_ns: int | None = None
    end_ns: int | None = None
    message_count: int | None = None

    def lost(self) -> str:
        """What was lost, e.g. ``log time 0.08 .. 0.11 s, 24 messages``."""
        parts = []
        if self.start_ns is not None and self.end_ns is not None:
            parts.append(f'log time {self.start_ns / 1e9:.9g} .. {self.end_ns / 1e9:.9g} s')
        count = '?' if self.message_count is None else str(self.message_count)
        return ', '.join([*parts, f'{count} messages'])

    def describe(self) -> str:
        """``corrupted chunk at offset N (why): log time a .. b s, M messages lost``."""
        text = f'corrupted {"chunk" if self.chunk else "record"} at offset {self.offset}'
        return f'{text} ({self.why}): {self.lost()} lost' if self.chunk else f'{text} ({self.why})'


def uncounted(lost: Damage) -> Damage | None:
    """``lost`` if its message count is still to be taken from the message indexes after it."""
    return lost if lost.chunk and lost.message_count is None else None


def count_index(body: bytes, lost: Damage) -> None:
    """Add the entries of a message index record (``body``) to ``lost``'s message count."""
    try:
        entries = MessageIndex.read(ReadDataStream(BytesIO(body))).records
    except (McapError, struct.error, ValueError, OverflowError):
        return
    lost.message_count = (lost.message_count or 0) + len(entries)


def indexed_loss(stream: BinaryIO, entry: ChunkIndex, why: str, size: int) -> Damage:
    """A lost chunk as the chunk index lists it, counted from its message index records.

    Args:
        stream: The open MCAP file.
        entry: The chunk's index record.
        why: Why the chunk does not read.
        size: The file's size [bytes].

    Returns:
        The loss, with the messages its index records count."""
    lost = Damage(
        entry.chunk_start_offset,
        why,
        start_ns=entry.message_start_time,
        end_ns=entry.message_end_time,
    )
    here = stream.tell()
    for offset in entry.message_index_offsets.values():
        if offset + 9 > size:
            break
        stream.seek(offset)
        head = stream.read(9)
        if len(head) < 9:
            break
        opcode, length = struct.unpack('<BQ', head)
        if opcode != Opcode.MESSAGE_INDEX or length > size - offset - 9:
            break
        count_index(stream.read(length), lost)
    stream.seek(here)
    return lost


def read_indexed(stream: BinaryIO, entry: ChunkIndex) -> tuple[list[McapRecord] | None, str]:
    """The records of the chunk at ``entry``'s offset and length, or None; and what is
    wrong with its header ('' if nothing)."""
    stream.seek(entry.chunk_start_offset)
    head = stream.read(9)
    body = stream.read(max(0, entry.chunk_length - 9))
    opcode, length = struct.unpack('<BQ', head) if len(head) == 9 else (-1, -1)
    why = ''
    if (opcode, length) != (Opcode.CHUNK, entry.chunk_length - 9):
        why = f'chunk header damaged (opcode 0x{opcode & 0xFF:02x}, length {length})'
    try:
        chunk = Chunk.read(ReadDataStream(BytesIO(body)))
        if why and chunk.uncompressed_crc == 0:
            return None, f'{why}; no CRC to check its data'
        return breakup(chunk), why
    except Exception as err:  # any decode failure loses the chunk
        return None, '; '.join(filter(None, (why, f'{type(err).__name__}: {err}')))


FOOTER_RECORD = 9 + 20  # opcode, length, summary_start, summary_offset_start, summary_crc
MAGIC_SIZE = 8


def read_summary(stream: BinaryIO, size: int) -> tuple[Summary | None, Damage | None]:
    """The summary of the finished MCAP file ``stream`` (``size`` bytes), if its CRC holds;
    else None and what is wrong (None too if the file has no summary). Position kept."""
    here = stream.tell()
    footer = size - MAGIC_SIZE - FOOTER_RECORD
    try:
        stream.seek(max(footer, 0))
        head = stream.read(FOOTER_RECORD)
        if footer < MAGIC_SIZE or len(head) < FOOTER_RECORD:
            return None, None
        opcode, length, start, _, crc = struct.unpack('<BQQQI', head)
        if opcode != Opcode.FOOTER or length != FOOTER_RECORD - 9 or start >= footer:
            return None, Damage(footer, 'footer unreadable: summary not used', chunk=False)
        if start == 0:
            return None, None
        stream.seek(start)
        if crc != 0 and zlib.crc32(stream.read(size - MAGIC_SIZE - 4 - start)) != crc:
            why = 'summary section CRC mismatch: summary not used'
            return None, Damage(start, why, chunk=False)
        stream.seek(0)
        return SeekingReader(stream, record_size_limit=size).get_summary(), None
    except Exception as err:  # any failure: the summary is unusable
        why = f'summary unreadable ({type(err).__name__}: {err})'
        return None, Damage(footer, why, chunk=False)
    finally:
        stream.seek(here)
