"""The ROS-free CDR decoder agrees with rclpy value for value, and with the nodes' codecs on
where each field lies.

``recorded/`` holds real messages of every topic of a graph run (``vehicle-sim run
ex4_step_steer_small``: its first three messages and every thousandth of each topic, markers
included), with the schemas the recorder wrote.
"""

from __future__ import annotations

import importlib
import math
import struct
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message

from vehicle_sim.bag import schema
from vehicle_sim.bag.reader import BagReader
from vehicle_sim.graph import cdr, fields, messages
from vehicle_sim.graph.codec import FixedCodec, _get, padding

RECORDED = Path(__file__).parent / 'recorded'
GRAPH_TYPES = sorted({layout.type_name for layout in fields.LAYOUTS})


def _bits(value: Any) -> Any:
    """A float as its bit pattern (NaN == NaN, -0.0 != 0.0); anything else as it is."""
    return struct.pack('<d', value) if isinstance(value, float) else value


def _rclpy_value(msg: Any, path: str) -> Any:
    value = _get(msg, path)
    if isinstance(value, bytes):  # a uint8 / byte field
        return value[0]
    return float(value) if isinstance(value, (float, np.floating)) else value


def get_message(type_name: str) -> Any:
    """The rclpy message class of 'pkg/msg/Type'."""
    package, _, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


def _defs(type_name: str) -> cdr.Definitions:
    return cdr.parse(schema.message_definition(type_name), type_name)


def _assert_walk_is_rclpy(type_name: str, data: bytes) -> cdr.Walk:
    found = cdr.walk(_defs(type_name), type_name, data)
    msg = deserialize_message(data, get_message(type_name))
    assert found.values, type_name
    for path, value in found.values.items():
        expected = _rclpy_value(msg, path)
        assert _bits(value) == _bits(expected), (type_name, path)
    return found


def _recorded() -> list[tuple[str, str, bytes]]:
    return [
        (topic, type_name, data) for topic, type_name, _, data in BagReader(RECORDED).messages()
    ]


def test_the_recorded_sample_has_every_topic_the_graph_publishes() -> None:
    recorded = {topic for topic, _, _ in _recorded()}
    published = {t.name for t in fields.graph_topics()} - set(fields.topics.COMMAND_TOPICS)
    assert published <= recorded


@pytest.mark.parametrize('index', range(len(_recorded())))
def test_every_recorded_message_walks_to_rclpy_s_values(index: int) -> None:
    topic, type_name, data = _recorded()[index]
    found = _assert_walk_is_rclpy(type_name, data)
    # every primitive field was read, at an offset inside the message
    assert all(4 <= at < found.end for at, _ in found.offsets.values()), topic


@pytest.mark.parametrize('type_name', GRAPH_TYPES)
def test_the_bag_s_schema_parses_as_the_installed_definition(type_name: str) -> None:
    reader = BagReader(RECORDED)
    list(reader.messages())
    carried = {name: text for name, text in (reader.definition(t) for t in reader.scan())}
    if type_name in carried:
        assert cdr.parse(carried[type_name], type_name) == _defs(type_name)
    assert cdr.short_name(type_name) in _defs(type_name)


def _codecs() -> dict[str, FixedCodec]:
    codecs = {layout.topic: messages.codec_of(layout) for layout in fields.column_layouts()}
    codecs |= {
        'tyre_inputs': messages.tyre_inputs_codec('run-7'),
        'command_batch': messages.command_batch_codec(),
        'progress': messages.progress_codec(),
        'end': messages.end_codec(),
        'answer': messages.answer_codec('path_follower'),
        'clock': messages.clock_codec(),
        'float64': messages.float64_codec(),
    }
    return codecs


CODECS = _codecs()


def _type_name(codec: FixedCodec) -> str:
    module = codec.msg_type.__module__.split('.')[0]
    return f'{module}/msg/{codec.msg_type.__name__}'


@pytest.mark.parametrize('name', sorted(CODECS))
def test_the_walk_finds_each_field_where_the_nodes_codec_puts_it(name: str) -> None:
    """One layout: the walk's offsets and padding are the probing codec's, field by field."""
    codec = CODECS[name]
    data = codec.encode([7] * len(codec.fields))
    found = cdr.walk(_defs(_type_name(codec)), _type_name(codec), data)
    assert [found.offsets[p][0] for p in codec.fields] == [codec.offset(p) for p in codec.fields]
    template = deserialize_message(data, codec.msg_type)
    assert found.padding == padding(template, serialize_message(template))


def _random_payloads(
    data: st.DataObject, codec: FixedCodec, other_layout: Callable[[Any], None]
) -> list[bytes]:
    """1-12 encoded messages of random values (NaN and infinities included); some, drawn at
    random, changed by ``other_layout`` on their rclpy message and serialized again."""
    floats = st.floats(allow_nan=True, allow_infinity=True)
    payloads = []
    for _ in range(data.draw(st.integers(1, 12))):
        values = [data.draw(st.integers(0, 2**31 - 1)), data.draw(st.integers(0, 10**9 - 1))]
        raw = codec.encode([*values, *(data.draw(floats) for _ in codec.fields[2:])])
        if data.draw(st.booleans()):
            msg = deserialize_message(raw, codec.msg_type)
            other_layout(msg)
            raw = serialize_message(msg)
        payloads.append(raw)
    return payloads


@settings(max_examples=30, deadline=None)
@given(data=st.data())
def test_a_topic_decodes_at_once_as_rclpy_decodes_each_message(data: st.DataObject) -> None:
    """Random values (NaN and infinities included), some messages in another frame or with
    another joint name: the whole-topic decode equals rclpy's message by message."""
    codec = CODECS[fields.WHEEL_JOINT.for_wheel('rear').topic]

    def other_layout(msg: Any) -> None:
        msg.header.frame_id = data.draw(st.sampled_from(['', 'x', 'odom_longer']))
        msg.name = [data.draw(st.sampled_from(['rear_wheel_joint', 'rear_wheel_jointx']))]

    payloads = _random_payloads(data, codec, other_layout)
    table = cdr.TopicDecoder(_defs(_type_name(codec)), _type_name(codec), codec.fields).decode(
        payloads
    )
    for row, raw in zip(table.tolist(), payloads, strict=True):
        msg = deserialize_message(raw, codec.msg_type)
        assert [_bits(v) for v in row] == [_bits(float(_get(msg, p))) for p in codec.fields]


@settings(max_examples=30, deadline=None)
@given(data=st.data())
def test_rows_of_one_size_decode_as_the_payloads_do(data: st.DataObject) -> None:
    """decode_rows (the payloads as the rows of one byte array, as a bag's batches give them)
    equals decode bit for bit, and rclpy: also where a message's joint name differs in a byte
    (the same size, another layout's bytes: walked on its own)."""
    codec = CODECS[fields.WHEEL_JOINT.for_wheel('rear').topic]

    def other_layout(msg: Any) -> None:
        msg.name = ['rear_wheel_jOint']

    payloads = _random_payloads(data, codec, other_layout)
    decoder = cdr.TopicDecoder(_defs(_type_name(codec)), _type_name(codec), codec.fields)
    rows = np.frombuffer(b''.join(payloads), dtype=np.uint8).reshape(len(payloads), -1)
    table = decoder.decode_rows(rows)
    assert table.tobytes() == decoder.decode(payloads).tobytes()
    for row, raw in zip(table.tolist(), payloads, strict=True):
        msg = deserialize_message(raw, codec.msg_type)
        assert [_bits(v) for v in row] == [_bits(float(_get(msg, p))) for p in codec.fields]


def test_no_rows_decode_to_an_empty_table() -> None:
    decoder = cdr.TopicDecoder(_defs(fields.ACCELERATION.type_name), fields.ACCELERATION.type_name,
                               fields.ACCELERATION.paths)  # fmt: skip
    assert decoder.decode_rows(np.empty((0, 64), dtype=np.uint8)).shape == (0, 4)


def test_messages_of_another_length_are_decoded_one_by_one() -> None:
    codec = messages.tyre_inputs_codec('a')
    other = messages.tyre_inputs_codec('another-run')
    payloads = [codec.encode([float(i)] * len(codec.fields)) for i in range(3)]
    payloads.insert(1, other.encode([math.nan] * len(other.fields)))
    decoder = cdr.TopicDecoder(
        _defs(fields.TYRE_INPUTS.type_name),
        'std_msgs/msg/Float64MultiArray',
        ['data[0]', 'data[13]'],
    )
    table = decoder.decode(payloads)
    assert table[[0, 2, 3]].tolist() == [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]
    assert np.isnan(table[1]).all()


def test_a_field_a_message_lacks_is_an_error() -> None:
    short = messages.progress_codec().encode([1.0])
    decoder = cdr.TopicDecoder(
        _defs('std_msgs/msg/Float64MultiArray'), 'std_msgs/msg/Float64MultiArray', ['data[3]']
    )
    with pytest.raises(cdr.CdrError, match=r'data\[3\]'):
        decoder.decode([short])


@pytest.mark.parametrize('cut', [1, 5, 9])
def test_a_cut_message_is_an_error(cut: int) -> None:
    codec = CODECS['clock']
    raw = codec.encode([1, 2])
    with pytest.raises(cdr.CdrError):
        cdr.walk(_defs('rosgraph_msgs/msg/Clock'), 'rosgraph_msgs/msg/Clock', raw[: -cut - 3])


def test_a_big_endian_or_foreign_payload_is_an_error() -> None:
    with pytest.raises(cdr.CdrError, match='little-endian'):
        cdr.walk(
            _defs('std_msgs/msg/Float64'), 'std_msgs/msg/Float64', b'\x00\x00\x00\x00' + bytes(8)
        )


def test_constants_defaults_comments_and_array_forms_parse() -> None:
    text = (
        '# a comment\n'
        'int32 A=1\n'
        'string B = "x # not a comment"\n'
        'float64 x 0.5  # default value\n'
        'float64[3] fixed\n'
        'int8[] seq\n'
        'int8[<=4] bounded\n'
        'string<=8 name\n'
        'Header header\n'
        'Point p\n'
        '================================================================================\n'
        'MSG: pkg/Point\n'
        'float64 y\n'
    )
    defs = cdr.parse(text, 'pkg/msg/Thing')
    assert defs['pkg/Thing'] == (
        cdr.FieldDef('x', 'float64'),
        cdr.FieldDef('fixed', 'float64', length=3),
        cdr.FieldDef('seq', 'int8', sequence=True),
        cdr.FieldDef('bounded', 'int8', sequence=True),
        cdr.FieldDef('name', 'string'),
        cdr.FieldDef('header', 'std_msgs/Header'),
        cdr.FieldDef('p', 'pkg/Point'),
    )
    assert defs['pkg/Point'] == (cdr.FieldDef('y', 'float64'),)


@pytest.mark.parametrize(
    ('text', 'match'),
    [('wstring w\n', 'wstring'), ('float64\n', 'TYPE NAME'), ('float64[x] a\n', 'syntax')],
)
def test_a_definition_it_cannot_read_is_an_error(text: str, match: str) -> None:
    with pytest.raises(cdr.CdrError, match=match):
        cdr.parse(text, 'pkg/msg/Bad')


def test_an_undefined_type_is_an_error() -> None:
    defs = cdr.parse('pkg/Missing m\n', 'pkg/msg/Outer')
    with pytest.raises(cdr.CdrError, match='pkg/Missing is not defined'):
        cdr.walk(defs, 'pkg/msg/Outer', b'\x00\x01\x00\x00' + bytes(8))
