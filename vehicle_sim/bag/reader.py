"""A small reader of our rosbag2 MCAP bags: (topic, type_name, log_time_ns, cdr_bytes).

It reads the MCAP files record by record with :class:`vehicle_sim.bag.scan.McapScan`, so it also
reads a bag whose ``metadata.yaml`` is missing (files found as ``*.mcap``, ordered by their
``_<i>`` suffix), a file cut short by a crash and one with corrupted chunks (skipped and named).
"""

from __future__ import annotations

import re
from collections.abc import Collection, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mcap.records import Message

from vehicle_sim.bag import metadata
from vehicle_sim.bag.batches import MessageBatch
from vehicle_sim.bag.closing import Closing
from vehicle_sim.bag.scan import McapScan
from vehicle_sim.errors import BagError
from vehicle_sim.input_files import regular_file

_SUFFIX = re.compile(r'_(\d+)\.mcap$')

MessageTuple = tuple[str, str, int, bytes]
BatchTuple = tuple[str, str, MessageBatch]  # topic, type name, a chunk's messages of it


def storage_files(
    directory: Path, *, use_metadata: bool = True, info: metadata.BagInfo | None = None
) -> list[Path]:
    """The bag's MCAP files: from metadata.yaml, else ``*.mcap`` ordered by ``_<i>``.

    Args:
        directory: The bag directory.
        use_metadata: Take the files metadata.yaml lists (those present), if it has any.
        info: metadata.yaml as read already (None: read it here).

    Returns:
        The files, in split order."""
    directory = Path(directory)
    if use_metadata and (info is not None or (directory / metadata.METADATA_FILE).exists()):
        info = info or metadata.read(directory)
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
    """One topic of a bag as ``ros2 bag info`` lists it: name, type, count, QoS, type hash."""

    name: str
    type_name: str
    message_count: int
    offered_qos_profiles: str
    type_hash: str


class BagReader(Closing):
    """Read a bag directory (or one ``.mcap`` file); a context manager.

    ``messages()`` yields ``(topic, type_name, log_time_ns, cdr_bytes)`` in file order (a
    chunk found by the chunk index behind a damaged header: at the end of its file);
    ``scan()`` counts everything readable per topic. After reading, ``truncated`` lists the
    files that ended early, ``damaged`` those with corrupted chunks, :meth:`problem` says what.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if self.path.exists() and not self.path.is_dir():
            self.files = [regular_file(self.path, BagError, 'bag (a .mcap file or a directory)')]
            self.metadata: metadata.BagInfo | None = None
        elif self.path.is_dir():
            meta_path = self.path / metadata.METADATA_FILE
            self.metadata = metadata.read(self.path) if meta_path.exists() else None
            self.files = storage_files(self.path, info=self.metadata)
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
        wanted = set(topics) if topics is not None else None
        for scan in self._scans():
            for channel, type_name, msg in scan.messages():
                if wanted is None or channel.topic in wanted:
                    yield channel.topic, type_name, msg.log_time, msg.data

    def batches(self, topics: Collection[str] | None = None) -> Iterator[BatchTuple]:
        """As :meth:`messages`, in batches of one channel's messages (one message on its own,
        as a 1-message batch, where a chunk behind a damaged header is read by the index)."""
        wanted = set(topics) if topics is not None else None
        for scan in self._scans():
            for item in scan.batches(wanted):
                if isinstance(item, Message):
                    item = MessageBatch(
                        item.channel_id, np.array([item.log_time], np.uint64), [item.data]
                    )
                if not isinstance(item, MessageBatch):
                    continue
                channel = scan.channels[item.channel_id]  # batches() checked it
                if wanted is None or channel.topic in wanted:
                    schema = scan.schemas.get(channel.schema_id)
                    yield channel.topic, schema.name if schema is not None else '', item

    def _scans(self) -> Iterator[McapScan]:
        """A scan of each file in turn, to be read by the caller; notes what it finds."""
        self.truncated = []
        self.damaged = []
        self.scans = []
        for path in self.files:
            scan = McapScan(path)
            self.scans.append(scan)
            yield scan
            if scan.truncated:
                self.truncated.append(path)
            if scan.damage or scan.orphans:
                self.damaged.append(path)

    def definition(self, topic: str) -> tuple[str, str]:
        """(type name, ``ros2msg`` schema text) of ``topic`` in the files read so far (the
        first file that has its channel; '' for a part the bag lacks) [after reading]."""
        for scan in self.scans:
            for channel in scan.channels.values():
                if channel.topic == topic:
                    schema = scan.schemas.get(channel.schema_id)
                    if schema is not None:
                        return schema.name, schema.data.decode('utf-8', 'replace')
        return '', ''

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


def read_messages(
    path: str | Path, topics: Collection[str] | None = None
) -> Iterator[MessageTuple]:
    """Shorthand for ``BagReader(path).messages(topics)``."""
    yield from BagReader(path).messages(topics)
