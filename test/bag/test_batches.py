"""The batched read of a bag finds exactly the messages the per-message read finds (same log
times, same bytes, same order per topic) and says the same about damage, for intact, odd-chunked,
compressed, truncated and damaged files; a chunk's message index is used when it checks out and
ignored when it does not."""

from __future__ import annotations

import shutil
import struct
from pathlib import Path

import pytest
from mcap.records import Chunk, Message, MessageIndex
from mcap.stream_reader import StreamReader
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from vehicle_sim.bag import batches
from vehicle_sim.bag.batches import MessageBatch
from vehicle_sim.bag.chunks import breakup
from vehicle_sim.bag.reader import BagReader
from vehicle_sim.bag.scan import McapScan
from vehicle_sim.bag.writer import BagWriter

from .conftest import FillBag, Twins, chunks_of, corrupt_records, flip

RECORDED = Path(__file__).parents[1] / 'graph' / 'recorded' / 'recorded_0.mcap'
CHATTER = '/chatter'  # std_msgs/String: a variable-size type, each message of its own size

PerTopic = dict[str, list[tuple[int, bytes]]]


def _state(scan: McapScan) -> tuple[object, ...]:
    return (
        scan.truncated,
        scan.finalized,
        scan.error,
        scan.orphans,
        [d.describe() for d in scan.damage],
        sorted(scan.channels),
        sorted(scan.schemas),
    )


def per_message(path: Path) -> tuple[PerTopic, tuple[object, ...]]:
    """Every message of ``path`` per topic, read one by one (McapScan.messages)."""
    scan = McapScan(path)
    found: PerTopic = {}
    for channel, _, msg in scan.messages():
        found.setdefault(channel.topic, []).append((msg.log_time, msg.data))
    return found, _state(scan)


def batched(path: Path, topics: set[str] | None = None) -> tuple[PerTopic, tuple[object, ...]]:
    """The same, read in batches (McapScan.batches)."""
    scan = McapScan(path)
    found: PerTopic = {}
    for item in scan.batches(topics):
        if isinstance(item, MessageBatch):
            rows = list(zip(item.log_time.tolist(), item.rows(), strict=True))
        elif isinstance(item, Message):
            rows = [(item.log_time, item.data)]
        else:
            continue
        found.setdefault(scan.channels[item.channel_id].topic, []).extend(rows)
    return found, _state(scan)


def assert_same_read(path: Path) -> PerTopic:
    one, state = per_message(path)
    many, batch_state = batched(path)
    assert many == one
    assert batch_state == state
    return one


def _fill_chatter(writer: BagWriter, steps: int) -> None:
    writer.add_topic(CHATTER, 'std_msgs/msg/String')
    for step in range(steps):
        writer.write(CHATTER, step * 10_000_000 + 1, serialize_message(String(data='x' * step)))


def test_the_recorded_graph_bag() -> None:
    found = assert_same_read(RECORDED)
    assert sum(map(len, found.values())) == 152  # every message of it (mcap's statistics)


def test_only_the_topics_asked_for() -> None:
    everything, _ = per_message(RECORDED)
    wanted = {'/vehicle/odometry', '/vehicle/tyre_inputs'}
    found, _ = batched(RECORDED, wanted)
    assert found == {topic: everything[topic] for topic in wanted}


@pytest.mark.parametrize('compression', ['none', 'lz4', 'zstd'])
@pytest.mark.parametrize('chunk_size', [200, 3_000, 1 << 20])
def test_compressions_and_chunkings(
    tmp_path: Path, fill_bag: FillBag, compression: str, chunk_size: int
) -> None:
    with BagWriter(tmp_path / 'b', compression=compression, chunk_size=chunk_size) as writer:
        written = fill_bag(writer, 40)
        _fill_chatter(writer, 40)
    found = assert_same_read(writer.files[0])
    assert {topic: found[topic] for topic in written} == written
    assert len({len(data) for _, data in found[CHATTER]}) > 10


def test_a_killed_recording(twins: Twins) -> None:
    assert_same_read(twins.killed / 'bag_0.mcap')


@pytest.mark.parametrize('where', ['inside', 'after', 'index'])
def test_a_file_cut_short(twins: Twins, tmp_path: Path, where: str) -> None:
    source = twins.finished / 'bag_0.mcap'
    chunk = twins.chunks[2]
    cut = {
        'inside': chunk.offset + chunk.length // 2,  # in the chunk
        'after': chunk.offset + chunk.length,  # its message indexes lost
        'index': chunk.offset + chunk.length + 20,  # in its first message index
    }[where]
    path = tmp_path / 'cut.mcap'
    path.write_bytes(source.read_bytes()[:cut])
    found = assert_same_read(path)
    assert sum(map(len, found.values())) == sum(len(c.messages) for c in twins.chunks[:2]) + (
        len(chunk.messages) if where != 'inside' else 0
    )


def test_a_corrupted_chunk(twins: Twins) -> None:
    path = twins.finished / 'bag_0.mcap'
    corrupt_records(path, twins.chunks[1])
    found = assert_same_read(path)
    assert sum(map(len, found.values())) == sum(len(c.messages) for c in twins.chunks) - len(
        twins.chunks[1].messages
    )


@pytest.mark.parametrize('which', ['finished', 'killed'])
def test_a_lost_first_chunk_with_the_channel_records(twins: Twins, which: str) -> None:
    """Its channels come from the summary (finished: adopted) or not at all (killed: orphans)."""
    path = (twins.finished if which == 'finished' else twins.killed) / 'bag_0.mcap'
    corrupt_records(path, twins.chunks[0])
    found = assert_same_read(path)
    scan = McapScan(path)
    list(scan.batches())
    assert (scan.orphans > 0) == (which == 'killed')
    assert found or which == 'killed'


def test_a_damaged_message_index(twins: Twins, tmp_path: Path) -> None:
    path = tmp_path / 'bag_0.mcap'
    shutil.copy(twins.finished / 'bag_0.mcap', path)
    chunk = twins.chunks[1]
    flip(path, chunk.offset + chunk.length + 9 + 6 + 8, 0x01)  # its first entry's offset
    assert_same_read(path)


# ------------------------------------------------------------ a chunk and its index by hand


def _chunk_and_indexes(path: Path) -> list[tuple[Chunk, list[MessageIndex]]]:
    found: list[tuple[Chunk, list[MessageIndex]]] = []
    with path.open('rb') as stream:
        for record in StreamReader(stream, emit_chunks=True).records:
            if isinstance(record, Chunk):
                found.append((record, []))
            elif isinstance(record, MessageIndex) and found:
                found[-1][1].append(record)
    return found


def _body(channel: int, entries: list[tuple[int, int]]) -> bytes:
    data = b''.join(struct.pack('<QQ', t, offset) for t, offset in entries)
    return struct.pack('<HI', channel, len(data)) + data


def _flat(items: list[batches.Item]) -> tuple[list[object], list[tuple[int, int, bytes]]]:
    """The other records in order, and (channel, log time, payload) of every message, each
    channel's in order."""
    others, rows = [], []
    for item in items:
        if isinstance(item, MessageBatch):
            times = item.log_time.tolist()
            rows += [(item.channel_id, t, p) for t, p in zip(times, item.rows(), strict=True)]
        else:
            others.append(item)
    return others, sorted(rows, key=lambda r: r[0])  # stable: a channel's order kept


def _expected(chunk: Chunk) -> tuple[list[object], list[tuple[int, int, bytes]]]:
    records = breakup(chunk)
    rows = [(m.channel_id, m.log_time, m.data) for m in records if isinstance(m, Message)]
    others = [r for r in records if not isinstance(r, Message)]
    assert others, 'the first chunk records schemas and channels too'
    return others, sorted(rows, key=lambda r: r[0])


def _damaged_indexes(indexes: list[MessageIndex]) -> dict[str, list[bytes]]:
    first, *rest = indexes
    entries = list(first.records)
    tail = [_body(i.channel_id, list(i.records)) for i in rest]
    return {
        'intact': [_body(first.channel_id, entries), *tail],
        'one missing': [_body(first.channel_id, entries[1:]), *tail],
        'one index missing': tail,
        'an offset off by one': [
            _body(first.channel_id, [(entries[0][0], entries[0][1] + 1), *entries[1:]]),
            *tail,
        ],
        'one twice': [_body(first.channel_id, [entries[0], *entries]), *tail],
        'another channel': [_body(first.channel_id + 1000, entries), *tail],
        'beyond the chunk': [_body(first.channel_id, [(0, 1 << 40), *entries[1:]]), *tail],
        'cut short': [_body(first.channel_id, entries)[:-3], *tail],
    }


@pytest.mark.parametrize('case', list(_damaged_indexes(_chunk_and_indexes(RECORDED)[0][1])))
def test_an_index_that_does_not_check_out_is_walked(case: str) -> None:
    chunk, indexes = _chunk_and_indexes(RECORDED)[0]
    bodies = _damaged_indexes(indexes)[case]
    assert _flat(batches.read(chunk, bodies, {})) == _expected(chunk)


def _walked_whole(chunk: Chunk, bodies: list[bytes], monkeypatch: pytest.MonkeyPatch) -> bool:
    spans: list[tuple[int, int]] = []
    real = batches.walk

    def spy(data: bytes, pos: int, end: int) -> tuple[list[int], list[object]]:
        spans.append((pos, end))
        return real(data, pos, end)  # type: ignore[return-value]

    monkeypatch.setattr(batches, 'walk', spy)
    batches.read(chunk, bodies, {})
    return (0, chunk.uncompressed_size) in spans


def test_an_index_that_checks_out_is_used(monkeypatch: pytest.MonkeyPatch) -> None:
    for chunk, indexes in _chunk_and_indexes(RECORDED):
        intact = [_body(i.channel_id, list(i.records)) for i in indexes]
        assert not _walked_whole(chunk, intact, monkeypatch)
        assert _walked_whole(chunk, intact[1:], monkeypatch)


def test_reader_batches_carry_topic_and_type() -> None:
    with BagReader(RECORDED.parent) as reader:
        one = [(topic, type_name, t) for topic, type_name, t, _ in reader.messages()]
        many = [
            (topic, type_name, t)
            for topic, type_name, batch in reader.batches()
            for t in batch.log_time.tolist()
        ]
    assert sorted(many) == sorted(one)
    assert chunks_of(RECORDED)  # the sample has chunks to batch
