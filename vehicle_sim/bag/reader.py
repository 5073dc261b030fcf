"""A small reader of our rosbag2 MCAP bags: (topic, type_name, log_time_ns, cdr_bytes).

It reads the MCAP files record by record (no summary needed), so it also reads a bag whose
``metadata.yaml`` is missing (files found as ``*.mcap``, ordered by their ``_<i>`` suffix) and a
file cut short by a crash: reading stops cleanly before the first incomplete record or chunk
(:attr:`McapScan.truncated`). A chunk that does not read (CRC or decompression error, a damaged
header or length) is skipped and listed in :attr:`McapScan.damage` with its log-time span and
message count where known: a record of sane length is skipped by its length, a damaged length
(more than the bytes left in a finished file) by the summary's chunk index. Input that is not an
MCAP ros2 / cdr bag raises BagError.
"""

from __future__ import annotations

import os
import re
import struct
from collections.abc import Collection, Generator, Iterator
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from types import TracebackType
from typing import BinaryIO

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Message,
    MessageIndex,
    Metadata,
    Schema,
)
from mcap.stream_reader import breakup_chunk
from mcap.summary import Summary

from vehicle_sim.bag import metadata
from vehicle_sim.errors import BagError

MAGIC = b'\x89MCAP0\r\n'
_PARSERS = {
    Opcode.HEADER: Header.read,
    Opcode.FOOTER: Footer.read,
    Opcode.SCHEMA: Schema.read,
    Opcode.CHANNEL: Channel.read,
    Opcode.CHUNK: Chunk.read,
    Opcode.METADATA: Metadata.read,
    Opcode.DATA_END: DataEnd.read,
}
_SUFFIX = re.compile(r'_(\d+)\.mcap$')

MessageTuple = tuple[str, str, int, bytes]


@dataclass
class Damage:
    """A record of the data section that does not read: a corrupted chunk and what it held.

    ``offset`` [bytes] is where the record starts in the file; the log-time span [ns] comes
    from the chunk's own header (or the summary's chunk index) and ``message_count`` from its
    message index records; each is None where that is unreadable too.
    """

    offset: int
    why: str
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


@dataclass
class McapScan:
    """Sequential read of one MCAP file, tolerant of a truncated tail and corrupted chunks.

    Iterate :meth:`records` (schemas, channels, messages, metadata; chunks are unpacked);
    afterwards ``truncated`` tells whether the file ended before its footer, ``finalized``
    whether the footer was reached, ``compression`` the first chunk's compression,
    ``damage`` lists the records that did not read (skipped: reading goes on after them) and
    ``orphans`` counts the messages dropped because their channel record is lost.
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
    _summary: Summary | None | bool = None
    _chunks_read: set[int] = field(default_factory=set)

    def _stop(self, why: str) -> None:
        self.truncated = True
        self.error = why

    def records(self) -> Iterator[McapRecord]:
        try:
            stream: BinaryIO = open(self.path, 'rb')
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
                self._check_chunk_index(stream)

    def _records(self, stream: BinaryIO) -> Iterator[McapRecord]:
        counting: Damage | None = None  # a lost chunk whose message indexes follow
        while True:
            offset = stream.tell()
            head = stream.read(9)
            if len(head) < 9:
                self._stop('file ends between records' if head else 'file ends before footer')
                return
            opcode, length = struct.unpack('<BQ', head)
            if offset == len(MAGIC) and opcode != Opcode.HEADER:
                raise BagError(
                    f'{self.path} is not an MCAP file (the first record has opcode '
                    f'0x{opcode:02x}, expected a header 0x{Opcode.HEADER:02x})'
                )
            left = self._size - offset - 9
            if length > left:
                # A killed recorder cuts the last record; with the end magic in place the
                # file was finished, so the length itself is damaged.
                if not self._tail_magic:
                    self._stop(f'record 0x{opcode:02x} cut short ({left} of {length} bytes)')
                    return
                lost = self._lost_at(stream, offset, opcode, f'length {length} > {left} left')
                resume = self._resume_after(stream, lost)
                if resume is None:
                    lost.why += '; nothing after it is readable'
                    return
                counting = _uncounted(lost)
                stream.seek(resume)
                continue
            if opcode == Opcode.MESSAGE_INDEX and counting is not None:
                self._count_index(stream.read(length), counting)
                continue
            counting = None
            parser = _PARSERS.get(opcode)
            if parser is None and opcode != Opcode.MESSAGE:
                stream.seek(length, os.SEEK_CUR)
                continue
            body = stream.read(length)
            try:
                data = ReadDataStream(BytesIO(body))
                record = Message.read(data, length) if parser is None else parser(data)
            except (McapError, struct.error, ValueError, UnicodeDecodeError) as err:
                lost = self._lost_at(stream, offset, opcode, f'unreadable: {err}')
                counting = _uncounted(lost)
                stream.seek(offset + 9 + length)
                continue
            if isinstance(record, Header):
                self._check_header(record)
                continue
            if isinstance(record, Footer):
                if offset + 9 + length + len(MAGIC) == self._size:
                    self.finalized = True
                    return
                lost = self._lost_at(stream, offset, opcode, 'a footer before the end')
                counting = _uncounted(lost)
                stream.seek(offset + 9 + length)
                continue
            if isinstance(record, Chunk):
                if self.compression is None:
                    self.compression = record.compression or 'none'
                try:
                    inner = breakup_chunk(record, validate_crc=True)
                except Exception as err:  # noqa: BLE001 - any decode failure loses the chunk
                    name = type(err).__name__
                    self.damage.append(
                        Damage(offset, f'{name}: {err}', True, record.message_start_time,
                               record.message_end_time)
                    )  # fmt: skip
                    counting = self.damage[-1]
                    continue
                self._chunks_read.add(offset)
            else:
                inner = [record]
            for item in inner:
                if isinstance(item, Message) and item.channel_id not in self.channels:
                    if not (yield from self._adopt_channel(item.channel_id, stream)):
                        self.orphans += 1
                        continue
                self._note(item)
                yield item

    def _summary_of(self, stream: BinaryIO) -> Summary | None:
        """The file's summary (schemas, channels, chunk index), read once; None if unreadable."""
        if self._summary is None:
            here = stream.tell()
            try:
                stream.seek(0)
                reader = SeekingReader(stream, record_size_limit=self._size)
                self._summary = reader.get_summary() or False
            except Exception:  # noqa: BLE001 - a damaged or missing summary is just absent
                self._summary = False
            stream.seek(here)
        return self._summary or None

    def _chunk_index(self, stream: BinaryIO) -> list[ChunkIndex]:
        summary = self._summary_of(stream) if self._tail_magic else None
        return summary.chunk_indexes if summary is not None else []

    def _lost_at(self, stream: BinaryIO, offset: int, opcode: int, why: str) -> Damage:
        """Note the damaged record at ``offset``, with its span if the chunk index lists it."""
        entry = next(
            (c for c in self._chunk_index(stream) if c.chunk_start_offset == offset), None
        )
        if entry is None:
            lost = Damage(offset, f'opcode 0x{opcode:02x}, {why}', opcode == Opcode.CHUNK)
        else:
            lost = self._indexed_loss(stream, entry, why)
        self.damage.append(lost)
        return lost

    def _indexed_loss(self, stream: BinaryIO, entry: ChunkIndex, why: str) -> Damage:
        """A lost chunk as the chunk index lists it, counted from its message index records."""
        lost = Damage(
            entry.chunk_start_offset, why, True, entry.message_start_time, entry.message_end_time
        )
        here = stream.tell()
        for offset in entry.message_index_offsets.values():
            stream.seek(offset)
            head = stream.read(9)
            if len(head) < 9:
                break
            opcode, length = struct.unpack('<BQ', head)
            if opcode != Opcode.MESSAGE_INDEX or length > self._size - offset - 9:
                break
            self._count_index(stream.read(length), lost)
        stream.seek(here)
        return lost

    def _resume_after(self, stream: BinaryIO, lost: Damage) -> int | None:
        """Where reading goes on after a record of unknown length: the chunk index's next."""
        index = self._chunk_index(stream)
        entry = next((c for c in index if c.chunk_start_offset == lost.offset), None)
        if entry is not None:
            return entry.chunk_start_offset + entry.chunk_length  # its message indexes follow
        later = [c.chunk_start_offset for c in index if c.chunk_start_offset > lost.offset]
        return min(later) if later else None

    @staticmethod
    def _count_index(body: bytes, lost: Damage) -> None:
        try:
            entries = MessageIndex.read(ReadDataStream(BytesIO(body))).records
        except (McapError, struct.error, ValueError):
            return
        lost.message_count = (lost.message_count or 0) + len(entries)

    def _adopt_channel(
        self, channel_id: int, stream: BinaryIO
    ) -> Generator[McapRecord, None, bool]:
        """Yield the summary's copy of a channel whose own record is lost (and its schema);
        False if the summary lacks it too."""
        summary = self._summary_of(stream) if self._tail_magic else None
        channel = summary.channels.get(channel_id) if summary is not None else None
        if channel is None:
            return False
        schema = summary.schemas.get(channel.schema_id)
        for item in (schema, channel):
            if item is not None:
                self._note(item)
                yield item
        return True

    def _check_chunk_index(self, stream: BinaryIO) -> None:
        """Chunks the summary lists that were not read (a damaged opcode hides one)."""
        summary = self._summary_of(stream)
        known = self._chunks_read | {d.offset for d in self.damage}
        for entry in summary.chunk_indexes if summary is not None else []:
            if entry.chunk_start_offset not in known:
                why = 'no chunk record where the chunk index has one'
                self.damage.append(self._indexed_loss(stream, entry, why))
        self.damage.sort(key=lambda d: d.offset)

    def _check_header(self, header: Header) -> None:
        self.header = header
        if header.profile != 'ros2':
            raise BagError(f'{self.path}: MCAP profile {header.profile!r}, expected ros2')

    def _note(self, record: McapRecord) -> None:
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
                type_name = schema.name if schema is not None else ''
                yield channel, type_name, record

    def problem(self) -> str:
        """'' for an intact file, else what is wrong with it (for an error message)."""
        text = [d.describe() for d in self.damage]
        if self.orphans:
            text.append(f'{self.orphans} messages on unknown channels (channel records lost)')
        if self.truncated:
            text.append(f'truncated MCAP file ({self.error}); the recording was interrupted')
        return f'{self.path}: {"; ".join(text)}' if text else ''


def _uncounted(lost: Damage) -> Damage | None:
    """``lost`` if its message count is still to be taken from the message indexes after it."""
    return lost if lost.chunk and lost.message_count is None else None


def storage_files(directory: Path, *, use_metadata: bool = True) -> list[Path]:
    """The bag's MCAP files: from metadata.yaml, else ``*.mcap`` ordered by ``_<i>``."""
    directory = Path(directory)
    if use_metadata and (directory / metadata.METADATA_FILE).exists():
        info = metadata.read(directory)
        files = [directory / Path(f.path).name for f in info.files]
        present = [f for f in files if f.exists()]
        if present:
            return present
    found = list(directory.glob('*.mcap'))

    def order(path: Path) -> tuple[int, str]:
        match = _SUFFIX.search(path.name)
        return (int(match[1]) if match else -1, path.name)

    return sorted(found, key=order)


@dataclass
class TopicSummary:
    name: str
    type_name: str
    message_count: int
    offered_qos_profiles: str
    type_hash: str


class BagReader:
    """Read a bag directory (or one ``.mcap`` file); a context manager.

    ``messages()`` yields ``(topic, type_name, log_time_ns, cdr_bytes)`` in file order;
    ``scan()`` counts everything readable per topic. After reading, ``truncated`` lists the
    files that ended early, ``damaged`` those with corrupted chunks, :meth:`problem` says what.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if self.path.is_file():
            self.files = [self.path]
            self.metadata: metadata.BagInfo | None = None
        elif self.path.is_dir():
            meta_path = self.path / metadata.METADATA_FILE
            self.metadata = metadata.read(self.path) if meta_path.exists() else None
            self.files = storage_files(self.path)
            if not self.files:
                raise BagError(f'{self.path}: no .mcap files (not a bag directory?)')
        else:
            raise BagError(f'bag {self.path} does not exist')
        self.truncated: list[Path] = []
        self.damaged: list[Path] = []
        self.scans: list[McapScan] = []
        self.time_span: tuple[int | None, int | None] = (None, None)

    def messages(self, topics: Collection[str] | None = None) -> Iterator[MessageTuple]:
        """Every readable message, optionally only of ``topics``."""
        self.truncated = []
        self.damaged = []
        self.scans = []
        wanted = set(topics) if topics is not None else None
        for path in self.files:
            scan = McapScan(path)
            self.scans.append(scan)
            for channel, type_name, msg in scan.messages():
                if wanted is None or channel.topic in wanted:
                    yield channel.topic, type_name, msg.log_time, msg.data
            if scan.truncated:
                self.truncated.append(path)
            if scan.damage or scan.orphans:
                self.damaged.append(path)

    def problem(self) -> str:
        """'' if every file read completely, else what is wrong (first damaged file) [after
        reading]."""
        return next((text for scan in self.scans if (text := scan.problem())), '')

    def scan(self) -> dict[str, TopicSummary]:
        """Per-topic counts of everything readable (reads every file); sets ``time_span``."""
        counts: dict[str, int] = {}
        first: int | None = None
        last: int | None = None
        for topic, _, log_time, _ in self.messages():
            counts[topic] = counts.get(topic, 0) + 1
            first = log_time if first is None else min(first, log_time)
            last = log_time if last is None else max(last, log_time)
        self.time_span = (first, last)
        summary: dict[str, TopicSummary] = {}
        for scan in self.scans:
            for channel in scan.channels.values():
                if channel.topic in summary:
                    continue
                schema = scan.schemas.get(channel.schema_id)
                summary[channel.topic] = TopicSummary(
                    name=channel.topic,
                    type_name=schema.name if schema else '',
                    message_count=counts.get(channel.topic, 0),
                    offered_qos_profiles=channel.metadata.get('offered_qos_profiles', ''),
                    type_hash=channel.metadata.get('topic_type_hash', ''),
                )
        return summary

    def close(self) -> None:
        """Nothing is held open between calls; present for the context-manager protocol."""

    def __enter__(self) -> BagReader:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def read_messages(
    path: str | Path, topics: Collection[str] | None = None
) -> Iterator[MessageTuple]:
    """Shorthand for ``BagReader(path).messages(topics)``."""
    yield from BagReader(path).messages(topics)
