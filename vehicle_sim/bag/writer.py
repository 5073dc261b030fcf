"""BagWriter: a rosbag2 (Jazzy, MCAP storage) bag directory written from serialized CDR.

Layout: ``<dir>/metadata.yaml`` plus ``<dir>/<name>_<i>.mcap`` (``name`` defaults to the
directory's name; ``i`` counts splits from 0). Each MCAP file has profile ``ros2``, one schema
per type (``ros2msg``), one channel per topic (encoding ``cdr``, metadata
``offered_qos_profiles`` and ``topic_type_hash``), a ``rosbag2`` metadata record with
``serialized_metadata`` and the summary (statistics, chunk and message indexes).

Crash safety: metadata.yaml is written at open, at the first flush after topics were added
(one write for a recorder's whole set, before their first messages reach the disk), at every
split and at close; the chunk is written out and the file flushed whenever ``flush_interval_s``
of message (sim) or wall time has passed or the chunk reached ``chunk_size`` bytes, so a
SIGKILL loses at most about that much (``vehicle-sim bag recover`` rebuilds the rest).
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from mcap.writer import Writer
from rclpy.qos import QoSProfile

from vehicle_sim.bag import NODE_LOG_DIR, mcap_writer, metadata, schema
from vehicle_sim.bag.closing import Closing
from vehicle_sim.bag.mcap_writer import COMPRESSIONS, LIBRARY, PROFILE, McapWriter
from vehicle_sim.errors import BagError
from vehicle_sim.graph.qos import GRAPH_QOS

# Chunks are cut by this class (size and time), never by the mcap Writer itself.
_NEVER = 2**62


@dataclass
class _Topic:
    record: metadata.TopicRecord
    channel_id: int = 0


def _prepare_directory(path: Path, *, overwrite: bool) -> None:
    """Create the bag directory; an existing non-empty one is emptied with ``overwrite``."""
    if path.exists():
        if not path.is_dir():
            raise BagError(f'bag path {path} exists and is not a directory')
        if any(p.name != NODE_LOG_DIR for p in path.iterdir()):
            if not overwrite:
                raise BagError(
                    f'bag directory {path} already exists and is not empty; '
                    'refusing to overwrite it (set overwrite to replace it)'
                )
            _remove_bag_files(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise BagError(f'cannot create bag directory {path}: {err}') from err


def _remove_bag_files(directory: Path) -> None:
    for path in directory.iterdir():
        if path.name == metadata.METADATA_FILE or '.mcap' in path.name:
            path.unlink()


class BagWriter(Closing):
    """Write a rosbag2 MCAP bag directory; a context manager, ``close()`` is idempotent.

    :param path: bag directory (created; an existing non-empty one needs ``overwrite``).
    :param compression: MCAP chunk compression, ``zstd`` | ``lz4`` | ``none``.
    :param max_bag_size: split once the current file reaches this many bytes (0: never).
    :param max_bag_duration_ns: split once a file spans this much message time [ns] (0: never).
    :param chunk_size: write the current chunk once it holds this many bytes.
    :param flush_interval_s: write the chunk and flush the file at least this often, in
        message time and in wall time [s].
    :param custom_data: metadata.yaml's ``custom_data`` (from the start on).
    :param records: MCAP metadata records (name -> key-value strings) written at the start of
        every file, before any message.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        compression: str = 'zstd',
        max_bag_size: int = 0,
        max_bag_duration_ns: int = 0,
        overwrite: bool = False,
        name: str | None = None,
        chunk_size: int = 1024 * 1024,
        flush_interval_s: float = 1.0,
        custom_data: Mapping[str, str] | None = None,
        records: Mapping[str, Mapping[str, str]] | None = None,
    ) -> None:
        if compression not in COMPRESSIONS:
            allowed = ', '.join(COMPRESSIONS)
            raise BagError(f'compression {compression!r} not supported; allowed: {allowed}')
        if max_bag_size < 0 or max_bag_duration_ns < 0:
            raise BagError(
                f'max_bag_size={max_bag_size}, max_bag_duration_ns={max_bag_duration_ns}: '
                'must be >= 0 (0: no split)'
            )
        if chunk_size <= 0 or flush_interval_s <= 0:
            wrong = f'chunk_size={chunk_size}, flush_interval_s={flush_interval_s}'
            raise BagError(f'{wrong}: must be > 0')
        self.path = Path(path)
        _prepare_directory(self.path, overwrite=overwrite)
        self.name = name or self.path.resolve().name
        self._compression = COMPRESSIONS[compression]
        self._max_size = max_bag_size
        self._max_duration_ns = max_bag_duration_ns
        self._chunk_size = chunk_size
        self._flush_interval_ns = int(flush_interval_s * 1e9)
        self._info = metadata.BagInfo(custom_data=dict(custom_data) if custom_data else None)
        self._records = {name: dict(data) for name, data in (records or {}).items()}
        self._topics: dict[str, _Topic] = {}
        self._schema_ids: dict[str, int] = {}  # per MCAP file
        self._stream: IO[bytes] | None = None
        self._mcap: McapWriter | None = None
        self._appender: mcap_writer.MessageAppender | None = None
        self._file: metadata.FileRecord | None = None
        self._file_end_ns = 0
        self._pending = 0
        self._last_flush_log_ns = 0
        self._last_flush_wall_ns = 0
        self._closed = False
        self._failed = False
        self._stale = False  # metadata.yaml lacks a topic added since it was written
        self._open_file()
        self._write_metadata()

    # -- topics --------------------------------------------------------------------------

    def add_topic(
        self,
        name: str,
        type_name: str,
        qos: Iterable[QoSProfile] | None = None,
    ) -> None:
        """Register a topic (before its first message); ``qos`` defaults to GRAPH_QOS.

        Args:
            name: Topic name.
            type_name: Message type, e.g. ``nav_msgs/msg/Odometry``.
            qos: Offered QoS profiles (None: GRAPH_QOS).

        Raises:
            BagError: The topic was added with another type, or the writer is closed."""
        self._check_open()
        if name in self._topics:
            existing = self._topics[name].record.type_name
            if existing != type_name:
                raise BagError(f'topic {name!r} already added with type {existing!r}')
            return
        record = metadata.TopicRecord(
            name=name,
            type_name=type_name,
            qos=metadata.qos_dicts([GRAPH_QOS] if qos is None else qos),
            type_hash=schema.type_hash(type_name),
        )
        topic = _Topic(record)
        self._topics[name] = topic
        self._info.topics.append(record)
        self._register(topic)
        self._stale = True  # written at the next flush: a recorder adds its topics in a row

    @property
    def topics(self) -> dict[str, str]:
        """Registered topics: name -> type name."""
        return {n: t.record.type_name for n, t in self._topics.items()}

    @property
    def message_counts(self) -> dict[str, int]:
        """Messages written so far per topic."""
        return {n: t.record.message_count for n, t in self._topics.items()}

    @property
    def files(self) -> list[Path]:
        """Storage files written so far (the last one is still open)."""
        return [self.path / f.path for f in self._info.files]

    def set_custom_data(self, key: str, value: str) -> None:
        """Set one entry of metadata.yaml's ``custom_data`` (written at the next split/close)."""
        if self._info.custom_data is None:
            self._info.custom_data = {}
        self._info.custom_data[key] = value

    # -- writing -------------------------------------------------------------------------

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Append one serialized CDR message; ``log_time_ns`` is also its publish time.

        Args:
            topic: A topic added before.
            log_time_ns: Log (and publish) time [ns].
            data: The serialized CDR message.

        Raises:
            BagError: The topic is unknown or the writer is closed."""
        self.write_many(((topic, log_time_ns, data),))

    def write_many(self, messages: Iterable[tuple[str, int, bytes]]) -> None:
        """Append serialized CDR messages ``(topic, log time = publish time [ns], data)`` in
        order: the bag is the one :meth:`write` of each in turn writes (same splits, chunks
        and flushes), the message records added to the chunk a run at a time
        (:class:`~vehicle_sim.bag.mcap_writer.MessageAppender`).

        Raises:
            BagError: A topic is unknown or the writer is closed (what came before it is
                written)."""
        run: tuple[list[int], list[int], list[bytes]] = ([], [], [])
        ids, times, datas = run
        topics = self._topics
        try:
            for topic, log_time_ns, data in messages:
                entry = topics.get(topic)
                if entry is None or self._mcap is None:
                    self._add_run(run)
                    self._check_open()
                    if entry is None:
                        raise BagError(f'topic {topic!r} was not added to bag {self.path}')
                log_ns = max(int(log_time_ns), 0)
                file = self._file
                assert file is not None
                if file.message_count and self._should_split(file, log_ns):
                    self._add_run(run)
                    self._split()
                    file = self._file
                    assert file is not None
                if file.message_count == 0:
                    file.starting_time_ns = self._file_end_ns = self._last_flush_log_ns = log_ns
                elif log_ns < file.starting_time_ns:
                    file.starting_time_ns = log_ns
                if log_ns > self._file_end_ns:
                    self._file_end_ns = log_ns
                file.duration_ns = self._file_end_ns - file.starting_time_ns
                file.message_count += 1
                entry.record.message_count += 1
                ids.append(entry.channel_id)
                times.append(log_ns)
                datas.append(data)
                self._pending += len(data) + mcap_writer.MESSAGE_OVERHEAD
                if (
                    self._pending >= self._chunk_size
                    or log_ns - self._last_flush_log_ns >= self._flush_interval_ns
                ):
                    self._add_run(run)
                    self.flush()
        finally:
            self._add_run(run)

    def _add_run(self, run: tuple[list[int], list[int], list[bytes]]) -> None:
        """Add the messages gathered in ``run`` to the current chunk, and empty it."""
        if run[1] and self._appender is not None and self._mcap is not None:
            self._appender.add(*run)
        for part in run:
            part.clear()

    def flush_if_due(self) -> None:
        """Flush when ``flush_interval_s`` of wall time passed since the last flush."""
        if (
            self._pending
            and self._mcap is not None
            and time.monotonic_ns() - self._last_flush_wall_ns >= self._flush_interval_ns
        ):
            self.flush()

    def flush(self) -> None:
        """Write the current chunk and flush the file to the OS."""
        if self._mcap is None or self._stream is None:
            return
        try:
            self._mcap.flush()
        except OSError as err:
            self._abandon()
            raise BagError(f'cannot write {self.files[-1]}: {err}') from err
        self._pending = 0
        self._last_flush_log_ns = self._file_end_ns
        self._last_flush_wall_ns = time.monotonic_ns()
        if self._stale:
            self._write_metadata()

    def _write_metadata(self) -> None:
        metadata.write(self.path, self._info)
        self._stale = False

    # -- files ---------------------------------------------------------------------------

    def _should_split(self, file: metadata.FileRecord, log_time_ns: int) -> bool:
        if self._max_size and self._stream is not None:
            if self._stream.tell() + self._pending >= self._max_size:
                return True
        if self._max_duration_ns:
            if log_time_ns - file.starting_time_ns >= self._max_duration_ns:
                return True
        return False

    def _open_file(self) -> None:
        index = len(self._info.files)
        relative = f'{self.name}_{index}.mcap'
        try:
            self._stream = open(self.path / relative, 'wb')
        except OSError as err:
            raise BagError(f'cannot create {self.path / relative}: {err}') from err
        self._mcap = Writer(
            self._stream,
            chunk_size=_NEVER,
            compression=self._compression,
            enable_crcs=True,
        )
        self._appender = mcap_writer.MessageAppender(self._mcap)
        self._mcap.start(profile=PROFILE, library=LIBRARY)
        for record_name, data in self._records.items():
            self._mcap.add_metadata(record_name, data)
        self._schema_ids = {}
        self._file = metadata.FileRecord(path=relative)
        self._info.files.append(self._file)
        self._file_end_ns = 0
        self._pending = 0
        self._last_flush_wall_ns = time.monotonic_ns()
        for topic in self._topics.values():
            self._register(topic)

    def _register(self, topic: _Topic) -> None:
        assert self._mcap is not None
        record = topic.record
        schema_id = self._schema_ids.get(record.type_name)
        if schema_id is None:
            schema_id = self._mcap.register_schema(
                name=record.type_name,
                encoding=schema.SCHEMA_ENCODING,
                data=schema.message_definition(record.type_name).encode('utf-8'),
            )
            self._schema_ids[record.type_name] = schema_id
        topic.channel_id = self._mcap.register_channel(
            topic=record.name,
            message_encoding=metadata.SERIALIZATION_FORMAT,
            schema_id=schema_id,
            metadata={
                'offered_qos_profiles': metadata.qos_yaml(record.qos),
                'topic_type_hash': record.type_hash,
            },
        )

    def _finish_file(self) -> None:
        mcap, stream = self._mcap, self._stream
        self._mcap = self._appender = None
        self._stream = None
        if mcap is None or stream is None:
            return
        try:
            serialized = metadata.dumps(self._info, wrapped=False)
            mcap.add_metadata('rosbag2', {'serialized_metadata': serialized})
            mcap.finish()
            stream.flush()
        except OSError as err:
            self._stream = stream
            self._abandon()
            raise BagError(f'cannot finalize {self.files[-1]}: {err}') from err
        stream.close()

    def _abandon(self) -> None:
        """After a failed write (a full disk): close the file as it is, write nothing more.

        What was flushed before stays readable (``vehicle-sim bag recover`` finalizes it); a
        finalize or metadata.yaml attempted now would only fail again.
        """
        self._failed = True
        self._mcap = self._appender = None
        stream, self._stream = self._stream, None
        if stream is not None:
            with contextlib.suppress(OSError):  # the buffered rest cannot be written either
                stream.close()
        current = self.files[-1] if self._info.files else None
        if current is not None and current.exists() and current.stat().st_size == 0:
            current.unlink()  # a split file whose header never reached the disk

    def _split(self) -> None:
        self._finish_file()
        self._open_file()
        self._write_metadata()

    # -- lifecycle -----------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._closed:
            raise BagError(f'bag {self.path} is closed')
        if self._failed:
            raise BagError(f'bag {self.path}: an earlier write failed; nothing more is written')

    def close(self) -> None:
        """Finalize the MCAP file (summary, indexes) and write metadata.yaml; idempotent."""
        if self._closed:
            return
        self._closed = True
        if not self._failed:
            self._finish_file()
            self._write_metadata()
