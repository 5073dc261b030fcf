"""rosbag2 ``metadata.yaml`` (version 9, as ROS 2 Jazzy writes it): build, write, read.

The offered QoS profiles are one list of dicts per topic; :func:`qos_dicts` is the single source
of both the ``metadata.yaml`` entry and the MCAP channel's ``offered_qos_profiles`` string
(:func:`qos_yaml`), because readers (rosbags) drop a channel whose two copies disagree.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from vehicle_sim.errors import BagError, BagWriteError
from vehicle_sim.yaml_file import parse_yaml, read_text

if TYPE_CHECKING:  # reading a bag needs no rclpy
    from rclpy.qos import QoSProfile

METADATA_FILE = 'metadata.yaml'
VERSION = 9
STORAGE_IDENTIFIER = 'mcap'
SERIALIZATION_FORMAT = 'cdr'
ROS_DISTRO = 'jazzy'

# rmw's RMW_DURATION_INFINITE, which Fast DDS reports for an unset (zero) QoS duration.
_INFINITE = {'sec': 9223372036, 'nsec': 854775807}


def _policy(value: Any) -> str:
    name = getattr(value, 'name', str(value))
    return name.lower()


def _duration(value: Any) -> dict[str, int]:
    nanoseconds = int(getattr(value, 'nanoseconds', 0))
    if nanoseconds <= 0:
        return dict(_INFINITE)
    return {'sec': nanoseconds // 1_000_000_000, 'nsec': nanoseconds % 1_000_000_000}


def qos_dicts(profiles: Iterable[QoSProfile]) -> list[dict[str, Any]]:
    """Offered QoS profiles in rosbag2 v9 form (policy names, durations as sec/nsec)."""
    return [
        {
            'history': _policy(p.history),
            'depth': int(p.depth),
            'reliability': _policy(p.reliability),
            'durability': _policy(p.durability),
            'deadline': _duration(p.deadline),
            'lifespan': _duration(p.lifespan),
            'liveliness': _policy(p.liveliness),
            'liveliness_lease_duration': _duration(p.liveliness_lease_duration),
            'avoid_ros_namespace_conventions': bool(p.avoid_ros_namespace_conventions),
        }
        for p in profiles
    ]


def qos_yaml(dicts: Sequence[Mapping[str, Any]]) -> str:
    """The MCAP channel metadata string of a QoS list (what rosbag2 stores per channel)."""
    if not dicts:
        return ''
    return yaml.safe_dump(list(dicts), sort_keys=False, default_flow_style=False).strip()


def parse_qos_yaml(text: str) -> list[dict[str, Any]]:
    """Inverse of :func:`qos_yaml` (empty string: no profiles)."""
    if not text:
        return []
    value = parse_yaml(text, BagError, 'offered_qos_profiles is not YAML')
    if not isinstance(value, list):
        raise BagError(f'offered_qos_profiles is {type(value).__name__}, expected a list')
    return value


@dataclass
class TopicRecord:
    """One topic of a bag: what metadata.yaml lists for it."""

    name: str
    type_name: str
    qos: list[dict[str, Any]]
    type_hash: str
    message_count: int = 0


@dataclass
class FileRecord:
    """One storage file: relative path, time span of its messages [ns], count."""

    path: str
    starting_time_ns: int = 0
    duration_ns: int = 0
    message_count: int = 0


@dataclass
class BagInfo:
    """Everything metadata.yaml states about a bag."""

    topics: list[TopicRecord] = field(default_factory=list)
    files: list[FileRecord] = field(default_factory=list)
    custom_data: dict[str, str] | None = None
    ros_distro: str = ROS_DISTRO

    @property
    def message_count(self) -> int:
        return sum(t.message_count for t in self.topics)

    @property
    def starting_time_ns(self) -> int:
        started = [f.starting_time_ns for f in self.files if f.message_count]
        return min(started) if started else 0

    @property
    def duration_ns(self) -> int:
        ends = [f.starting_time_ns + f.duration_ns for f in self.files if f.message_count]
        return max(ends) - self.starting_time_ns if ends else 0


def build(info: BagInfo) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping, keys in the order rosbag2 writes them."""
    return {
        'version': VERSION,
        'storage_identifier': STORAGE_IDENTIFIER,
        'duration': {'nanoseconds': info.duration_ns},
        'starting_time': {'nanoseconds_since_epoch': info.starting_time_ns},
        'message_count': info.message_count,
        'topics_with_message_count': [
            {
                'topic_metadata': {
                    'name': t.name,
                    'type': t.type_name,
                    'serialization_format': SERIALIZATION_FORMAT,
                    'offered_qos_profiles': [dict(q) for q in t.qos],
                    'type_description_hash': t.type_hash,
                },
                'message_count': t.message_count,
            }
            for t in info.topics
        ],
        # MCAP chunk compression is internal to the storage; rosbag2 then leaves these empty.
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f.path for f in info.files],
        'files': [
            {
                'path': f.path,
                'starting_time': {'nanoseconds_since_epoch': f.starting_time_ns},
                'duration': {'nanoseconds': f.duration_ns},
                'message_count': f.message_count,
            }
            for f in info.files
        ],
        'custom_data': dict(info.custom_data) if info.custom_data else None,
        'ros_distro': info.ros_distro,
    }


def dumps(info: BagInfo, *, wrapped: bool = True) -> str:
    """YAML text of the metadata; ``wrapped=False`` gives the MCAP ``serialized_metadata``."""
    body = build(info)
    doc = {'rosbag2_bagfile_information': body} if wrapped else body
    return yaml.safe_dump(doc, sort_keys=False, default_flow_style=False)


def write(directory: Path, info: BagInfo) -> Path:
    """Write ``directory/metadata.yaml`` atomically (temp file, fsync, rename)."""
    path = Path(directory) / METADATA_FILE
    tmp = path.with_name(f'.{METADATA_FILE}.tmp')
    try:
        with open(tmp, 'w', encoding='utf-8') as stream:
            stream.write(dumps(info))
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, path)
    except OSError as err:
        tmp.unlink(missing_ok=True)  # a full disk leaves it empty or cut short
        raise BagWriteError(f'cannot write {path}: {err}') from err
    return path


def _require(mapping: Any, key: str, where: str) -> Any:
    if not isinstance(mapping, Mapping) or key not in mapping:
        raise BagError(f'{where}: missing key {key!r}')
    return mapping[key]


def parse(doc: Any, where: str = METADATA_FILE) -> BagInfo:
    """A :class:`BagInfo` from a loaded metadata document (BagError if it is not rosbag2's)."""
    body = _require(doc, 'rosbag2_bagfile_information', where)
    version = _require(body, 'version', where)
    if not isinstance(version, int) or version < 4 or version > VERSION:
        raise BagError(f'{where}: version {version!r} not supported (4..{VERSION})')
    storage = _require(body, 'storage_identifier', where)
    if storage != STORAGE_IDENTIFIER:
        raise BagError(f'{where}: storage_identifier {storage!r}, only {STORAGE_IDENTIFIER!r}')
    try:
        topics = []
        for entry in _require(body, 'topics_with_message_count', where) or []:
            meta = entry['topic_metadata']
            qos = meta.get('offered_qos_profiles', [])
            if isinstance(qos, str):
                qos = parse_qos_yaml(qos)
            topics.append(
                TopicRecord(
                    name=meta['name'],
                    type_name=meta['type'],
                    qos=list(qos or []),
                    type_hash=meta.get('type_description_hash', ''),
                    message_count=int(entry['message_count']),
                )
            )
        files = [
            FileRecord(
                path=f['path'],
                starting_time_ns=int(f['starting_time']['nanoseconds_since_epoch']),
                duration_ns=int(f['duration']['nanoseconds']),
                message_count=int(f['message_count']),
            )
            for f in body.get('files') or []
        ]
        if not files:
            files = [FileRecord(path=p) for p in _require(body, 'relative_file_paths', where)]
    except (KeyError, TypeError, ValueError) as err:
        raise BagError(f'{where}: malformed entry: {err!r}') from err
    return BagInfo(
        topics=topics,
        files=files,
        custom_data=body.get('custom_data') or None,
        ros_distro=body.get('ros_distro', ''),
    )


# The text and result of the last metadata.yaml parsed: ``analyse`` reads one bag's four times
# (the reader, its files, the run record, the recorded holes), and parsing a graph bag's
# (16 kB, about 13 ms) costs hundreds of times reading it again to compare.
_LAST: dict[str, BagInfo] = {}


def read(directory: Path) -> BagInfo:
    """Parse ``directory/metadata.yaml`` (the same text as the last one read: not parsed
    again; a copy of that result, which the caller may change)."""
    path = Path(directory) / METADATA_FILE
    text = read_text(path, BagError, 'bag metadata')
    known = _LAST.get(text)
    if known is not None:
        return copy.deepcopy(known)
    info = parse(parse_yaml(text, BagError, f'{path}: cannot read bag metadata'), str(path))
    _LAST.clear()
    _LAST[text] = copy.deepcopy(info)
    return info


# custom_data entry the recorder writes when a per-step topic misses steps: YAML of
# {topic: [[first missing log time ns, last missing log time ns, missing steps], ...]}.
GAPS_KEY = 'vehicle_sim.gaps'
# The MCAP metadata record with the run (scenario, vehicle) at the start of every file; its
# strings are also in custom_data (vehicle_sim.run_info writes and reads them).
RUN_RECORD = 'vehicle_sim.run'

Gap = tuple[int, int, int]


def gaps_text(gaps: Mapping[str, Sequence[Gap]]) -> str:
    """The ``custom_data[GAPS_KEY]`` value of per-topic gaps."""
    return yaml.safe_dump(
        {topic: [list(g) for g in spans] for topic, spans in gaps.items()},
        default_flow_style=True,
        width=1_000_000,
    ).strip()


def gaps_of(info: BagInfo) -> dict[str, list[Gap]]:
    """Per-topic gaps the recorder noted in ``info`` (empty: none)."""
    text = (info.custom_data or {}).get(GAPS_KEY)
    if not text:
        return {}
    doc = parse_yaml(text, BagError, f'custom_data {GAPS_KEY!r} malformed')
    try:
        return {
            str(t): [(int(a), int(b), int(n)) for a, b, n in spans] for t, spans in doc.items()
        }
    except (yaml.YAMLError, AttributeError, TypeError, ValueError) as err:
        raise BagError(f'custom_data {GAPS_KEY!r} malformed: {text!r}') from err


def describe_gap(gap: Gap) -> str:
    """``0.000000-0.499000 s (500 steps)``: the missing span in sim seconds."""
    first, last, count = gap
    return f'{first / 1e9:.6f}-{last / 1e9:.6f} s ({count} steps)'


# custom_data entry the recorder writes when commands the chassis received did not reach the bag
# (recorder/echoes.py): YAML of {topic: count}.
DROPPED_KEY = 'vehicle_sim.dropped'


def dropped_text(dropped: Mapping[str, int]) -> str:
    """The ``custom_data[DROPPED_KEY]`` value of per-topic counts."""
    return yaml.safe_dump(dict(dropped), default_flow_style=True, width=1_000_000).strip()


def dropped_of(info: BagInfo) -> dict[str, int]:
    """Per-topic counts of commands the chassis received that the bag lacks (empty: none)."""
    text = (info.custom_data or {}).get(DROPPED_KEY)
    if not text:
        return {}
    try:
        doc = yaml.safe_load(text)
        return {str(topic): int(count) for topic, count in doc.items()}
    except (yaml.YAMLError, AttributeError, TypeError, ValueError) as err:
        raise BagError(f'custom_data {DROPPED_KEY!r} malformed: {text!r}') from err


# custom_data entry ``bag recover`` writes (and the MCAP metadata record of that name at the
# start of each file it rewrites): YAML of a list of what recovery could not keep, each
# {file, what, start_ns, end_ns, messages} (None where unknown). Kept by later recoveries.
LOST_KEY = 'vehicle_sim.lost'


@dataclass(frozen=True)
class Loss:
    """What ``bag recover`` could not keep of one storage file: ``what`` says it in words, the
    log-time span [ns] and the message count where they are known."""

    file: str
    what: str
    start_ns: int | None = None
    end_ns: int | None = None
    messages: int | None = None

    def describe(self) -> str:
        """``bag_0.mcap: corrupted chunk at offset N (...): log time a .. b s, M messages``."""
        return f'{self.file}: {self.what}'


def lost_text(losses: Sequence[Loss]) -> str:
    """The ``custom_data[LOST_KEY]`` value of ``losses``."""
    return yaml.safe_dump(
        [
            {
                'file': loss.file,
                'what': loss.what,
                'start_ns': loss.start_ns,
                'end_ns': loss.end_ns,
                'messages': loss.messages,
            }
            for loss in losses
        ],
        default_flow_style=True,
        width=1_000_000,
    ).strip()


def parse_lost(text: str | None, where: str = LOST_KEY) -> list[Loss]:
    """Inverse of :func:`lost_text` (None or '': nothing lost)."""
    if not text:
        return []
    doc = parse_yaml(text, BagError, f'{where} malformed')
    try:
        return [
            Loss(
                str(entry['file']),
                str(entry['what']),
                _optional_int(entry.get('start_ns')),
                _optional_int(entry.get('end_ns')),
                _optional_int(entry.get('messages')),
            )
            for entry in doc
        ]
    except (yaml.YAMLError, KeyError, TypeError, ValueError) as err:
        raise BagError(f'{where} malformed: {text!r}') from err


def _optional_int(value: Any) -> int | None:
    return None if value is None else int(value)


def losses_of(info: BagInfo) -> list[Loss]:
    """What recovery of the bag lost, as ``info`` records it (empty: nothing, or not recovered)."""
    return parse_lost((info.custom_data or {}).get(LOST_KEY), f'custom_data {LOST_KEY!r}')
