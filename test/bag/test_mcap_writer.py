"""bag/mcap_writer.py: the size of a message record besides its data, which the bag writer
counts towards its chunk size, is the record mcap's ``Writer.add_message`` writes by the MCAP
spec."""

from __future__ import annotations

import io
import struct

from mcap.writer import CompressionType, Writer

from vehicle_sim.bag.mcap_writer import MESSAGE_OVERHEAD


def test_a_message_record_is_its_data_and_the_overhead() -> None:
    """The record by the MCAP spec: opcode 0x05, record length, channel id, sequence, log and
    publish time, data; the overhead the bag writer counts per message is all but the data."""
    assert MESSAGE_OVERHEAD == 1 + 8 + 2 + 4 + 8 + 8
    out = io.BytesIO()
    writer = Writer(out, chunk_size=2**62, compression=CompressionType.NONE)
    writer.start(profile='ros2', library='test')
    schema = writer.register_schema(name='std_msgs/msg/Float64', encoding='ros2msg', data=b'x')
    channel = writer.register_channel('/t', 'cdr', schema, {})
    writer.add_message(channel, 7, b'abc', 7, 0)
    writer.finish()
    record = struct.pack('<BQHIQQ', 0x05, MESSAGE_OVERHEAD - 9 + 3, channel, 0, 7, 7) + b'abc'
    assert out.getvalue().count(record) == 1
