"""Bags <-> time series: our writer, an independent writer (rosbags), damaged and odd bags."""

from __future__ import annotations

import io
import math
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vehicle_sim.analysis import bag_io
from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries, synthetic
from vehicle_sim.bag import schema
from vehicle_sim.bag.batches import MessageBatch
from vehicle_sim.bag.reader import BagReader
from vehicle_sim.errors import BagError
from vehicle_sim.graph import cdr, fields, topics
from vehicle_sim.physics.step import COLUMNS as STEP_COLUMNS

# Values pass through float64 CDR unchanged; yaw goes through a quaternion (sin/cos/atan2).
EXACT = 1e-12


@pytest.fixture(scope='module')
def run() -> TimeSeries:
    return synthetic(duration=2.0, steer=0.1, t_step=0.5)


@pytest.fixture(scope='module')
def bag(run: TimeSeries, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp('bags') / 'step'
    bag_io.write_bag(run, path)
    return path


def assert_same(a: TimeSeries, b: TimeSeries, tol: float = EXACT) -> None:
    assert list(a) == list(b)
    for name in a:
        np.testing.assert_allclose(a[name], b[name], rtol=0.0, atol=tol, err_msg=name)


def test_bag_round_trip(run: TimeSeries, bag: Path) -> None:
    assert (bag / 'metadata.yaml').is_file()
    assert_same(run, bag_io.read_bag(bag))


def test_a_bag_has_the_csv_columns(bag: Path) -> None:
    """The runner's CSV and a bag's series: the same columns in the same order."""
    assert tuple(bag_io.read_bag(bag)) == STEP_COLUMNS


def test_load_transfer_comes_from_tyre_inputs(run: TimeSeries, bag: Path) -> None:
    back = bag_io.read_bag(bag)
    assert np.array_equal(back['dfz_front'], run['dfz_front'])
    assert np.array_equal(back['dfz_rear'], run['dfz_rear'])
    assert not np.array_equal(run['dfz_front'], run['dfz_rear'])


def test_bag_without_metadata_and_split_files(run: TimeSeries, tmp_path: Path) -> None:
    half = run.n_samples // 2
    first = TimeSeries({n: v[:half] for n, v in run.items()})
    second = TimeSeries({n: v[half:] for n, v in run.items()})
    bag_io.write_bag(first, tmp_path / 'split')
    bag_io.write_bag(second, tmp_path / 'part')
    # split index 10 after 2 checks the numeric (not lexical) order of *_N.mcap
    (tmp_path / 'part' / 'part_0.mcap').rename(tmp_path / 'split' / 'split_10.mcap')
    (tmp_path / 'split' / 'split_0.mcap').rename(tmp_path / 'split' / 'split_2.mcap')
    (tmp_path / 'split' / 'metadata.yaml').unlink()
    assert_same(run, bag_io.read_bag(tmp_path / 'split'))


def test_single_mcap_file(run: TimeSeries, bag: Path) -> None:
    assert_same(run, bag_io.read_bag(bag / 'step_0.mcap'))


def test_own_bag_is_readable_by_rosbags(run: TimeSeries, bag: Path) -> None:
    """The schema text we write is a valid ros2msg definition for an independent reader."""
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        assert {c.topic for c in reader.connections} == set(bag_io._LAYOUTS)
        seen = {}
        for connection, _stamp, raw in reader.messages():
            # Fast-CDR (rclpy) pads a JointState to 8 bytes at the end, which rosbags' strict
            # size check rejects; that is the reader's strictness, not a schema problem.
            if connection.topic not in seen and connection.msgtype != 'sensor_msgs/msg/JointState':
                seen[connection.topic] = reader.deserialize(raw, connection.msgtype)
    odom = seen[topics.ODOMETRY]
    assert odom.pose.pose.position.x == run['x'][0]
    assert odom.twist.twist.linear.x == run['u'][0]
    assert seen[topics.tyre_force('front')].wrench.force.z == run['fz_front'][0]
    assert seen[topics.TYRE_INPUTS].data[11] == run['dfz_rear'][0]
    assert len(seen) == 8


def _wheel_makers(T: Any, ts: TimeSeries, w: str, vector: Any) -> dict[str, tuple[str, Any]]:
    """topic -> (type, (row, header) -> message) of wheel ``w``'s topics, for rosbags."""
    v3 = T['geometry_msgs/msg/Vector3']

    def wrench(w: str) -> object:
        return lambda i, h: T['geometry_msgs/msg/WrenchStamped'](
            header=h,
            wrench=T['geometry_msgs/msg/Wrench'](
                force=v3(x=ts[f'fx_{w}'][i], y=ts[f'fy_{w}'][i], z=ts[f'fz_{w}'][i]),
                torque=v3(x=0.0, y=0.0, z=ts[f'mz_{w}'][i]),
            ),
        )

    def joint(w: str) -> object:
        return lambda i, h: T['sensor_msgs/msg/JointState'](
            header=h, name=[w], position=np.zeros(1),
            velocity=np.array([ts[f'omega_{w}'][i]]), effort=np.zeros(0),
        )  # fmt: skip

    return {
        topics.tyre_force(w): ('geometry_msgs/msg/WrenchStamped', wrench(w)),
        topics.tyre_slip(w): (
            'geometry_msgs/msg/Vector3Stamped',
            vector(f'kappa_{w}', f'alpha_{w}', ''),
        ),
        topics.wheel_joint_state(w): ('sensor_msgs/msg/JointState', joint(w)),
    }


def _odometry_maker(T: Any, ts: TimeSeries) -> Any:
    v3 = T['geometry_msgs/msg/Vector3']
    cov = np.zeros(36)

    def odometry(i: int, h: object) -> object:
        yaw = ts['yaw'][i]
        pose = T['geometry_msgs/msg/Pose'](
            position=T['geometry_msgs/msg/Point'](x=ts['x'][i], y=ts['y'][i], z=0.0),
            orientation=T['geometry_msgs/msg/Quaternion'](
                x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
            ),
        )
        twist = T['geometry_msgs/msg/Twist'](
            linear=v3(x=ts['u'][i], y=ts['v'][i], z=0.0), angular=v3(x=0.0, y=0.0, z=ts['r'][i])
        )
        return T['nav_msgs/msg/Odometry'](
            header=h, child_frame_id='base_link',
            pose=T['geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=cov),
            twist=T['geometry_msgs/msg/TwistWithCovariance'](twist=twist, covariance=cov),
        )  # fmt: skip

    return odometry


def _tyre_inputs_maker(T: Any, ts: TimeSeries) -> Any:
    def tyre_inputs(i: int, h: object) -> object:
        """The README's layout by hand: front dfz in data[5], rear in data[11]."""
        data = np.zeros(14)
        data[0], data[1], data[5], data[11] = i, ts.dt, ts['dfz_front'][i], ts['dfz_rear'][i]
        dim = T['std_msgs/msg/MultiArrayDimension'](label='k,dt,...;run=', size=14, stride=14)
        layout = T['std_msgs/msg/MultiArrayLayout'](dim=[dim], data_offset=0)
        return T['std_msgs/msg/Float64MultiArray'](layout=layout, data=data)

    return tyre_inputs


def write_reference_bag(
    path: Path,
    ts: TimeSeries,
    skip: tuple[str, ...] = (),
    offset: dict[str, float] | None = None,
    missing: dict[str, range] | None = None,
) -> None:
    """A bag written by rosbags (independent writer) from ``ts``; ``offset`` shifts a topic's
    stamps [s]; ``skip`` leaves topics out, ``missing`` a topic's rows."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    T = store.types
    offset = offset or {}

    def header(t: float) -> object:
        ns = int(round(t * 1e9))
        return T['std_msgs/msg/Header'](
            stamp=T['builtin_interfaces/msg/Time'](sec=ns // 10**9, nanosec=ns % 10**9),
            frame_id='odom',
        )

    v3 = T['geometry_msgs/msg/Vector3']
    zero = v3(x=0.0, y=0.0, z=0.0)

    def vector(*names: str) -> object:
        return lambda i, h: T['geometry_msgs/msg/Vector3Stamped'](
            header=h, vector=v3(*(ts[n][i] if n else 0.0 for n in names))
        )

    def accel(i: int, h: object) -> object:
        return T['geometry_msgs/msg/AccelStamped'](
            header=h, accel=T['geometry_msgs/msg/Accel'](
                linear=v3(x=ts['ax'][i], y=ts['ay'][i], z=0.0), angular=zero
            ),
        )  # fmt: skip

    makers = {
        topics.TYRE_INPUTS: ('std_msgs/msg/Float64MultiArray', _tyre_inputs_maker(T, ts)),
        topics.ODOMETRY: ('nav_msgs/msg/Odometry', _odometry_maker(T, ts)),
        topics.ACCELERATION: ('geometry_msgs/msg/AccelStamped', accel),
        topics.CMD_APPLIED: (
            'geometry_msgs/msg/Vector3Stamped',
            vector('steering_angle', 'drive_torque', 'brake_torque'),
        ),
    }
    for w in topics.WHEELS:
        makers.update(_wheel_makers(T, ts, w, vector))
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {
            topic: writer.add_connection(topic, type_name, typestore=store)
            for topic, (type_name, _) in makers.items()
            if topic not in skip
        }
        for i, t in enumerate(ts.t):
            for topic, connection in connections.items():
                if i in (missing or {}).get(topic, ()):
                    continue
                stamp = t + offset.get(topic, 0.0)
                msg = makers[topic][1](i, header(stamp))
                data = store.serialize_cdr(msg, makers[topic][0])
                writer.write(connection, int(round(stamp * 1e9)), data)


def test_reference_writer_bag(run: TimeSeries, tmp_path: Path) -> None:
    write_reference_bag(tmp_path / 'ref', run)
    assert_same(run, bag_io.read_bag(tmp_path / 'ref'))


def test_topics_on_other_stamps_are_interpolated(tmp_path: Path) -> None:
    # linear signals, so interpolation between half-step-shifted stamps is exact (all values,
    # yaw included, stay within (-pi, pi] so the quaternion round trip needs no unwrapping)
    t = np.round(np.arange(201) * 1e-3, 12)
    ts = TimeSeries({n: 0.5 * t + 0.1 * k for k, n in enumerate(COLUMNS)} | {'t': t})
    write_reference_bag(tmp_path / 'shift', ts, offset={topics.ACCELERATION: 0.0005})
    back = bag_io.read_bag(tmp_path / 'shift')
    # the acceleration topic starts half a step later: the common span drops the first step
    assert back.t[0] == pytest.approx(0.001)
    assert back.t[-1] == pytest.approx(0.2)
    for k, name in enumerate(COLUMNS[1:], start=1):
        # the acceleration values were written at stamps 0.5 ms late
        shift = 0.0005 if name in ('ax', 'ay') else 0.0
        np.testing.assert_allclose(back[name], 0.5 * (back.t - shift) + 0.1 * k, atol=1e-9)


def test_a_hole_in_one_topic_is_not_interpolated_across(tmp_path: Path) -> None:
    """Rows 50..69 of the acceleration topic are missing (a recorder gap) and the other topics
    are stamped half a step apart (so they are interpolated): no odometry stamp inside the hole
    is kept, so no acceleration value is invented there."""
    t = np.round(np.arange(201) * 1e-3, 12)
    ts = TimeSeries({n: 0.5 * t + 0.1 * k for k, n in enumerate(COLUMNS)} | {'t': t})
    write_reference_bag(
        tmp_path / 'hole',
        ts,
        offset={topics.CMD_APPLIED: 0.0005},
        missing={topics.ACCELERATION: range(50, 70)},
    )
    back = bag_io.read_bag(tmp_path / 'hole')
    assert not np.any((back.t > 0.049 + 1e-9) & (back.t < 0.070 - 1e-9))
    assert np.any(np.isclose(back.t, 0.049)) and np.any(np.isclose(back.t, 0.070))


def test_missing_topics_are_named(run: TimeSeries, tmp_path: Path) -> None:
    short = TimeSeries({n: v[:50] for n, v in run.items()})
    skip = (topics.ACCELERATION, topics.tyre_slip('rear'))
    write_reference_bag(tmp_path / 'partial', short, skip=skip)
    with pytest.raises(BagError) as info:
        bag_io.read_bag(tmp_path / 'partial')
    text = str(info.value)
    assert 'partial' in text
    assert all(topic in text for topic in skip)
    assert topics.ODOMETRY not in text.split('found')[0]


@pytest.mark.parametrize('keep', [0.5, 0.9, 0.01])
def test_truncated_mcap_raises_bag_error(bag: Path, tmp_path: Path, keep: float) -> None:
    copy = tmp_path / 'cut'
    shutil.copytree(bag, copy)
    mcap = copy / 'step_0.mcap'
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * keep)])
    with pytest.raises(BagError, match='step_0.mcap'):
        bag_io.read_bag(copy)


@pytest.mark.parametrize(
    ('name', 'content', 'fragment'),
    [
        ('notes.txt', b'hello', 'not a bag'),
        ('fake.mcap', b'this is not an mcap file at all', 'fake.mcap'),
        ('empty.mcap', b'', 'empty.mcap'),
    ],
)
def test_non_bag_file_raises_bag_error(
    tmp_path: Path, name: str, content: bytes, fragment: str
) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(BagError, match=fragment):
        bag_io.read_bag(path)


def test_directory_without_mcap_raises(tmp_path: Path) -> None:
    (tmp_path / 'metadata.yaml').write_text('rosbag2_bagfile_information: {}\n')
    with pytest.raises(BagError, match='no .mcap files'):
        bag_io.read_bag(tmp_path)
    with pytest.raises(BagError, match='no such bag'):
        bag_io.read_bag(tmp_path / 'absent')


class SteppingClock:
    """A monotonic clock that moves ``step_s`` seconds at every reading, and only then (from
    1000 s: far from 0, as the system's is)."""

    def __init__(self, step_s: float) -> None:
        self.step_s, self.now = step_s, 1000.0

    def monotonic(self) -> float:
        self.now += self.step_s
        return self.now


@pytest.fixture
def read_clock(monkeypatch: pytest.MonkeyPatch) -> Callable[[float], None]:
    """Set the clock bag_io's progress line reads: the read's wall time, whatever the machine's
    load (its elapsed time decides whether the line shows)."""

    def use(step_s: float) -> None:
        monkeypatch.setattr(bag_io, 'time', SteppingClock(step_s))

    return use


def test_progress_line_for_large_reads(bag: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bag_io, '_PROGRESS_MANY_MESSAGES', 0)
    stream = io.StringIO()
    bag_io.read_bag(bag, progress=stream)
    assert 'reading bag:' in stream.getvalue()
    assert stream.getvalue().endswith('\n')


def test_progress_line_for_slow_reads(
    bag: Path, read_clock: Callable[[float], None], monkeypatch: pytest.MonkeyPatch
) -> None:
    """1 s per clock reading: one at the start, one per update (a batch read), one at the end;
    the line shows from the first update past _PROGRESS_AFTER_S (2 s), the third."""
    read_clock(1.0)
    counts: list[int] = []
    update = bag_io._Progress.update

    def counted(self: bag_io._Progress, done: int) -> None:
        counts.append(done)
        update(self, done)

    monkeypatch.setattr(bag_io._Progress, 'update', counted)
    stream = io.StringIO()
    bag_io.read_bag(bag, progress=stream)
    lines = stream.getvalue().split('\r')[1:]
    assert len(counts) >= 3
    assert lines[0].startswith(f'reading bag: {counts[2]}/')
    assert lines[-1] == f'reading bag: {counts[-1]} messages, {len(counts) + 1:.1f} s\n'
    assert len(lines) == len(counts) - 2 + 1  # every update from the third on, and the last


def test_no_progress_line_for_small_reads(bag: Path, read_clock: Callable[[float], None]) -> None:
    read_clock(0.001)  # 1 ms per 1000 messages, however loaded the machine
    stream = io.StringIO()
    bag_io.read_bag(bag, progress=stream)
    assert stream.getvalue() == ''


def test_yaw_is_unwrapped(tmp_path: Path) -> None:
    t = np.round(np.arange(3001) * 1e-3, 12)
    base = synthetic(duration=3.0)
    ts = TimeSeries({**base, 'yaw': 4.0 * t})  # 12 rad: crosses +pi and 3 pi
    bag_io.write_bag(ts, tmp_path / 'spin')
    np.testing.assert_allclose(bag_io.read_bag(tmp_path / 'spin')['yaw'], 4.0 * t, atol=1e-9)


RECORDED = Path(__file__).parents[1] / 'graph' / 'recorded'  # a graph run's bag (a sample)


def _all_paths(layout: fields.Layout | fields.ArrayLayout) -> list[str]:
    if isinstance(layout, fields.ArrayLayout):
        return [f'data[{i}]' for i in range(layout.size)]
    return list(layout.paths)


@pytest.mark.parametrize('source', ['graph', 'written'])
def test_each_topic_decodes_as_each_message_walks(bag: Path, source: str) -> None:
    """The batched read and decode of every analysed topic equals walking each message of the
    per-message read on its own (every field, bit for bit), and took the array path."""
    path = RECORDED if source == 'graph' else bag
    with BagReader(path) as reader:
        streams = bag_io._read_topics(reader, None)
    with BagReader(path) as reader:
        each = [(topic, data) for topic, _, _, data in reader.messages(bag_io._LAYOUTS)]
    assert sorted(streams) == sorted(bag_io._LAYOUTS)
    for topic, stream in streams.items():
        layout = bag_io._LAYOUTS[topic]
        paths = _all_paths(layout)
        assert not isinstance(stream.payloads(), list), topic  # one array: the fast path
        table = bag_io._table(stream, layout, paths)
        defs = cdr.parse(schema.message_definition(layout.type_name), layout.type_name)
        walked = [cdr.walk(defs, layout.type_name, data).values for t, data in each if t == topic]
        expected = np.array([[float(v[p]) for p in paths] for v in walked])
        assert table.tobytes() == expected.tobytes(), topic


def test_batches_of_other_sizes_are_decoded_as_bytes() -> None:
    stream = bag_io._Stream('std_msgs/msg/Float64MultiArray', Path('x.mcap'))
    one = np.arange(2 * 8, dtype=np.uint8).reshape(2, 8)
    other = np.arange(12, dtype=np.uint8).reshape(1, 12)
    stream.batches = [
        MessageBatch(1, np.array([1, 2], dtype=np.uint64), one),
        MessageBatch(1, np.array([3], dtype=np.uint64), other),
        MessageBatch(1, np.array([4], dtype=np.uint64), [b'abc']),
    ]
    assert stream.payloads() == [one[0].tobytes(), one[1].tobytes(), other[0].tobytes(), b'abc']
    assert stream.log_ns().tolist() == [1, 2, 3, 4]
    stream.batches = stream.batches[:1]
    assert np.array_equal(stream.payloads(), one)
