"""Recover a bag whose recorder died (SIGKILL, power loss): finalize files, rebuild metadata.

Every ``.mcap`` file of the bag is read as far as it is readable (:class:`McapScan` stops
cleanly at the truncation and skips corrupted chunks, noting their log-time span and message
count). A file without its footer or with a corrupted chunk is rewritten as a valid finalized MCAP
(same schemas, channels, messages and chunk compression, plus summary and the ``rosbag2``
metadata record) into a temporary file that atomically replaces it; the original is kept as
``<file>.orig``. Then ``metadata.yaml`` is written with the real per-file and per-topic counts
and what was lost (``custom_data[metadata.LOST_KEY]``, also a metadata record at the start of
each rewritten file), added to what earlier recoveries lost: a recovered bag never reads as whole.
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Channel, Message, Metadata, Schema
from mcap.writer import Writer

from vehicle_sim.bag import metadata
from vehicle_sim.bag.damage import Damage
from vehicle_sim.bag.mcap_writer import COMPRESSIONS, LIBRARY, PROFILE, McapWriter
from vehicle_sim.bag.reader import storage_files
from vehicle_sim.bag.scan import CLEAN_END, McapScan, start_record
from vehicle_sim.errors import BagError, BagWriteError


@dataclass
class FileReport:
    """One storage file: readable messages, whether it was cut short, what was corrupted
    (lost chunks; ``orphans``: messages dropped with their channel) and whether rewritten."""

    path: Path
    message_count: int
    truncated: bool
    rewritten: bool
    note: str = ''
    damage: list[Damage] = field(default_factory=list)
    orphans: int = 0


@dataclass
class RecoverReport:
    """What recovering a bag directory found: per file, and the metadata written."""

    directory: Path
    files: list[FileReport] = field(default_factory=list)
    info: metadata.BagInfo = field(default_factory=metadata.BagInfo)

    @property
    def message_count(self) -> int:
        return sum(f.message_count for f in self.files)


def _topic_record(scan: McapScan, channel: Channel) -> metadata.TopicRecord:
    schema = scan.schemas.get(channel.schema_id)
    return metadata.TopicRecord(
        name=channel.topic,
        type_name=schema.name if schema else '',
        qos=metadata.parse_qos_yaml(channel.metadata.get('offered_qos_profiles', '')),
        type_hash=channel.metadata.get('topic_type_hash', ''),
    )


def _survey(
    path: Path, info: metadata.BagInfo, topics: dict[str, metadata.TopicRecord]
) -> tuple[McapScan, metadata.FileRecord]:
    """Count what is readable of one file into ``info`` / ``topics``."""
    scan = McapScan(path)
    file = metadata.FileRecord(path=path.name)
    first = last = 0
    for channel, _, message in scan.messages():
        record = topics.get(channel.topic)
        if record is None:
            record = topics[channel.topic] = _topic_record(scan, channel)
            info.topics.append(record)
        record.message_count += 1
        if file.message_count == 0:
            first = last = message.log_time
        first = min(first, message.log_time)
        last = max(last, message.log_time)
        file.message_count += 1
    for channel in scan.channels.values():
        if channel.topic not in topics:
            record = topics[channel.topic] = _topic_record(scan, channel)
            info.topics.append(record)
    file.starting_time_ns = first
    file.duration_ns = last - first
    info.files.append(file)
    return scan, file


def _losses(scan: McapScan, file: metadata.FileRecord) -> list[metadata.Loss]:
    """What of one file does not survive recovery: lost chunks, orphans, a cut tail (a file that
    ends between two records, as a killed recorder leaves it after a flush, lost no message)."""
    name = file.path
    losses = [
        metadata.Loss(name, d.describe(), d.start_ns, d.end_ns, d.message_count)
        for d in scan.damage
        if d.chunk
    ]
    if scan.orphans:
        what = f'{scan.orphans} messages on unknown channels (channel records lost)'
        losses.append(metadata.Loss(name, what, messages=scan.orphans))
    if scan.truncated and scan.error != CLEAN_END:
        last = file.starting_time_ns + file.duration_ns if file.message_count else None
        after = 'the last readable record' if last is None else f'log time {last / 1e9:.9g} s'
        what = f'truncated ({scan.error}): what was recorded after {after}'
        losses.append(metadata.Loss(name, what, start_ns=last))
    return losses


def _rewrite(path: Path, tmp: Path, compression: str, info: metadata.BagInfo) -> None:
    """Copy what is readable of ``path`` to a finalized MCAP at ``tmp`` (``info``: the bag's
    rebuilt metadata, its losses and the ``rosbag2`` record)."""
    scan = McapScan(path)
    with open(tmp, 'wb') as stream:
        writer: McapWriter = Writer(stream, compression=COMPRESSIONS[compression])
        started = False
        schema_ids: dict[int, int] = {}
        channel_ids: dict[int, int] = {}
        for record in scan.records():
            if not started:
                library = scan.header.library if scan.header is not None else ''
                writer.start(profile=PROFILE, library=library or LIBRARY)
                _add_lost_record(writer, info)
                started = True
            if isinstance(record, Schema) and record.id not in schema_ids:
                schema_ids[record.id] = writer.register_schema(
                    record.name, record.encoding, record.data
                )
            elif isinstance(record, Channel) and record.id not in channel_ids:
                channel_ids[record.id] = writer.register_channel(
                    record.topic,
                    record.message_encoding,
                    schema_ids.get(record.schema_id, 0),
                    dict(record.metadata),
                )
            elif isinstance(record, Message):
                channel_id = channel_ids.get(record.channel_id)
                if channel_id is None:
                    raise BagError(
                        f'{path}: message on channel {record.channel_id} before its channel'
                    )
                writer.add_message(
                    channel_id, record.log_time, record.data, record.publish_time, record.sequence
                )
            elif isinstance(record, Metadata) and record.name not in _OWN_RECORDS:
                writer.add_metadata(record.name, dict(record.metadata))
        if not started:
            writer.start(profile=PROFILE, library=LIBRARY)
            _add_lost_record(writer, info)
        serialized = metadata.dumps(info, wrapped=False)
        writer.add_metadata('rosbag2', {'serialized_metadata': serialized})
        writer.finish()
        stream.flush()
        os.fsync(stream.fileno())


# Records a rewrite writes itself (not copied from the file it rewrites).
_OWN_RECORDS = ('rosbag2', metadata.LOST_KEY)


def _add_lost_record(writer: McapWriter, info: metadata.BagInfo) -> None:
    """The bag's losses as a metadata record before the first message (kept without
    metadata.yaml: read back by :func:`_custom_data`)."""
    text = (info.custom_data or {}).get(metadata.LOST_KEY)
    if text:
        writer.add_metadata(metadata.LOST_KEY, {metadata.LOST_KEY: text})


def _custom_data(directory: Path, first: Path) -> dict[str, str] | None:
    """What the old metadata.yaml's ``custom_data`` held (the run, gaps, losses), else the run's
    strings in the first file's MCAP record (``metadata.RUN_RECORD``) and the losses its own
    record holds."""
    with contextlib.suppress(BagError):
        if (directory / metadata.METADATA_FILE).exists():
            old = metadata.read(directory).custom_data
            if old:
                return dict(old)
    found: dict[str, str] = {}
    for name in (metadata.RUN_RECORD, metadata.LOST_KEY):
        with contextlib.suppress(BagError):
            found.update(start_record(first, name) or {})
    return found or None


def _with_losses(
    custom: dict[str, str] | None, losses: list[metadata.Loss]
) -> dict[str, str] | None:
    """``custom`` with ``losses`` added to the losses it records already (none repeated)."""
    earlier = metadata.parse_lost((custom or {}).get(metadata.LOST_KEY))
    every = earlier + [loss for loss in losses if loss not in earlier]
    if not every:
        return custom
    return {**(custom or {}), metadata.LOST_KEY: metadata.lost_text(every)}


def recover(directory: str | Path) -> RecoverReport:
    """Make the bag at ``directory`` readable and its metadata.yaml true; returns a report."""
    directory = Path(directory)
    if not directory.is_dir():
        raise BagError(f'bag directory {directory} does not exist')
    # What is on disk is the truth: metadata.yaml may predate the last split.
    files = storage_files(directory, use_metadata=False)
    if not files:
        raise BagError(f'{directory}: no .mcap files to recover')
    report = RecoverReport(directory)
    topics: dict[str, metadata.TopicRecord] = {}
    scans: list[McapScan] = []
    losses: list[metadata.Loss] = []
    for path in files:
        scan, file = _survey(path, report.info, topics)
        scans.append(scan)
        losses += _losses(scan, file)
        rewrite = not scan.finalized or bool(scan.damage or scan.orphans)
        report.files.append(
            FileReport(
                path,
                file.message_count,
                scan.truncated,
                rewrite,
                scan.error,
                scan.damage,
                scan.orphans,
            )
        )
    report.info.custom_data = _with_losses(_custom_data(directory, files[0]), losses)
    for path, scan, file_report in zip(files, scans, report.files, strict=True):
        if not file_report.rewritten:
            continue
        compression = scan.compression if scan.compression in COMPRESSIONS else 'zstd'
        _replace(path, compression, report.info)
    metadata.write(directory, report.info)
    return report


def _replace(path: Path, compression: str, info: metadata.BagInfo) -> None:
    """Rewrite ``path`` via a temporary file and keep the original as ``<file>.orig``; on any
    failure the temporary file is removed and ``path`` is left as it was (BagWriteError for a
    write that failed: a full disk, an I/O error)."""
    tmp = path.with_name(f'.{path.name}.recover.tmp')
    orig = path.with_name(path.name + '.orig')
    try:
        _rewrite(path, tmp, compression, info)
        os.replace(path, orig)
        try:
            os.replace(tmp, path)
        except OSError:
            os.replace(orig, path)
            raise
    except OSError as err:
        raise BagWriteError(
            f'cannot rewrite {path} (via {tmp}): {err}; {path} is unchanged'
        ) from err
    finally:
        tmp.unlink(missing_ok=True)
