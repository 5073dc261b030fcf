"""MessageAppender (bag/mcap_writer.py): messages added to mcap's open chunk many at a time
give the file, byte for byte, that mcap's own ``Writer.add_message`` of each gives: message
records, chunks (any compression), message indexes, statistics and summary; with the bulk
path off it is ``add_message`` itself."""

from __future__ import annotations

import io
import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from vehicle_sim.bag.mcap_writer import MESSAGE_OVERHEAD, MessageAppender

CHANNELS = 3
Message = tuple[int, int, bytes]  # channel (0-based), log time [ns], data

messages_st = st.lists(
    st.tuples(
        st.integers(0, CHANNELS - 1),
        st.integers(0, 2**40),
        st.binary(max_size=64),
    ),
    max_size=60,
)
# where the messages are cut into runs, and after which runs the chunk is flushed
cuts_st = st.lists(st.integers(0, 60), max_size=8)


def mcap_file(
    messages: list[Message],
    cuts: list[int],
    flushes: list[int],
    *,
    appender: bool,
    bulk: bool = True,
    compression: CompressionType = CompressionType.ZSTD,
) -> bytes:
    """The MCAP file of ``messages`` (cut into runs at ``cuts``, a chunk flushed after the
    runs numbered in ``flushes``), added by a MessageAppender or by ``add_message``."""
    out = io.BytesIO()
    writer = Writer(out, chunk_size=2**62, compression=compression)
    writer.start(profile='ros2', library='test')
    schema = writer.register_schema(name='std_msgs/msg/Float64', encoding='ros2msg', data=b'x')
    ids = [writer.register_channel(f'/t{i}', 'cdr', schema, {}) for i in range(CHANNELS)]
    add = MessageAppender(writer, bulk=bulk)
    bounds = sorted({0, len(messages), *(min(c, len(messages)) for c in cuts)})
    for number, (start, end) in enumerate(zip(bounds, bounds[1:], strict=False)):
        run = messages[start:end]
        if appender:
            add.add([ids[c] for c, _, _ in run], [t for _, t, _ in run], [d for _, _, d in run])
        else:
            for channel, log_time, data in run:
                writer.add_message(ids[channel], log_time, data, log_time, 0)
        if number in flushes:
            writer.flush()
    writer.finish()
    return out.getvalue()


@settings(max_examples=150, deadline=None)
@given(messages=messages_st, cuts=cuts_st, flushes=st.lists(st.integers(0, 8), max_size=4))
def test_runs_added_at_once_write_the_bytes_of_add_message_per_message(
    messages: list[Message], cuts: list[int], flushes: list[int]
) -> None:
    expected = mcap_file(messages, cuts, flushes, appender=False)
    assert mcap_file(messages, cuts, flushes, appender=True) == expected


@pytest.mark.parametrize('compression', list(CompressionType), ids=lambda c: c.name)
@pytest.mark.parametrize('bulk', [True, False], ids=['bulk', 'add_message'])
def test_every_compression_and_the_fallback_write_the_same_bytes(
    compression: CompressionType, *, bulk: bool
) -> None:
    messages = [(k % CHANNELS, 1_000_000 * (k // 2), bytes(range(k % 50))) for k in range(400)]
    cuts, flushes = [7, 100, 101, 250], [1, 3]
    expected = mcap_file(messages, cuts, flushes, appender=False, compression=compression)
    got = mcap_file(messages, cuts, flushes, appender=True, bulk=bulk, compression=compression)
    assert got == expected


def test_the_file_reads_back_with_log_time_publish_time_and_sequence() -> None:
    messages = [(2, 5, b'late'), (0, 3, b'early'), (2, 9, b'')]
    stream = io.BytesIO(mcap_file(messages, [], [], appender=True))
    reader = make_reader(stream)
    got = [(c.topic, m.log_time, m.publish_time, m.sequence, m.data)
           for _, c, m in reader.iter_messages(log_time_order=False)]  # fmt: skip
    assert got == [('/t2', 5, 5, 0, b'late'), ('/t0', 3, 3, 0, b'early'), ('/t2', 9, 9, 0, b'')]
    summary = reader.get_summary()
    assert summary is not None and summary.statistics is not None
    stats = summary.statistics
    assert (stats.message_count, stats.message_start_time, stats.message_end_time) == (3, 3, 9)
    assert [i.message_start_time for i in summary.chunk_indexes] == [3]


def test_a_message_record_is_its_data_and_the_overhead() -> None:
    """The record by the MCAP spec: opcode 0x05, record length, channel id, sequence, log and
    publish time, data; the overhead the bag writer counts per message is all but the data."""
    assert MESSAGE_OVERHEAD == 1 + 8 + 2 + 4 + 8 + 8
    data = mcap_file([(1, 7, b'abc')], [], [], appender=True, compression=CompressionType.NONE)
    record = struct.pack('<BQHIQQ', 0x05, 2 + 4 + 8 + 8 + 3, 2, 0, 7, 7) + b'abc'
    assert data.count(record) == 1  # channel ids count from 1: /t1 is 2


def test_the_installed_mcap_takes_the_bulk_path() -> None:
    """The appender reaches into mcap's Writer; with an mcap that renamed what it uses it falls
    back to add_message (same bytes, the old cost): this says so."""
    assert MessageAppender(Writer(io.BytesIO())).bulk
    assert not MessageAppender(object()).bulk
