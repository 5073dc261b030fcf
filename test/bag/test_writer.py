"""BagWriter: round trip through rosbags and the mcap reader, schemas, metadata, split."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader

from vehicle_sim.bag import mcap_writer, metadata, schema
from vehicle_sim.bag.reader import BagReader
from vehicle_sim.bag.writer import BagWriter
from vehicle_sim.errors import BagError
from vehicle_sim.graph import topics
from vehicle_sim.recorder.channel import message_class

from .conftest import DT_NS, SAMPLE_TOPICS, FillBag, Written, sample_message

STEPS = 120


@pytest.fixture(params=['zstd', 'lz4', 'none'])
def written_bag(
    request: pytest.FixtureRequest, tmp_path: Path, fill_bag: FillBag
) -> tuple[Path, Written]:
    path = tmp_path / 'run'
    with BagWriter(path, compression=request.param) as writer:
        written = fill_bag(writer, STEPS)
    return path, written


def test_rosbags_reads_every_message_back(written_bag: tuple[Path, Written]) -> None:
    path, written = written_bag
    got: dict[str, list[tuple[int, bytes]]] = {name: [] for name in written}
    with AnyReader([path]) as reader:
        assert {c.topic: c.msgcount for c in reader.connections} == {
            n: STEPS for n in SAMPLE_TOPICS
        }
        for connection, timestamp, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)  # schema text is usable
            got[connection.topic].append((timestamp, bytes(raw)))
    assert got == written


def test_mcap_reader_same_bytes_and_channel_metadata(written_bag: tuple[Path, Written]) -> None:
    path, written = written_bag
    with open(path / 'run_0.mcap', 'rb') as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        assert header.profile == 'ros2'
        assert header.library
        got: dict[str, list[tuple[int, bytes]]] = {name: [] for name in written}
        for sch, channel, message in reader.iter_messages(log_time_order=False):
            assert message.publish_time == message.log_time
            assert channel.message_encoding == 'cdr'
            assert sch.encoding == 'ros2msg'
            assert channel.metadata['topic_type_hash'].startswith('RIHS01_')
            assert channel.metadata['topic_type_hash'] == schema.type_hash(sch.name)
            assert yaml.safe_load(channel.metadata['offered_qos_profiles'])[0]['depth'] == 1000
            got[channel.topic].append((message.log_time, message.data))
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == STEPS * len(SAMPLE_TOPICS)
        assert summary.chunk_indexes
        rosbag2 = [m for m in reader.iter_metadata() if m.name == 'rosbag2']
        assert len(rosbag2) == 1
        inner = yaml.safe_load(rosbag2[0].metadata['serialized_metadata'])
        assert inner['message_count'] == STEPS * len(SAMPLE_TOPICS)
    assert got == written


@pytest.mark.parametrize('type_name', sorted(set(SAMPLE_TOPICS.values())))
def test_schema_text_structure(type_name: str) -> None:
    text = schema.message_definition(type_name)
    parts = text.split('\n' + '=' * 80 + '\n')
    assert parts[0] == schema.msg_text(type_name)
    names = [p.split('\n', 1)[0] for p in parts[1:]]
    assert all(n.startswith('MSG: ') for n in names)
    assert len(names) == len(set(names))  # each dependency once
    for part in parts[1:]:
        header, body = part.split('\n', 1)
        assert body == schema.msg_text(header[len('MSG: ') :])


def test_odometry_schema_lists_nested_types() -> None:
    names = [
        line[len('MSG: ') :]
        for line in schema.message_definition('nav_msgs/msg/Odometry').splitlines()
        if line.startswith('MSG: ')
    ]
    assert set(names) == {
        'std_msgs/Header',
        'builtin_interfaces/Time',
        'geometry_msgs/PoseWithCovariance',
        'geometry_msgs/Pose',
        'geometry_msgs/Point',
        'geometry_msgs/Quaternion',
        'geometry_msgs/TwistWithCovariance',
        'geometry_msgs/Twist',
        'geometry_msgs/Vector3',
    }


def test_metadata_yaml_keys_and_counts(written_bag: tuple[Path, Written]) -> None:
    path, written = written_bag
    doc = yaml.safe_load((path / 'metadata.yaml').read_text())
    info = doc['rosbag2_bagfile_information']
    assert list(info) == [
        'version',
        'storage_identifier',
        'duration',
        'starting_time',
        'message_count',
        'topics_with_message_count',
        'compression_format',
        'compression_mode',
        'relative_file_paths',
        'files',
        'custom_data',
        'ros_distro',
    ]
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['ros_distro'] == 'jazzy'
    assert info['relative_file_paths'] == ['run_0.mcap']
    last_ns = max(t for msgs in written.values() for t, _ in msgs)
    assert info['duration'] == {'nanoseconds': last_ns}
    assert info['starting_time'] == {'nanoseconds_since_epoch': 0}
    assert info['message_count'] == STEPS * len(SAMPLE_TOPICS)
    assert info['files'] == [
        {
            'path': 'run_0.mcap',
            'starting_time': {'nanoseconds_since_epoch': 0},
            'duration': {'nanoseconds': last_ns},
            'message_count': STEPS * len(SAMPLE_TOPICS),
        }
    ]
    for entry in info['topics_with_message_count']:
        meta = entry['topic_metadata']
        assert set(meta) == {
            'name',
            'type',
            'serialization_format',
            'offered_qos_profiles',
            'type_description_hash',
        }
        assert meta['serialization_format'] == 'cdr'
        assert isinstance(meta['offered_qos_profiles'], list)  # Jazzy: a sequence
        assert meta['type_description_hash'].startswith('RIHS01_')
        assert entry['message_count'] == len(written[meta['name']])
    with AnyReader([path]) as reader:
        assert reader.message_count == info['message_count']
        assert reader.duration == last_ns + 1  # rosbags counts the end inclusively
        assert {c.topic: c.msgtype for c in reader.connections} == SAMPLE_TOPICS


def test_split_by_size_files_listed_and_readable_together(
    tmp_path: Path,
    fill_bag: FillBag,
) -> None:
    path = tmp_path / 'split'
    with BagWriter(path, max_bag_size=16_000, chunk_size=4_000) as writer:
        written = fill_bag(writer, 300)
    files = sorted(p.name for p in path.glob('*.mcap'))
    assert len(files) >= 3
    assert files[:2] == ['split_0.mcap', 'split_1.mcap']
    info = metadata.read(path)
    assert sorted(f.path for f in info.files) == files
    assert sum(f.message_count for f in info.files) == 300 * len(SAMPLE_TOPICS)
    with AnyReader([path]) as reader:
        counts: dict[str, int] = {}
        for connection, _, _ in reader.messages():
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    assert counts == {n: len(m) for n, m in written.items()}


def test_split_by_duration(tmp_path: Path, fill_bag: FillBag) -> None:
    path = tmp_path / 'dur'
    with BagWriter(path, max_bag_duration_ns=1_000_000_000) as writer:
        fill_bag(writer, 250)  # 2.5 s of sim time at 100 Hz
    info = metadata.read(path)
    assert [f.path for f in info.files] == ['dur_0.mcap', 'dur_1.mcap', 'dur_2.mcap']
    per_step = len(SAMPLE_TOPICS)
    assert [f.message_count for f in info.files] == [n * per_step for n in (100, 100, 50)]


def test_overwrite_refused_then_allowed(tmp_path: Path, fill_bag: FillBag) -> None:
    path = tmp_path / 'again'
    with BagWriter(path) as writer:
        fill_bag(writer, 5)
    with pytest.raises(BagError, match='refusing to overwrite'):
        BagWriter(path)
    with BagWriter(path, overwrite=True) as writer:
        fill_bag(writer, 2)
    assert metadata.read(path).message_count == 2 * len(SAMPLE_TOPICS)


def test_close_twice_and_write_after_close(tmp_path: Path, fill_bag: FillBag) -> None:
    writer = BagWriter(tmp_path / 'twice')
    fill_bag(writer, 1)
    writer.close()
    writer.close()
    with pytest.raises(BagError, match='closed'):
        writer.write('/clock', 0, b'')


def test_unknown_topic_and_bad_compression(tmp_path: Path) -> None:
    with pytest.raises(BagError, match='compression'):
        BagWriter(tmp_path / 'x', compression='gzip')
    with BagWriter(tmp_path / 'y') as writer, pytest.raises(BagError, match='not added'):
        writer.write('/nope', 0, b'')


def test_own_reader_round_trip_and_deserializes(written_bag: tuple[Path, Written]) -> None:
    path, written = written_bag
    got: dict[str, list[tuple[int, bytes]]] = {name: [] for name in written}
    for topic, type_name, log_ns, data in BagReader(path).messages():
        assert type_name == SAMPLE_TOPICS[topic]
        deserialize_message(data, message_class(type_name))
        got[topic].append((log_ns, data))
    assert got == written


def test_reader_rejects_foreign_input(tmp_path: Path) -> None:
    (tmp_path / 'junk').mkdir()
    (tmp_path / 'junk' / 'junk_0.mcap').write_bytes(b'not an mcap file at all')
    with pytest.raises(BagError, match='not an MCAP'):
        list(BagReader(tmp_path / 'junk').messages())
    (tmp_path / 'meta').mkdir()
    (tmp_path / 'meta' / 'metadata.yaml').write_text('just: text\n')
    with pytest.raises(BagError, match='rosbag2_bagfile_information'):
        BagReader(tmp_path / 'meta')


def bag_bytes(path: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(path.iterdir())}


@pytest.mark.parametrize(
    'split',
    [{}, {'max_bag_size': 16_000, 'chunk_size': 4_000}, {'max_bag_duration_ns': 400_000_000}],
    ids=['whole', 'by size', 'by duration'],
)
@pytest.mark.parametrize('batch', [1, 7, 64])
def test_write_many_writes_the_bag_of_add_message_per_message(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, split: dict[str, int], batch: int
) -> None:
    """Batches of any size, through the bulk appender, give the files (every split, chunk,
    index and metadata.yaml) that mcap's ``add_message`` of each message in turn gives."""
    steps = range(120)
    messages = [(n, k * DT_NS, sample_message(n, k)) for k in steps for n in SAMPLE_TOPICS]

    def write(path: Path) -> dict[str, bytes]:
        with BagWriter(path, name='b', flush_interval_s=1e6, **split) as writer:  # type: ignore[arg-type]
            for name, type_name in SAMPLE_TOPICS.items():
                writer.add_topic(name, type_name)
            for at in range(0, len(messages), batch):
                writer.write_many(messages[at : at + batch])
        return bag_bytes(path)

    bulk = write(tmp_path / 'bulk')
    plain = mcap_writer.MessageAppender.__init__

    def per_message(self: mcap_writer.MessageAppender, writer: object, **_: object) -> None:
        plain(self, writer, bulk=False)

    monkeypatch.setattr(mcap_writer.MessageAppender, '__init__', per_message)
    assert write(tmp_path / 'plain') == bulk
    assert len(bulk) > 2 or not split  # metadata.yaml and the split files


def test_write_many_stops_at_an_unknown_topic_with_what_came_before_written(
    tmp_path: Path,
) -> None:
    path = tmp_path / 'run'
    with BagWriter(path) as writer:
        writer.add_topic(topics.CLOCK, 'rosgraph_msgs/msg/Clock')
        good = sample_message(topics.CLOCK, 1)
        with pytest.raises(BagError, match="topic '/nope' was not added"):
            writer.write_many([(topics.CLOCK, DT_NS, good), ('/nope', 2 * DT_NS, b'x')])
    assert [(t, ns, bytes(d)) for t, _, ns, d in BagReader(path).messages()] == [
        (topics.CLOCK, DT_NS, good)
    ]


def test_metadata_yaml_is_written_at_open_when_topics_are_known_and_at_close(
    tmp_path: Path, fill_bag: FillBag, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Not once per topic (a recorder's start rewrote it 17 times, each with an fsync): at open,
    at the first flush after the topics were added, at close; a killed writer's metadata.yaml
    lists every topic once their messages are on disk."""
    writes: list[list[str]] = []
    write = metadata.write
    monkeypatch.setattr(
        metadata,
        'write',
        lambda d, info: writes.append([t.name for t in info.topics]) or write(d, info),
    )
    path = tmp_path / 'run'
    writer = BagWriter(path, chunk_size=4_000)
    assert writes == [[]]
    fill_bag(writer, 50)  # several chunks flushed
    writer.flush()  # then killed: never closed
    assert writes == [[], list(SAMPLE_TOPICS)]
    assert [t.name for t in metadata.read(path).topics] == list(SAMPLE_TOPICS)
    writer.add_topic('/late', 'std_msgs/msg/Float64')
    writer.write('/late', 50 * DT_NS, sample_message(topics.CMD_STEERING, 50))
    writer.flush()  # a topic added later: written again at the next flush
    writer.flush()  # nothing new: not written
    writer.close()
    assert writes[2:] == [[*SAMPLE_TOPICS, '/late']] * 2
    assert metadata.read(path).message_count == 50 * len(SAMPLE_TOPICS) + 1
