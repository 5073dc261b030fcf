"""A small reader of our rosbag2 MCAP bags: (topic, type_name, log_time_ns, cdr_bytes).

It reads the MCAP files record by record (no summary needed), so it also reads a bag whose
``metadata.yaml`` is missing (files found as ``*.mcap``, ordered by their ``_<i>`` suffix) and a
file cut short by a crash: reading stops cleanly before the first incomplete record or chunk
(:attr:`McapScan.truncated`). Input that is not an MCAP ros2 / cdr bag raises BagError.
"""

from __future__ import annotations

import re
import struct
from collections.abc import Collection, Iterator
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from types import TracebackType
from typing import BinaryIO

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    DataEnd,
    Footer,
    Header,
    McapRecord,
    Message,
    Metadata,
    Schema,
)
from mcap.stream_reader import breakup_chunk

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
class McapScan:
    """Sequential read of one MCAP file, tolerant of a truncated tail.

    Iterate :meth:`records` (schemas, channels, messages, metadata; chunks are unpacked);
    afterwards ``truncated`` tells whether the file ended before its footer, ``finalized``
    whether the footer was reached, ``compression`` the first chunk's compression.
    """

    path: Path
    truncated: bool = False
    finalized: bool = False
    compression: str | None = None
    header: Header | None = None
    error: str = ''
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)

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
            yield from self._records(stream)

    def _records(self, stream: BinaryIO) -> Iterator[McapRecord]:
        while True:
            head = stream.read(9)
            if len(head) < 9:
                self._stop('file ends between records' if head else 'file ends before footer')
                return
            opcode, length = struct.unpack('<BQ', head)
            body = stream.read(length)
            if len(body) < length:
                self._stop(f'record 0x{opcode:02x} cut short ({len(body)} of {length} bytes)')
                return
            parser = _PARSERS.get(opcode)
            if parser is None and opcode != Opcode.MESSAGE:
                continue
            try:
                data = ReadDataStream(BytesIO(body))
                record = Message.read(data, length) if parser is None else parser(data)
            except (McapError, struct.error, ValueError, UnicodeDecodeError) as err:
                self._stop(f'record 0x{opcode:02x} unreadable: {err}')
                return
            if isinstance(record, Header):
                self._check_header(record)
                continue
            if isinstance(record, Footer):
                self.finalized = True
                return
            if isinstance(record, Chunk):
                if self.compression is None:
                    self.compression = record.compression or 'none'
                try:
                    inner = breakup_chunk(record, validate_crc=True)
                except Exception as err:  # noqa: BLE001 - any decode failure ends the data
                    self._stop(f'chunk unreadable: {err}')
                    return
                for item in inner:
                    self._note(item)
                    yield item
                continue
            self._note(record)
            yield record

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
                channel = self.channels.get(record.channel_id)
                if channel is None:
                    raise BagError(f'{self.path}: message on unknown channel {record.channel_id}')
                schema = self.schemas.get(channel.schema_id)
                type_name = schema.name if schema is not None else ''
                yield channel, type_name, record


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
    files that ended early.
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
        self.scans: list[McapScan] = []
        self.time_span: tuple[int | None, int | None] = (None, None)

    def messages(self, topics: Collection[str] | None = None) -> Iterator[MessageTuple]:
        """Every readable message, optionally only of ``topics``."""
        self.truncated = []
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
