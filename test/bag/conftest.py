"""Fixtures of the bag tests: serialized messages of several graph types; damaged files."""

from __future__ import annotations

import io
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from vehicle_sim.bag.writer import BagWriter
from vehicle_sim.graph import topics

DT_NS = 10_000_000  # 100 Hz steps

SAMPLE_TOPICS = {
    topics.CLOCK: 'rosgraph_msgs/msg/Clock',
    topics.CMD_STEERING: 'std_msgs/msg/Float64',
    topics.ODOMETRY: 'nav_msgs/msg/Odometry',
    topics.tyre_force('front'): 'geometry_msgs/msg/WrenchStamped',
    topics.tyre_slip('rear'): 'geometry_msgs/msg/Vector3Stamped',
    topics.wheel_joint_state('front'): 'sensor_msgs/msg/JointState',
}


def _stamp(msg: object, t_ns: int) -> None:
    stamp = msg.clock if isinstance(msg, Clock) else msg.header.stamp  # type: ignore[attr-defined]
    stamp.sec, stamp.nanosec = divmod(t_ns, 1_000_000_000)


def sample_message(topic: str, step: int) -> bytes:
    """Serialized message of ``topic`` at step ``step`` (distinct payload per step)."""
    t_ns = step * DT_NS
    type_name = SAMPLE_TOPICS[topic]
    if type_name.endswith('Float64'):
        return serialize_message(Float64(data=0.001 * step))
    msg = {
        'rosgraph_msgs/msg/Clock': Clock,
        'nav_msgs/msg/Odometry': Odometry,
        'geometry_msgs/msg/WrenchStamped': WrenchStamped,
        'geometry_msgs/msg/Vector3Stamped': Vector3Stamped,
        'sensor_msgs/msg/JointState': JointState,
    }[type_name]()
    _stamp(msg, t_ns)
    if isinstance(msg, Odometry):
        msg.pose.pose.position.x = 0.1 * step
    elif isinstance(msg, WrenchStamped):
        msg.wrench.force.y = -10.0 * step
    elif isinstance(msg, Vector3Stamped):
        msg.vector.x = 0.01 * step
    elif isinstance(msg, JointState):
        # All three arrays filled: Fast CDR leaves uninitialised padding after an empty
        # trailing float64[] and rosbags rejects that size (noted for the lead).
        msg.name = ['front_wheel']
        msg.position = [0.5 * step]
        msg.velocity = [float(step)]
        msg.effort = [0.0]
    return serialize_message(msg)


Written = dict[str, list[tuple[int, bytes]]]
FillBag = Callable[..., Written]  # fill(writer, steps, first=0)


@pytest.fixture
def fill_bag() -> FillBag:
    """Write ``steps`` steps of every sample topic into a BagWriter; returns what was written."""

    def fill(writer: BagWriter, steps: int, first: int = 0) -> Written:
        written: Written = {name: [] for name in SAMPLE_TOPICS}
        for name, type_name in SAMPLE_TOPICS.items():
            writer.add_topic(name, type_name)
        for step in range(first, first + steps):
            for name in SAMPLE_TOPICS:
                data = sample_message(name, step)
                writer.write(name, step * DT_NS, data)
                written[name].append((step * DT_NS, data))
        return written

    return fill


@dataclass
class ChunkInfo:
    """One chunk of an intact file: where it is and the (topic, log time) of its messages."""

    offset: int
    length: int  # whole record, opcode and length field included [bytes]
    start_ns: int
    end_ns: int
    messages: list[tuple[str, int]]


def chunks_of(path: Path) -> list[ChunkInfo]:
    """The chunks of an intact MCAP file, read with the mcap library alone."""
    with open(path, 'rb') as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    topic = {c.id: c.topic for c in summary.channels.values()}
    with open(path, 'rb') as stream:
        found = [r for r in StreamReader(stream, emit_chunks=True).records if isinstance(r, Chunk)]
    assert len(found) == len(summary.chunk_indexes)
    infos = []
    for entry, chunk in zip(summary.chunk_indexes, found, strict=True):
        inner = breakup_chunk(chunk, validate_crc=True)
        msgs = [(topic[m.channel_id], m.log_time) for m in inner if isinstance(m, Message)]
        infos.append(
            ChunkInfo(entry.chunk_start_offset, entry.chunk_length, chunk.message_start_time,
                      chunk.message_end_time, msgs)
        )  # fmt: skip
    return infos


def flip(path: Path, offset: int, mask: int = 0x40) -> None:
    """Flip the bits ``mask`` of the byte at ``offset`` of ``path`` (a damaged disk sector)."""
    data = bytearray(path.read_bytes())
    data[offset] ^= mask
    path.write_bytes(bytes(data))


def chunk_reads(record: bytes) -> bool:
    """Whether the mcap library reads this one chunk record, CRC checked."""
    try:
        chunk = next(
            iter(StreamReader(io.BytesIO(record), skip_magic=True, emit_chunks=True).records)
        )
        assert isinstance(chunk, Chunk)
        breakup_chunk(chunk, validate_crc=True)
    except Exception:  # any failure of the library is the damage sought
        return False
    return True


def flipped(record: bytes, index: int, mask: int = 0x40) -> bytes:
    """``record`` with the bits ``mask`` of its byte ``index`` flipped."""
    damaged = bytearray(record)
    damaged[index] ^= mask
    return bytes(damaged)


def corrupt_records(path: Path, chunk: ChunkInfo) -> None:
    """Flip one bit in ``chunk``'s compressed records, 40 bytes or more before its end, at the
    first byte whose flip the mcap library itself finds (CRC or decompression). A fixed byte
    is not enough: zstd can decode a flip to the same records (a match copying zeros from
    another distance), and which bytes those are changes with the compressor's version and
    with the uninitialised CDR padding rclpy's serializer leaves."""
    record = path.read_bytes()[chunk.offset : chunk.offset + chunk.length]
    assert chunk_reads(record), f'the chunk at offset {chunk.offset} is damaged already'
    back = next(
        (b for b in range(40, chunk.length // 2) if not chunk_reads(flipped(record, -b))), 0
    )
    assert back, f'no flip in the chunk at offset {chunk.offset} is found by mcap'
    flip(path, chunk.offset + chunk.length - back)


def lost_span(chunk: ChunkInfo) -> str:
    """How the reader reports the loss of ``chunk``."""
    return (
        f'log time {chunk.start_ns / 1e9:.9g} .. {chunk.end_ns / 1e9:.9g} s, '
        f'{len(chunk.messages)} messages lost'
    )


@dataclass
class Twins:
    """One recording twice: ``finished`` (closed) and ``killed`` (copied after a flush, before
    the close: chunks and message indexes, no summary), each a bag directory of ``bag_0.mcap``.
    The killed file holds the first ``killed_chunks`` of ``chunks``, at the same offsets."""

    finished: Path
    killed: Path
    chunks: list[ChunkInfo]
    killed_chunks: int


STEPS = 200


@pytest.fixture
def twins(tmp_path: Path, fill_bag: FillBag) -> Twins:
    """200 steps of every sample topic in zstd chunks of ~3 kB (a few steps each)."""
    finished = tmp_path / 'finished'
    writer = BagWriter(finished, chunk_size=3_000, name='bag')
    fill_bag(writer, STEPS)
    writer.flush()
    killed = tmp_path / 'killed'
    shutil.copytree(finished, killed)
    writer.close()
    chunks = chunks_of(finished / 'bag_0.mcap')
    size = (killed / 'bag_0.mcap').stat().st_size
    count = sum(1 for c in chunks if c.offset + c.length <= size)
    assert len(chunks) > 10
    assert count > 10
    return Twins(finished, killed, chunks, count)
