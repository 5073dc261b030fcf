"""Message definitions for MCAP schemas, as rosbag2's MCAP storage writes them.

The schema data of a type (encoding ``ros2msg``) is the raw text of its ``.msg`` file followed by
every dependency, depth first, each once, each preceded by a line of 80 ``=`` and a line
``MSG: pkg/Type`` (rosbag2 keeps the raw text, comments included). Dependencies of a text are
visited in sorted order, as rosbag2 does (``std::set``). The type hash (``RIHS01_...``) comes from
the ``share/<pkg>/msg/<Type>.json`` file generated next to the ``.msg`` file.
"""

from __future__ import annotations

import functools
import json
import re
from pathlib import Path
from typing import Literal

from vehicle_sim.errors import BagError

SEPARATOR = '=' * 80
SCHEMA_ENCODING = 'ros2msg'

_TYPE_NAME = re.compile(r'^([a-zA-Z0-9_]+)/(?:msg/)?([a-zA-Z0-9_]+)$')
# Same pattern as rosbag2's message definition source: the first token of each line.
_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_PRIMITIVES = frozenset(
    {
        'bool',
        'byte',
        'char',
        'float32',
        'float64',
        'int8',
        'uint8',
        'int16',
        'uint16',
        'int32',
        'uint32',
        'int64',
        'uint64',
        'string',
        'wstring',
    }
)

StampKind = Literal['header', 'clock']


def _split(type_name: str) -> tuple[str, str]:
    match = _TYPE_NAME.match(type_name)
    if match is None:
        raise BagError(f'message type {type_name!r} is not of the form pkg/msg/Type or pkg/Type')
    return match[1], match[2]


def _msg_dir(type_name: str) -> tuple[Path, str]:
    package, name = _split(type_name)
    try:  # a ROS package: only writing a bag (or reading one without schemas) needs it
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    except ModuleNotFoundError as err:
        raise BagError(
            f'message type {type_name!r}: its definition needs ament_index_python (a ROS 2 '
            'install), which is not installed here'
        ) from err
    try:
        share = Path(get_package_share_directory(package))
    except (PackageNotFoundError, ValueError) as err:
        raise BagError(
            f'message type {type_name!r}: package {package!r} not found on AMENT_PREFIX_PATH'
        ) from err
    return share / 'msg', name


@functools.cache
def msg_text(type_name: str) -> str:
    """Raw text of the ``.msg`` file of ``type_name`` ('pkg/msg/Type' or 'pkg/Type')."""
    directory, name = _msg_dir(type_name)
    path = directory / f'{name}.msg'
    try:
        return path.read_text(encoding='utf-8')
    except OSError as err:
        raise BagError(f'message type {type_name!r}: cannot read {path}: {err}') from err


def dependencies(text: str, package: str) -> list[str]:
    """Non-primitive field types of a ``.msg`` text as 'pkg/Type', sorted, each once."""
    found: set[str] = set()
    for match in _FIELD_TYPE.finditer(text):
        field_type = match[1]
        if field_type in _PRIMITIVES:
            continue
        found.add(field_type if '/' in field_type else f'{package}/{field_type}')
    return sorted(found)


@functools.cache
def message_definition(type_name: str) -> str:
    """Full ``ros2msg`` schema text of ``type_name`` with its dependencies appended."""
    seen: set[str] = set()

    def append(name: str) -> str:
        package, _ = _split(name)
        text = msg_text(name)
        result = text
        for dep in dependencies(text, package):
            if dep not in seen:
                seen.add(dep)
                result += f'\n{SEPARATOR}\nMSG: {dep}\n' + append(dep)
        return result

    return append(type_name)


@functools.cache
def type_hash(type_name: str) -> str:
    """RIHS01 type description hash of ``type_name`` from its generated ``.json`` file."""
    directory, name = _msg_dir(type_name)
    path = directory / f'{name}.json'
    try:
        data = json.loads(path.read_text(encoding='utf-8'))
        value = data['type_hashes'][0]['hash_string']
    except (OSError, ValueError, KeyError, IndexError, TypeError) as err:
        raise BagError(
            f'message type {type_name!r}: no type hash in {path} '
            f'(expected type_hashes[0].hash_string): {err}'
        ) from err
    if not isinstance(value, str) or not value.startswith('RIHS01_'):
        raise BagError(f'message type {type_name!r}: {path} has hash {value!r}, not RIHS01_...')
    return value


def _first_field(text: str) -> tuple[str, str] | None:
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if line:
            parts = line.split()
            return (parts[0], parts[1]) if len(parts) >= 2 else None
    return None


@functools.cache
def stamp_kind(type_name: str) -> StampKind | None:
    """How a message of ``type_name`` carries its own time, read from its first field.

    ``'header'``: starts with ``std_msgs/Header`` (whose first field is the stamp);
    ``'clock'``: starts with a ``builtin_interfaces/Time``; ``None``: unstamped. In both stamped
    cases the CDR payload begins with the stamp (int32 sec, uint32 nanosec).
    """
    first = _first_field(msg_text(type_name))
    if first is None:
        return None
    field_type = first[0]
    if field_type in ('std_msgs/Header', 'std_msgs/msg/Header'):
        return 'header'
    if field_type in ('builtin_interfaces/Time', 'builtin_interfaces/msg/Time'):
        return 'clock'
    if field_type == 'Header' and _split(type_name)[0] == 'std_msgs':
        return 'header'
    return None
