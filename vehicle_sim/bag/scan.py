"""McapScan: a sequential read of one MCAP file, record by record (no summary needed).

Reading stops cleanly before the first incomplete record or chunk of a file cut short by a
crash, or at zeros a crash appended (:attr:`McapScan.truncated`). A chunk whose data does not
read (CRC or decompression error) is skipped by its length and listed in :attr:`McapScan.damage`
with its log-time span and message count. In a finished file the summary's chunk index finds
chunks behind a damaged header (opcode or length) and bounds a damaged length; such a chunk is
kept if its CRC holds. A length beyond the end of an unfinished file is a truncation. Input that
is not an MCAP ros2 / cdr file raises BagError.
"""

from __future__ import annotations

import bisect
import os
import struct
from collections.abc import Callable, Collection, Generator, Iterator, Mapping
from dataclasses import dataclass, field
from enum import Enum
from io import BytesIO
from pathlib import Path
from typing import BinaryIO, Literal, cast

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Message,
    Metadata,
    Schema,
)
from mcap.summary import Summary

from vehicle_sim.bag import batches, metadata
from vehicle_sim.bag.batches import Item, MessageBatch
from vehicle_sim.bag.chunks import breakup
from vehicle_sim.bag.damage import (
    FOOTER_RECORD,
    Damage,
    count_index,
    indexed_loss,
    read_indexed,
    read_summary,
    uncounted,
)
from vehicle_sim.errors import BagError
from vehicle_sim.input_files import regular_file

MAGIC = b'\x89MCAP0\r\n'
CLEAN_END = 'file ends before footer'  # McapScan.error of a file cut between two records
# Keyed by Opcode, an IntEnum: a record head's plain int opcode finds its parser.
_PARSERS: Mapping[int, Callable[[ReadDataStream], McapRecord]] = {
    Opcode.HEADER: Header.read, Opcode.FOOTER: Footer.read, Opcode.SCHEMA: Schema.read,
    Opcode.CHANNEL: Channel.read, Opcode.CHUNK: Chunk.read, Opcode.METADATA: Metadata.read,
    Opcode.DATA_END: DataEnd.read,
}  # fmt: skip


class _Step(Enum):
    """What a step of the scan tells its loop: go on with the next record, or stop reading."""

    NEXT = 'next'
    END = 'end'


@dataclass
class McapScan:
    """Sequential read of one MCAP file, tolerant of a truncated tail and corrupted chunks.

    Iterate :meth:`records` (schemas, channels, messages, metadata; chunks are unpacked) or
    :meth:`batches` (the same, a chunk's messages in batches); afterwards ``truncated`` tells
    whether the file ended before its footer, ``finalized`` whether the footer was reached,
    ``compression`` the first chunk's compression, ``damage`` lists the records that did not
    read (skipped: reading goes on after them) and ``orphans`` counts the messages dropped
    because their channel record is lost.
    """

    path: Path
    truncated: bool = False
    finalized: bool = False
    compression: str | None = None
    header: Header | None = None
    error: str = ''
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    damage: list[Damage] = field(default_factory=list)
    orphans: int = 0
    _size: int = 0
    _tail_magic: bool = False  # the file ends in the magic: it was finished
    _summary: Summary | Literal[False] | None = None  # False: read, but unreadable
    _chunks_read: set[int] = field(default_factory=set)
    _index: dict[int, ChunkIndex] | None = None
    _starts: list[int] | None = None
    _counting: Damage | None = None  # a lost chunk whose message indexes follow
    _in_summary: bool = False  # after the data end: only the footer is read (the rest is index)
    _batched: tuple[Collection[str] | None] | None = None  # batches(topics): (topics,)

    def _stop(self, why: str) -> None:
        self.truncated = True
        self.error = why

    def records(self) -> Iterator[McapRecord]:
        """The file's records in order; BagError if it cannot be opened or is not MCAP."""
        self._batched = None
        return cast(Iterator[McapRecord], self._read())

    def batches(self, topics: Collection[str] | None = None) -> Iterator[Item]:
        """As :meth:`records`, a chunk's messages of ``topics`` (None: all) in a
        :class:`~vehicle_sim.bag.batches.MessageBatch` per channel (those of a chunk found
        behind a damaged header: one by one)."""
        self._batched = (topics,)
        return self._read()

    def _read(self) -> Iterator[Item]:
        try:
            stream: BinaryIO = open(regular_file(self.path, BagError, 'MCAP file'), 'rb')
        except OSError as err:
            raise BagError(f'cannot open {self.path}: {err}') from err
        with stream:
            magic = stream.read(len(MAGIC))
            if magic != MAGIC[: len(magic)]:
                raise BagError(f'{self.path} is not an MCAP file (bad magic {magic!r})')
            if len(magic) < len(MAGIC):
                self._stop('file ends inside the magic')
                return
            self._size = os.fstat(stream.fileno()).st_size
            stream.seek(-len(MAGIC), os.SEEK_END)
            self._tail_magic = stream.read(len(MAGIC)) == MAGIC
            stream.seek(len(MAGIC))
            yield from self._records(stream)
            if self.finalized:
                yield from self._missed_chunks(stream)

    def _records(self, stream: BinaryIO) -> Iterator[Item]:
        self._counting, self._in_summary = None, False
        while True:
            offset = stream.tell()
            head = stream.read(9)
            if len(head) < 9:
                self._stop('file ends between records' if head else CLEAN_END)
                return
            opcode, length = struct.unpack('<BQ', head)
            if offset == len(MAGIC) and opcode != Opcode.HEADER:
                first = f'the first record has opcode 0x{opcode:02x}, expected a header 0x01'
                raise BagError(f'{self.path} is not an MCAP file ({first})')
            jumped = self._jump(stream, offset, opcode, length)
            if jumped is _Step.END:
                return
            if jumped is _Step.NEXT:
                continue
            if self._in_summary and opcode != Opcode.FOOTER:
                stream.seek(length, os.SEEK_CUR)
                continue
            if opcode == Opcode.MESSAGE_INDEX and self._counting is not None:
                count_index(stream.read(length), self._counting)
                continue
            self._counting = None
            record = self._parse(stream, offset, opcode, length)
            if record is None:
                continue
            inner = self._unpack(record, stream, offset, length)
            if inner is _Step.END:
                return
            if inner is not _Step.NEXT:
                yield from self._emit(inner, stream)

    def _jump(self, stream: BinaryIO, offset: int, opcode: int, length: int) -> _Step | None:
        """Skip what the chunk index or the file size says is damaged: ``_Step.NEXT`` (the stream
        is at the next record), ``_Step.END`` (nothing more is readable) or None (read it)."""
        left = self._size - offset - 9
        inside = self._chunk_around(stream, offset)
        if inside is not None:
            # a damaged length before landed in a chunk: skip it (read at the end)
            why = f'a record length before it leads into the chunk at offset {inside}'
            self.damage.append(Damage(offset, why, chunk=False))
            stream.seek(inside + self._chunk_at(stream)[inside].chunk_length)
            return _Step.NEXT
        indexed = self._chunk_at(stream).get(offset)
        if indexed is not None and (opcode, length) != (Opcode.CHUNK, indexed.chunk_length - 9):
            # a damaged chunk header: the chunk index knows where it ends (read at the end)
            stream.seek(offset + indexed.chunk_length)
            return _Step.NEXT
        # No record is nine zero bytes (opcode 0x00 is reserved): zeros a crash left appended
        # (1 GB of them took minutes, 9 bytes at a time). An unfinished file is cut there.
        zeros = (opcode, length) == (0, 0)
        if length > left or zeros:
            # A killed recorder cuts the last record; with the end magic in place the
            # file was finished, so the length itself is damaged.
            if not self._tail_magic:
                cut = f'record 0x{opcode:02x} cut short ({left} of {length} bytes)'
                self._stop(
                    f'zero-filled from offset {offset}, read as cut there' if zeros else cut
                )
                return _Step.END
            why = 'zero-filled' if zeros else f'length {length} > {left} left'
            lost = self._lost_at(stream, offset, opcode, why)
            later = [c for c in self._chunk_at(stream) if c > offset]
            if not later:
                lost.why += '; nothing after it is readable'
                return _Step.END
            stream.seek(min(later))
            return _Step.NEXT
        return None

    def _parse(self, stream: BinaryIO, offset: int, opcode: int, length: int) -> McapRecord | None:
        """The record at ``offset`` (the stream is past its head); None: skipped or lost."""
        parser = _PARSERS.get(opcode)
        if parser is None and opcode != Opcode.MESSAGE:
            stream.seek(length, os.SEEK_CUR)
            return None
        body = stream.read(length)
        try:
            data = ReadDataStream(BytesIO(body))
            # Message.read is not annotated with what it returns.
            record: McapRecord = Message.read(data, length) if parser is None else parser(data)
        except (McapError, struct.error, ValueError, OverflowError, UnicodeDecodeError) as err:
            lost = self._lost_at(stream, offset, opcode, f'unreadable: {err}')
            self._counting = uncounted(lost)
            stream.seek(offset + 9 + length)
            return None
        return record

    def _unpack(
        self, record: McapRecord, stream: BinaryIO, offset: int, length: int
    ) -> list[Item] | _Step:
        """The records to emit for ``record`` (a chunk's content), or ``_Step.NEXT`` (none) or
        ``_Step.END`` (the footer: the file is read)."""
        if isinstance(record, Header):
            self._check_header(record)
            return _Step.NEXT
        if isinstance(record, DataEnd):
            self._in_summary = True
            if self._tail_magic:
                stream.seek(self._size - len(MAGIC) - FOOTER_RECORD)
            return _Step.NEXT
        if isinstance(record, Footer):
            if offset + 9 + length + len(MAGIC) == self._size:
                self.finalized = True
                return _Step.END
            lost = self._lost_at(stream, offset, Opcode.FOOTER, 'a footer before the end')
            self._counting = uncounted(lost)
            stream.seek(offset + 9 + length)
            return _Step.NEXT
        if not isinstance(record, Chunk):
            return [record]
        if self.compression is None:
            self.compression = record.compression or 'none'
        try:
            inner = self._chunk_items(record, stream)
        except Exception as err:
            why, start = f'{type(err).__name__}: {err}', record.message_start_time
            self.damage.append(Damage(offset, why, start_ns=start, end_ns=record.message_end_time))
            self._counting = self.damage[-1]
            return _Step.NEXT
        self._chunks_read.add(offset)
        return inner

    def _chunk_items(self, chunk: Chunk, stream: BinaryIO) -> list[Item]:
        if self._batched is None:
            return list(breakup(chunk))
        indexes = batches.peek_indexes(stream, self._size)
        return batches.read(chunk, indexes, self.channels, self._batched[0])

    def _emit(self, inner: list[Item] | list[McapRecord], stream: BinaryIO) -> Iterator[Item]:
        for item in inner:
            if isinstance(item, Message | MessageBatch) and item.channel_id not in self.channels:
                if not (yield from self._adopt_channel(item.channel_id, stream)):
                    self.orphans += len(item) if isinstance(item, MessageBatch) else 1
                    continue
            self._note(item)
            yield item

    def _summary_of(self, stream: BinaryIO) -> Summary | None:
        """The file's summary (schemas, channels, chunk index), read once; None if unreadable."""
        if self._summary is None:
            summary, damage = read_summary(stream, self._size)
            if damage is not None:
                self.damage.append(damage)
            self._summary = summary or False
        return self._summary or None

    def _chunk_at(self, stream: BinaryIO) -> dict[int, ChunkIndex]:
        """The summary's chunk index by chunk offset (empty for an unfinished file)."""
        if self._index is None:
            summary = self._summary_of(stream) if self._tail_magic else None
            entries = summary.chunk_indexes if summary is not None else []
            self._index = {
                c.chunk_start_offset: c
                for c in entries
                if c.chunk_length >= 9 and c.chunk_start_offset + c.chunk_length <= self._size
            }
        return self._index

    def _chunk_around(self, stream: BinaryIO, offset: int) -> int | None:
        """The offset of the indexed chunk that ``offset`` lies strictly inside, if any."""
        if self._starts is None:
            self._starts = sorted(self._chunk_at(stream))
        i = bisect.bisect_left(self._starts, offset) - 1
        if i < 0:
            return None
        start = self._starts[i]
        return start if offset < start + self._chunk_at(stream)[start].chunk_length else None

    def _lost_at(self, stream: BinaryIO, offset: int, opcode: int, why: str) -> Damage:
        """Note the damaged record at ``offset``, with its span if the chunk index lists it."""
        entry = self._chunk_at(stream).get(offset)
        if entry is None:
            lost = Damage(offset, f'opcode 0x{opcode:02x}, {why}', chunk=opcode == Opcode.CHUNK)
        else:
            lost = indexed_loss(stream, entry, why, self._size)
        self.damage.append(lost)
        return lost

    def _adopt_channel(
        self, channel_id: int, stream: BinaryIO
    ) -> Generator[McapRecord, None, bool]:
        """Yield the summary's copy of a channel whose own record is lost (and its schema);
        False if the summary lacks it too."""
        summary = self._summary_of(stream) if self._tail_magic else None
        if summary is None:
            return False
        channel = summary.channels.get(channel_id)
        if channel is None:
            return False
        schema = summary.schemas.get(channel.schema_id)
        for item in (schema, channel):
            if item is not None:
                self._note(item)
                yield item
        return True

    def _missed_chunks(self, stream: BinaryIO) -> Iterator[Item]:
        """The chunks the index lists that the scan did not read (a damaged header hid them):
        read by the index, kept if their CRC holds, else noted as lost."""
        done = self._chunks_read | {d.offset for d in self.damage}
        for offset, entry in sorted(self._chunk_at(stream).items()):
            if offset in done:
                continue
            inner, why = read_indexed(stream, entry)
            if inner is None:
                self.damage.append(indexed_loss(stream, entry, why, self._size))
                continue
            self._chunks_read.add(offset)
            if why:
                self.damage.append(
                    Damage(offset, f'{why}; read by the chunk index, CRC holds', chunk=False)
                )
            yield from self._emit(inner, stream)
        self.damage.sort(key=lambda d: d.offset)

    def _check_header(self, header: Header) -> None:
        self.header = header
        if header.profile != 'ros2':
            raise BagError(f'{self.path}: MCAP profile {header.profile!r}, expected ros2')

    def _note(self, record: Item) -> None:
        if isinstance(record, Schema):
            self.schemas[record.id] = record
        elif isinstance(record, Channel):
            if record.message_encoding != metadata.SERIALIZATION_FORMAT:
                raise BagError(
                    f'{self.path}: topic {record.topic!r} has message encoding '
                    f'{record.message_encoding!r}, only cdr is supported'
                )
            self.channels[record.id] = record

    def messages(self) -> Iterator[tuple[Channel, str, Message]]:
        """(channel, type_name, message) for every readable message."""
        for record in self.records():
            if isinstance(record, Message):
                channel = self.channels[record.channel_id]  # records() checked it
                schema = self.schemas.get(channel.schema_id)
                yield channel, schema.name if schema is not None else '', record

    def problem(self) -> str:
        """'' for an intact file, else what is wrong with it (for an error message)."""
        text = [d.describe() for d in self.damage]
        if self.orphans:
            text.append(f'{self.orphans} messages on unknown channels (channel records lost)')
        if self.truncated:
            text.append(f'truncated MCAP file ({self.error}); the recording was interrupted')
        return f'{self.path}: {"; ".join(text)}' if text else ''


def start_record(path: Path, name: str) -> dict[str, str] | None:
    """The MCAP metadata record ``name`` of a file, if written before its first message."""
    for record in McapScan(path).records():
        if isinstance(record, Metadata) and record.name == name:
            return dict(record.metadata)
        if isinstance(record, Message):
            break
    return None
