"""A run's bag as a :class:`~vehicle_sim.analysis.timeseries.TimeSeries`, and back.

Which message field carries which column is the topic table
:mod:`vehicle_sim.graph.fields`. Reading needs no ROS: each topic is decoded at once by
:class:`vehicle_sim.graph.cdr.TopicDecoder` from the message definitions the bag itself carries
(its MCAP schemas). Writing encodes with the graph's own codecs
(:mod:`vehicle_sim.graph.messages`, rclpy), as the nodes do. Sample time = header stamp [s]
(``tyre_inputs``, which has none: its log time t_k); ``yaw`` is unwrapped.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vehicle_sim.bag import metadata
from vehicle_sim.bag.batches import MessageBatch
from vehicle_sim.bag.reader import BagReader
from vehicle_sim.errors import BagError
from vehicle_sim.graph import cdr, fields
from vehicle_sim.run_info import RECORD, RunInfo

from .timeseries import COLUMNS, FloatArray, TimeSeries, holes

if TYPE_CHECKING:
    from vehicle_sim.graph.codec import FixedCodec

_PROGRESS_AFTER_S = 2.0
_PROGRESS_MANY_MESSAGES = 200_000
_PROGRESS_EVERY_S = 0.5

# topic -> layout of every topic a bag's columns come from
_LAYOUTS: dict[str, fields.Layout | fields.ArrayLayout] = {
    **{layout.topic: layout for layout in fields.column_layouts()},
    fields.TYRE_INPUTS.topic: fields.TYRE_INPUTS,
}
_ORIENTATION = ('pose.pose.orientation.z', 'pose.pose.orientation.w')


def read_bag(bag_dir: str | Path, progress: TextIO | None = None) -> TimeSeries:
    """The graph topics of a rosbag2 MCAP bag as the runner's columns.

    ``bag_dir`` is the bag directory (every ``*.mcap`` in it, in split order, with or
    without ``metadata.yaml``) or one ``.mcap`` file, read by
    :class:`vehicle_sim.bag.reader.BagReader`. Topics are aligned on the odometry stamps;
    topics stamped differently are interpolated onto them over the span all topics cover.
    ``progress`` receives a status line when the read takes longer than ~2 s or the bag is
    large.
    """
    bag_path = Path(bag_dir)
    streams = _read_topics(_open_bag(bag_path), progress)
    missing = [topic for topic in _LAYOUTS if topic not in streams]
    if missing:
        raise BagError(
            f'{bag_path}: missing required topics {missing} (found {sorted(streams) or "none"})'
        )
    decoded = {topic: _decode(topic, stream) for topic, stream in streams.items()}
    return TimeSeries(_align(decoded, bag_path), str(bag_path))


def write_bag(ts: TimeSeries, bag_dir: str | Path, run: RunInfo | None = None) -> Path:
    """Write the runner columns as the graph's topics to a new rosbag2 MCAP directory.

    One message per topic and row, encoded as the nodes encode them, header stamp = log time =
    ``t``, written uncompressed by :class:`vehicle_sim.bag.writer.BagWriter`, with the run
    record of ``run`` if given (as the recorder writes it). Fields that carry no column (wheel
    angle and torque, the axle inputs but ``dfz``) are NaN.

    Args:
        ts: The runner's columns.
        bag_dir: The new bag directory.
        run: The run record (scenario and vehicle) to store, if any.

    Returns:
        The ``.mcap`` path."""
    from vehicle_sim.bag.writer import BagWriter

    ts.require(COLUMNS)
    stamps_ns = np.rint(ts.t * 1e9).astype(np.int64).tolist()
    rows = {topic: _rows(layout, ts) for topic, layout in _LAYOUTS.items()}
    codecs = {topic: _codec(layout, '') for topic, layout in _LAYOUTS.items()}
    strings = run.strings() if run is not None else None
    records = {RECORD: strings} if strings is not None else None
    with BagWriter(bag_dir, compression='none', custom_data=strings, records=records) as writer:
        for topic, layout in _LAYOUTS.items():
            writer.add_topic(topic, layout.type_name)
        for i, stamp in enumerate(stamps_ns):
            for topic, codec in codecs.items():
                writer.write(topic, stamp, codec.encode(rows[topic][i]))
    return writer.files[0]


# ------------------------------------------------------------------------- writing


def _rows(layout: fields.Layout | fields.ArrayLayout, ts: TimeSeries) -> list[tuple[float, ...]]:
    """Every row's values in ``layout``'s codec order."""
    n = ts.n_samples
    if isinstance(layout, fields.ArrayLayout):
        table = np.full((n, layout.size), math.nan)
        table[:, 0] = np.arange(n)
        table[:, 1] = ts.dt
        for index, field in layout.columns():
            table[:, index] = ts[field.column]
        return [tuple(row) for row in table.tolist()]
    yaw = ts['yaw'].tolist()  # math.sin/cos, as the chassis: numpy's may differ by an ulp
    known = {
        _ORIENTATION[0]: np.array([math.sin(0.5 * v) for v in yaw]),
        _ORIENTATION[1]: np.array([math.cos(0.5 * v) for v in yaw]),
    }
    nan = np.full(n, math.nan)
    values = [ts[f.column] if f.column else known.get(f.path, nan) for f in layout.fields[2:]]
    stamps = [divmod(int(s), 10**9) for s in np.rint(ts.t * 1e9).astype(np.int64).tolist()]
    table = np.column_stack(values).tolist()
    return [(*stamp, *row) for stamp, row in zip(stamps, table, strict=True)]


# ------------------------------------------------------------------------- reading


def _open_bag(bag_path: Path) -> BagReader:
    """A reader of ``bag_path``, checked to be a ``.mcap`` file or a directory holding some."""
    if bag_path.is_file() and bag_path.suffix != '.mcap':
        raise BagError(f'{bag_path}: not a bag; expected a rosbag2 directory or a .mcap file')
    if not bag_path.exists():
        raise BagError(f'{bag_path}: no such bag directory')
    # checked before BagReader parses metadata.yaml, so a stray one is not the reported error
    if bag_path.is_dir() and not any(bag_path.glob('*.mcap')):
        has_metadata = (bag_path / 'metadata.yaml').exists()
        hint = ' (metadata.yaml without .mcap files)' if has_metadata else ''
        raise BagError(f'{bag_path}: not a rosbag2 MCAP bag: no .mcap files{hint}')
    return BagReader(bag_path)


class _Progress:
    r"""A throttled ``\r`` status line, shown only for slow or large reads."""

    def __init__(self, stream: TextIO | None, total: int) -> None:
        self.stream = stream
        self.total = total
        self.start = time.monotonic()
        self.last = 0.0
        self.shown = False

    def update(self, done: int) -> None:
        if self.stream is None:
            return
        now = time.monotonic()
        due = now - self.start > _PROGRESS_AFTER_S or self.total > _PROGRESS_MANY_MESSAGES
        if due and now - self.last >= _PROGRESS_EVERY_S:
            self.last = now
            self.shown = True
            share = f' ({100.0 * done / self.total:.0f} %)' if self.total else ''
            self.stream.write(f'\rreading bag: {done}/{self.total or "?"} messages{share}')
            self.stream.flush()

    def close(self, done: int) -> None:
        if self.stream is not None and self.shown:
            elapsed = time.monotonic() - self.start
            self.stream.write(f'\rreading bag: {done} messages, {elapsed:.1f} s\n')
            self.stream.flush()


class _Stream:
    """One topic's raw messages: type, the first file, its batches (:meth:`payloads`: the CDR
    payloads, :meth:`log_ns`: the log times [ns])."""

    def __init__(self, type_name: str, file: Path) -> None:
        self.type_name = type_name
        self.file = file
        self.batches: list[MessageBatch] = []
        self.definition = ''  # the ros2msg schema text the bag carries for the type

    def log_ns(self) -> NDArray[np.int64]:
        """Every message's log time [ns], in file order."""
        if not self.batches:
            return np.empty(0, dtype=np.int64)
        return np.concatenate([b.log_time for b in self.batches]).astype(np.int64)

    def payloads(self) -> NDArray[np.uint8] | list[bytes]:
        """Every payload in file order: one ``(messages, size)`` array if all are of one size
        (as each batch read them), else ``bytes`` each."""
        blocks = [b.payloads for b in self.batches]
        arrays = [p for p in blocks if not isinstance(p, list)]
        if len(arrays) == len(blocks) and len({a.shape[1] for a in arrays}) == 1:
            return np.concatenate(arrays)
        return [row for batch in self.batches for row in batch.rows()]


def _read_topics(reader: BagReader, progress: TextIO | None) -> dict[str, _Stream]:
    """Raw messages per required topic over all split files.

    A file that ends early (crash while recording) or has a corrupted chunk is an error: data
    is lost (``bag recover`` keeps the rest and reports what).
    """
    info = reader.metadata
    total = sum(t.message_count for t in info.topics if t.name in _LAYOUTS) if info else 0
    meter = _Progress(progress, total)
    streams: dict[str, _Stream] = {}
    done = 0
    with reader:
        for topic, type_name, batch in reader.batches(_LAYOUTS):
            entry = streams.get(topic)
            if entry is None:
                entry = streams[topic] = _Stream(type_name, reader.scans[-1].path)
            entry.batches.append(batch)
            done += len(batch)
            meter.update(done)
    meter.close(done)
    for topic, stream in streams.items():
        stream.definition = reader.definition(topic)[1]
    problem = reader.problem()
    if problem:
        bag_dir = reader.path if reader.path.is_dir() else reader.path.parent
        raise BagError(
            f'{problem}; run `vehicle-sim bag recover {bag_dir}` to make the bag readable'
        )
    return streams


def _codec(layout: fields.Layout | fields.ArrayLayout, run_id: str) -> FixedCodec:
    from vehicle_sim.graph import messages  # rclpy: writing only

    if isinstance(layout, fields.ArrayLayout):
        return messages.tyre_inputs_codec(run_id)
    return messages.codec_of(layout)


def _decode(topic: str, stream: _Stream) -> tuple[FloatArray, dict[str, FloatArray]]:
    """Stamps [s] and columns of one topic, sorted by stamp, duplicates keep the last."""
    layout = _LAYOUTS[topic]
    if stream.type_name and stream.type_name != layout.type_name:
        raise BagError(
            f'{stream.file}: topic {topic} has type {stream.type_name}; expected '
            f'{layout.type_name}'
        )
    if isinstance(layout, fields.ArrayLayout):
        named = [(f.column, f'data[{index}]') for index, f in layout.columns()]
    else:
        named = [(f.column, f.path) for f in layout.fields if f.column]
        named += [(path, path) for path in _ORIENTATION if path in layout.paths]
        named += [('sec', layout.fields[0].path), ('nanosec', layout.fields[1].path)]
    table = _table(stream, layout, [path for _, path in named])
    if isinstance(layout, fields.ArrayLayout):
        sec, nanosec = np.divmod(stream.log_ns(), 10**9)
        stamps = sec + nanosec * 1e-9
    else:
        stamps = table[:, -2] + table[:, -1] * 1e-9
    order = np.argsort(stamps, kind='stable')
    stamps, table = stamps[order], table[order]
    # keep the last of equal stamps: a republished step supersedes the first
    keep = np.append(np.diff(stamps) > 0.0, True)
    columns = {name: table[keep, j] for j, (name, _) in enumerate(named)}
    if topic == fields.ODOMETRY.topic:
        z, w = (columns.pop(path).tolist() for path in _ORIENTATION)
        yaw = [fields.quaternion_yaw(a, b) for a, b in zip(z, w, strict=True)]
        columns[fields.YAW[0]] = np.unwrap(np.array(yaw, dtype=np.float64))
    columns.pop('sec', None)
    columns.pop('nanosec', None)
    return stamps[keep], columns


def _table(
    stream: _Stream, layout: fields.Layout | fields.ArrayLayout, paths: list[str]
) -> NDArray[np.float64]:
    """``paths``' values in every message of ``stream`` (rows), decoded without ROS."""
    text = stream.definition
    if not text:  # a bag without schemas: the definitions installed here, if any
        from vehicle_sim.bag.schema import message_definition

        text = message_definition(layout.type_name)
    try:
        decoder = cdr.TopicDecoder(cdr.parse(text, layout.type_name), layout.type_name, paths)
        payloads = stream.payloads()
        if isinstance(payloads, list):
            return decoder.decode(payloads)
        return decoder.decode_rows(payloads)
    except cdr.CdrError as err:
        raise BagError(
            f'{stream.file}: cannot deserialize {layout.topic} as {layout.type_name}: {err}'
        ) from err


def _align(
    decoded: dict[str, tuple[FloatArray, dict[str, FloatArray]]], bag_path: Path
) -> dict[str, FloatArray]:
    """Columns on the odometry stamps; interpolated where a topic's stamps differ, but never
    across a hole in a topic's stamps (odometry stamps inside one are dropped: the series then
    has a hole there too, see :func:`~vehicle_sim.analysis.timeseries.longest_intact`)."""
    base, _ = decoded[fields.ODOMETRY.topic]
    identical = all(np.array_equal(s, base) for s, _ in decoded.values())
    if not identical:
        lo = max(float(s[0]) for s, _ in decoded.values())
        hi = min(float(s[-1]) for s, _ in decoded.values())
        base = base[(base >= lo) & (base <= hi)]
        for stamps, _ in decoded.values():
            base = base[~_inside_holes(base, stamps)]
        if base.size == 0:
            raise BagError(f'{bag_path}: the topics share no common time span')
    merged: dict[str, FloatArray] = {'t': base}
    for stamps, columns in decoded.values():
        for name, values in columns.items():
            merged[name] = values if identical else np.interp(base, stamps, values)
    return {name: merged[name] for name in COLUMNS}


def _inside_holes(base: FloatArray, stamps: FloatArray) -> NDArray[np.bool_]:
    """Which of ``base`` lie strictly inside a hole of ``stamps`` (``timeseries.holes``)."""
    at = holes(stamps)
    if at.size == 0 or base.size == 0:
        return np.zeros(base.shape, dtype=np.bool_)
    before = np.clip(np.searchsorted(stamps, base, side='right') - 1, 0, stamps.size - 1)
    return np.isin(before, at) & (base > stamps[before])


def recorded_holes(bag_path: Path) -> list[str]:
    """What a bag directory's metadata.yaml says is missing: what ``bag recover`` lost and the
    recorder's gaps (empty without metadata.yaml, for a ``.mcap`` file or a CSV)."""
    if not (bag_path / metadata.METADATA_FILE).is_file():
        return []
    info = metadata.read(bag_path)
    gaps = metadata.gaps_of(info)
    return [f'lost by bag recover: {loss.describe()}' for loss in metadata.losses_of(info)] + [
        f'recorder gap: {topic} misses {metadata.describe_gap(gap)}'
        for topic, spans in sorted(gaps.items())
        for gap in spans
    ]


def yaw_through_quaternion(yaw: ArrayLike) -> FloatArray:
    """``yaw`` [rad] as a bag gives it back: encoded as the chassis' odometry orientation
    (0, 0, sin(yaw/2), cos(yaw/2)), decoded and unwrapped as :func:`read_bag` does (the
    quaternion does not fix the float exactly: a few ulps apart)."""
    decoded = [
        fields.quaternion_yaw(math.sin(0.5 * v), math.cos(0.5 * v))
        for v in np.asarray(yaw, dtype=np.float64).tolist()
    ]
    return np.unwrap(np.array(decoded, dtype=np.float64))
