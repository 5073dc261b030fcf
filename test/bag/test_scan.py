"""The scan (through the reader) on damaged files: a corrupted chunk is skipped and named, garbage
is a BagError."""

from __future__ import annotations

import os
import struct
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vehicle_sim.analysis import bag_info, bag_io
from vehicle_sim.analysis.timeseries import synthetic
from vehicle_sim.bag.reader import BagReader
from vehicle_sim.bag.scan import MAGIC, McapScan
from vehicle_sim.bag.writer import BagWriter
from vehicle_sim.errors import BagError

from .conftest import (
    SAMPLE_TOPICS,
    STEPS,
    ChunkInfo,
    FillBag,
    Twins,
    chunk_reads,
    chunks_of,
    corrupt_records,
    flip,
    flipped,
    lost_span,
)

WrittenFile = tuple[Path, list[ChunkInfo], list[tuple[str, int]]]


def messages_of(path: Path) -> list[tuple[str, int]]:
    return [(topic, t) for topic, _, t, _ in BagReader(path).messages()]


@pytest.fixture
def written(twins: Twins) -> WrittenFile:
    """The finished twin: (its file, its chunks, every message written in file order)."""
    mcap = twins.finished / 'bag_0.mcap'
    everything = messages_of(mcap)
    assert len(everything) == STEPS * len(SAMPLE_TOPICS)
    assert [m for c in twins.chunks for m in c.messages] == everything
    return mcap, twins.chunks, everything


@pytest.mark.parametrize('which', [0, 5, -1])
def test_corrupted_chunk_is_skipped_and_named(written: WrittenFile, which: int) -> None:
    mcap, infos, everything = written
    bad = infos[which]
    corrupt_records(mcap, bad)
    reader = BagReader(mcap)
    # The first chunk also holds the channels: the summary's copies stand in for them.
    assert messages_of(mcap) == [m for m in everything if m not in bad.messages]
    list(reader.messages())
    problem = reader.problem()
    assert problem.startswith(f'{mcap}: corrupted chunk at offset {bad.offset} (')
    assert 'CRC' in problem or 'Zstd' in problem
    assert problem.endswith(lost_span(bad))
    assert 'truncated' not in problem
    assert reader.truncated == []
    assert reader.damaged == [mcap]


def test_a_flip_decoded_to_the_same_records_is_no_damage(written: WrittenFile) -> None:
    """zstd can decode a flipped bit to the very same records (a match copying zeros from
    another distance): the CRC holds, nothing is lost and nothing is reported. This is why
    the tests damage a chunk where the mcap library finds it (``corrupt_records``)."""
    mcap, infos, everything = written
    data = mcap.read_bytes()
    harmless = next(
        (
            c.offset + c.length - back
            for c in infos[1:]
            for back in range(1, c.length // 2)
            if chunk_reads(flipped(data[c.offset : c.offset + c.length], -back))
        ),
        None,
    )
    assert harmless is not None  # 7 of the last 199 bytes of chunk 5 where this was written
    flip(mcap, harmless)
    reader = BagReader(mcap)
    assert [(topic, t) for topic, _, t, _ in reader.messages()] == everything
    assert reader.problem() == ''
    assert reader.damaged == []


# a damaged chunk header: (byte in the record, mask)
HEADER_DAMAGE = {'opcode': (0, 0x40), 'length_high': (6, 0x40), 'length_low': (1, 0x04)}


@pytest.mark.parametrize('damage', sorted(HEADER_DAMAGE))
@pytest.mark.parametrize('which', [0, 5])
def test_damaged_chunk_header_is_read_by_the_chunk_index(
    written: WrittenFile, damage: str, which: int
) -> None:
    """The summary's chunk index has the chunk's offset and length, its CRC vouches for it."""
    mcap, infos, everything = written
    bad = infos[which]
    where, mask = HEADER_DAMAGE[damage]
    flip(mcap, bad.offset + where, mask)
    reader = BagReader(mcap)
    got = [(topic, t) for topic, _, t, _ in reader.messages()]
    assert sorted(got) == sorted(everything)  # the chunk read by the index comes last
    problem = reader.problem()
    assert problem.startswith(f'{mcap}: corrupted record at offset {bad.offset} (chunk header')
    assert problem.endswith('read by the chunk index, CRC holds)')
    assert 'lost' not in problem


@pytest.mark.parametrize('where', ['start', 'chunk_length', 'end'])
def test_damaged_summary_is_not_trusted(written: WrittenFile, where: str) -> None:
    """A flip in the summary (say a chunk index entry's length) must not misplace chunks: its
    CRC fails, the file is read as written, and the damage is noted for recover."""
    mcap, infos, everything = written
    data = mcap.read_bytes()
    footer = len(data) - len(MAGIC) - 29
    start = struct.unpack_from('<Q', data, footer + 9)[0]
    entry = data.index(struct.pack('<QQ', infos[5].offset, infos[5].length), start)
    flip(mcap, {'start': start, 'chunk_length': entry + 8, 'end': footer - 1}[where], 0x04)
    reader = BagReader(mcap)
    assert messages_of(mcap) == everything
    list(reader.messages())
    assert reader.problem() == (
        f'{mcap}: corrupted record at offset {start} '
        '(summary section CRC mismatch: summary not used)'
    )


def test_chunk_with_a_huge_inner_length_is_lost_not_a_crash(written: WrittenFile) -> None:
    """records_length (u64, after start, end, size, CRC and the 'zstd' string) above 2^63."""
    mcap, infos, everything = written
    bad = infos[5]
    flip(mcap, bad.offset + 9 + 8 + 8 + 8 + 4 + 4 + len('zstd') + 7, 0x80)
    reader = BagReader(mcap)
    assert messages_of(mcap) == [m for m in everything if m not in bad.messages]
    list(reader.messages())
    assert reader.problem().startswith(f'{mcap}: corrupted chunk at offset {bad.offset} (')
    assert reader.problem().endswith(lost_span(bad))


def test_a_length_leading_into_a_chunk_does_not_duplicate_it(
    tmp_path: Path, fill_bag: FillBag
) -> None:
    """Uncompressed chunks hold plain records: a message index length grown into the next
    chunk must not read that chunk's tail as top-level messages and then the chunk again."""
    path = tmp_path / 'plain'
    with BagWriter(path, chunk_size=3_000, compression='none') as writer:
        fill_bag(writer, 50)
    mcap = path / 'plain_0.mcap'
    infos = chunks_of(mcap)
    everything = messages_of(mcap)
    index = infos[3].offset + infos[3].length  # the first message index record after chunk 3
    data = mcap.read_bytes()
    assert data[index] == 0x07
    length = struct.unpack_from('<Q', data, index + 1)[0]
    target = next(c for c in infos if c.offset > index + 9 + length + 100)
    # the first inner record of ``target``: after opcode, length, start, end, size, CRC, the
    # empty compression string and the records length
    inner = target.offset + 9 + 8 + 8 + 8 + 4 + 4 + 8
    grow = inner - (index + 9 + length)
    mcap.write_bytes(data[: index + 1] + struct.pack('<Q', length + grow) + data[index + 9 :])
    reader = BagReader(mcap)
    got = [(topic, t) for topic, _, t, _ in reader.messages()]
    assert sorted(got) == sorted(everything)
    assert f'a record length before it leads into the chunk at offset {target.offset}' in (
        reader.problem()
    )


def test_corrupted_chunk_of_a_killed_recording(twins: Twins) -> None:
    """No summary (the recorder died): the chunk's own header and message indexes tell."""
    killed = twins.killed / 'bag_0.mcap'
    intact = twins.chunks[: twins.killed_chunks]
    everything = [m for c in intact for m in c.messages]
    bad = intact[5]
    corrupt_records(killed, bad)
    scan = McapScan(killed)
    got = [(channel.topic, msg.log_time) for channel, _, msg in scan.messages()]
    assert got == [m for m in everything if m not in bad.messages]
    assert scan.truncated
    assert scan.problem().startswith(f'{killed}: corrupted chunk at offset {bad.offset} (')
    assert lost_span(bad) in scan.problem()


def test_from_bag_names_the_corrupted_chunk(tmp_path: Path) -> None:
    path = tmp_path / 'run'
    mcap = bag_io.write_bag(
        synthetic(duration=2.0), path
    )  # uncompressed: the chunk CRC finds the flip
    bad = chunks_of(mcap)[1]
    flip(mcap, bad.offset + bad.length - 40)
    with pytest.raises(BagError) as info:
        bag_io.read_bag(path)
    text = str(info.value)
    assert f'corrupted chunk at offset {bad.offset}' in text
    assert lost_span(bad) in text
    assert 'truncated' not in text
    assert 'bag recover' in text


@pytest.mark.parametrize(
    'body',
    [
        b'\x22' + b'\xff' * 8 + b'garbage',  # not a header
        b'\x01' + b'\xff' * 8 + b'abc',  # a header as long as 2^64 - 1 bytes
        b'\x01\x05' + b'\x00' * 7 + b'ab',  # a header cut short
    ],
)
def test_garbage_after_the_magic(tmp_path: Path, body: bytes) -> None:
    path = tmp_path / 'junk.mcap'
    path.write_bytes(MAGIC + body)
    with pytest.raises(BagError, match='junk.mcap'):
        bag_io.read_bag(path)


def _record(opcode: int, body: bytes) -> bytes:
    return struct.pack('<BQ', opcode, len(body)) + body


def _string(text: str) -> bytes:
    return struct.pack('<I', len(text)) + text.encode()


HEADER = _record(0x01, _string('ros2') + _string('test'))


@settings(
    max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(body=st.binary(max_size=300), after_header=st.booleans())
def test_any_bytes_after_the_magic_read_or_raise_bag_error(
    tmp_path: Path, body: bytes, after_header: bool
) -> None:
    path = tmp_path / 'any.mcap'
    path.write_bytes(MAGIC + (HEADER if after_header else b'') + body)
    scan = McapScan(path)
    try:
        list(scan.records())
    except BagError as err:
        assert 'any.mcap' in str(err)
    else:
        assert scan.truncated or scan.finalized or scan.damage
        assert scan.problem() == '' or scan.problem().startswith(str(path))


@pytest.mark.timeout(60)  # stepping through the zeros took minutes: fail by name instead
@pytest.mark.parametrize('into', [0, 100], ids=['between-chunks', 'inside-a-chunk'])
def test_a_tail_of_zeros_is_read_as_cut_where_they_start(twins: Twins, into: int) -> None:
    """A crash leftover: the file cut, then extended with zeros to 1 GB (sparse: no disk used).
    Reading stops at the first zero record head and says so; the chunks before it are kept (a
    chunk the cut goes through is lost, named as corrupted)."""
    mcap = twins.killed / 'bag_0.mcap'
    cut = twins.chunks[3]
    os.truncate(mcap, cut.offset + into)
    os.truncate(mcap, 1 << 30)
    zeros = cut.offset + (cut.length if into else 0)
    reader = BagReader(twins.killed)
    assert messages_of(twins.killed) == [m for c in twins.chunks[:3] for m in c.messages]
    list(reader.messages())
    assert reader.truncated == [mcap]
    problem = reader.problem()
    assert problem.endswith(
        f'truncated MCAP file (zero-filled from offset {zeros}, read as cut there); the '
        'recording was interrupted'
    )
    assert ('corrupted chunk at offset' in problem) == bool(into)
    assert f'truncated: bag_0.mcap: zero-filled from offset {zeros}, read as cut there' in (
        bag_info.info_lines(twins.killed)
    )
    with pytest.raises(BagError, match=f'zero-filled from offset {zeros}'):
        bag_io.read_bag(twins.killed)
