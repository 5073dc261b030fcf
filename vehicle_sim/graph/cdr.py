"""ROS-free CDR of ROS 2 messages, from their ``ros2msg`` definitions (no rclpy, no ROS package).

A message type's definition is the schema text a rosbag2 MCAP bag carries for it (the ``.msg``
text, then each dependency after a line of ``=`` and ``MSG: pkg/Type``;
:mod:`vehicle_sim.bag.schema` writes the same text). :func:`parse` reads it into field lists;
:func:`walk` reads one serialized message (XCDR1, little endian, after its 4-byte encapsulation
header) into every primitive field's value and offset and the alignment padding between them.
That walk is the one derivation of where a field lies in a message's bytes: the
:class:`TopicDecoder` reads the fields of a whole topic at once as a NumPy structured view of
its payloads of that layout, and walks each message of another layout (another frame_id, say)
on its own.

Paths name fields as :class:`vehicle_sim.graph.codec.FixedCodec` does: dotted, ``data[3]`` for
an item of an array or sequence (``header.stamp.sec``, ``layout.dim[0].label``).
"""

from __future__ import annotations

import re
import struct
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

# ros2msg primitive -> struct format (little endian); CDR aligns each to its own size (XCDR1).
PRIMITIVES = {
    'bool': '<?', 'byte': '<B', 'char': '<B', 'uint8': '<B', 'int8': '<b', 'uint16': '<H',
    'int16': '<h', 'uint32': '<I', 'int32': '<i', 'float32': '<f', 'uint64': '<Q', 'int64': '<q',
    'float64': '<d',
}  # fmt: skip
_STRUCTS = {name: struct.Struct(fmt) for name, fmt in PRIMITIVES.items()}
_COUNT = struct.Struct('<I')
_HEADER = 4  # encapsulation header: 0x00 0x01 = CDR little endian, then two option bytes
_SEPARATOR = re.compile(r'^={10,}\s*$', re.MULTILINE)
_TYPE = re.compile(r'^([A-Za-z][A-Za-z0-9_/]*)(?:<=\d+)?(?:\[(<=)?(\d*)\])?$')


class CdrError(ValueError):
    """A definition that cannot be parsed or bytes that do not hold a message of it."""


class FieldDef(NamedTuple):
    """One field of a message definition: its name, base type and array shape."""

    name: str
    base: str  # a primitive, 'string', or a message type 'pkg/Type'
    length: int | None = None  # of a fixed array; None: not one (not `count`: tuple.count)
    sequence: bool = False  # a sequence (bounded or not): a uint32 length, then the items


Definitions = Mapping[str, tuple[FieldDef, ...]]


def short_name(type_name: str) -> str:
    """'pkg/msg/Type' or 'pkg/Type' as 'pkg/Type' (how definitions name their dependencies)."""
    parts = type_name.split('/')
    return f'{parts[0]}/{parts[-1]}' if len(parts) > 1 else type_name


def _resolve(base: str, package: str) -> str:
    if base in PRIMITIVES or base in ('string', 'wstring'):
        return base
    if '/' in base:
        return short_name(base)
    return 'std_msgs/Header' if base == 'Header' else f'{package}/{base}'


def _field(line: str, package: str) -> FieldDef | None:
    """The field a definition line declares; None for a blank line, a comment or a constant."""
    line = line.split('#', 1)[0].strip() if '=' not in line else line.strip()
    if not line or line.startswith('#'):
        return None
    parts = line.split(None, 2)
    if len(parts) < 2:
        raise CdrError(f'definition line {line!r}: expected "TYPE NAME"')
    if '=' in parts[1] or (len(parts) > 2 and parts[2].startswith('=')):
        return None  # a constant: not serialized
    match = _TYPE.match(parts[0])
    if match is None:
        raise CdrError(f'definition line {line!r}: unknown type syntax {parts[0]!r}')
    base = _resolve(match[1], package)
    if base == 'wstring':
        raise CdrError(f'definition line {line!r}: wstring is not supported')
    if '[' not in parts[0]:
        return FieldDef(parts[1], base)
    if match[2] or not match[3]:
        return FieldDef(parts[1], base, sequence=True)
    return FieldDef(parts[1], base, length=int(match[3]))


def parse(text: str, type_name: str) -> dict[str, tuple[FieldDef, ...]]:
    """The field lists of ``type_name`` and of every type its schema ``text`` defines.

    Args:
        text: The ``ros2msg`` schema text (the type's ``.msg``, then its dependencies).
        type_name: The type the text's first section defines ('pkg/msg/Type').

    Returns:
        'pkg/Type' -> its fields, in order.

    Raises:
        CdrError: A line or a section header that is not understood.
    """
    found: dict[str, tuple[FieldDef, ...]] = {}
    for i, section in enumerate(_SEPARATOR.split(text)):
        name = short_name(type_name)
        lines = section.strip('\n').splitlines()
        if i:
            if not lines or not lines[0].startswith('MSG:'):
                raise CdrError(f'schema of {type_name}: section {i} lacks its "MSG: pkg/Type"')
            name = short_name(lines.pop(0).removeprefix('MSG:').strip())
        package = name.split('/')[0]
        fields = (_field(line, package) for line in lines)
        found[name] = tuple(f for f in fields if f is not None)
    return found


@dataclass
class Walk:
    """One message read by :func:`walk`."""

    values: dict[str, Any] = field(default_factory=dict)  # path -> value (primitive or str)
    offsets: dict[str, tuple[int, str]] = field(default_factory=dict)  # primitive: (at, type)
    padding: list[int] = field(default_factory=list)  # alignment bytes (and the tail's)
    end: int = 0  # where the message's content ends


class _Reader:
    """The walk's cursor over one payload."""

    def __init__(self, defs: Definitions, data: bytes, out: Walk) -> None:
        self.defs = defs
        self.data = data
        self.out = out
        self.pos = _HEADER

    def align(self, size: int) -> None:
        gap = -(self.pos - _HEADER) % size
        self.out.padding.extend(range(self.pos, self.pos + gap))
        self.pos += gap

    def primitive(self, base: str, path: str) -> None:
        st = _STRUCTS[base]
        self.align(st.size)
        if self.pos + st.size > len(self.data):
            raise CdrError(f'{path}: the message ends at byte {len(self.data)}')
        self.out.values[path] = st.unpack_from(self.data, self.pos)[0]
        self.out.offsets[path] = (self.pos, base)
        self.pos += st.size

    def count(self, path: str) -> int:
        self.align(4)
        if self.pos + 4 > len(self.data):
            raise CdrError(f'{path}: the message ends at byte {len(self.data)}')
        value: int = _COUNT.unpack_from(self.data, self.pos)[0]
        self.pos += 4
        return value

    def string(self, path: str) -> None:
        size = self.count(path)
        end = self.pos + size
        if size < 1 or end > len(self.data) or self.data[end - 1] != 0:
            raise CdrError(f'{path}: string of {size} bytes does not fit the message')
        self.out.values[path] = self.data[self.pos : end - 1].decode('utf-8', 'replace')
        self.pos = end

    def one(self, base: str, path: str) -> None:
        if base in _STRUCTS:
            self.primitive(base, path)
        elif base == 'string':
            self.string(path)
        else:
            self.message(base, path + '.')

    def message(self, type_name: str, prefix: str) -> None:
        fields = self.defs.get(type_name)
        if fields is None:
            raise CdrError(f'{prefix or "message"}: type {type_name} is not defined')
        for f in fields:
            path = prefix + f.name
            if f.length is None and not f.sequence:
                self.one(f.base, path)
                continue
            n = self.count(path) if f.sequence else f.length or 0
            if f.sequence and n > len(self.data):
                raise CdrError(f'{path}: sequence of {n} items does not fit the message')
            for i in range(n):
                self.one(f.base, f'{path}[{i}]')


def walk(defs: Definitions, type_name: str, data: bytes) -> Walk:
    """Every field of one serialized message of ``type_name``.

    Args:
        defs: The definitions (:func:`parse`).
        type_name: The message's type ('pkg/msg/Type' or 'pkg/Type').
        data: The serialized message, encapsulation header included.

    Returns:
        The values, offsets and padding; offsets count from the first byte of ``data``.

    Raises:
        CdrError: ``data`` is not a little-endian CDR message of that type.
    """
    if len(data) < _HEADER or data[0] != 0 or data[1] != 1:
        raise CdrError(f'{bytes(data[:4])!r}: not a little-endian CDR encapsulation header')
    out = Walk()
    reader = _Reader(defs, data, out)
    reader.message(short_name(type_name), '')
    out.end = reader.pos
    if not 0 <= len(data) - out.end <= 7:
        raise CdrError(f'{len(data) - out.end} bytes after the end of the {type_name} message')
    out.padding.extend(range(out.end, len(data)))
    return out


class TopicDecoder:
    """The values of some primitive fields of a whole topic's messages, at once.

    The layout (field offsets, padding, the bytes that fix them) is walked from the first
    message; the messages of its length whose strings and sequence lengths are its bytes for
    byte are read as one NumPy structured array, the rest walked one by one.
    """

    def __init__(self, defs: Definitions, type_name: str, paths: Sequence[str]) -> None:
        self.defs = defs
        self.type_name = type_name
        self.paths = tuple(paths)

    def _fallback(self, data: bytes) -> list[float]:
        values = walk(self.defs, self.type_name, data).values
        missing = [p for p in self.paths if p not in values]
        if missing:
            raise CdrError(f'no field {missing[0]} in this message')
        return [float(values[p]) for p in self.paths]

    def decode(self, payloads: Sequence[bytes]) -> NDArray[np.float64]:
        """Float64 table (message, path) of ``payloads`` (CdrError: one is not decodable)."""
        if not payloads:
            return np.empty((0, len(self.paths)))
        size = len(payloads[0])
        lengths = np.fromiter(map(len, payloads), dtype=np.int64, count=len(payloads))
        rows = np.flatnonzero(lengths == size)
        same = payloads if rows.size == len(payloads) else [payloads[i] for i in rows.tolist()]
        raw = np.frombuffer(b''.join(same), dtype=np.uint8).reshape(rows.size, size)
        return self._decode(raw, rows, len(payloads), payloads.__getitem__)

    def decode_rows(self, raw: NDArray[np.uint8]) -> NDArray[np.float64]:
        """As :meth:`decode`, of payloads of one size given as the rows of ``raw``."""
        n = raw.shape[0]
        if not n:
            return np.empty((0, len(self.paths)))
        return self._decode(raw, np.arange(n), n, lambda i: raw[i].tobytes())

    def _decode(
        self,
        raw: NDArray[np.uint8],
        rows: NDArray[np.intp],
        n: int,
        payload: Callable[[int], bytes],
    ) -> NDArray[np.float64]:
        """The table of ``n`` messages, those at ``rows`` of the first one's size given as the
        rows of ``raw``; ``payload(i)`` is message ``i`` (walked if it does not fit)."""
        table = np.empty((n, len(self.paths)))
        first = walk(self.defs, self.type_name, raw[0].tobytes())
        missing = [p for p in self.paths if p not in first.offsets]
        if missing:
            raise CdrError(f'message 0: no primitive field {missing[0]}')
        size = raw.shape[1]
        # what fixes the layout: string and sequence lengths, string bytes (not numbers, padding)
        constant = np.ones(size, dtype=np.bool_)
        constant[first.padding] = False
        for at, base in first.offsets.values():
            constant[at : at + _STRUCTS[base].size] = False
        fits = np.all(raw[:, constant] == raw[0, constant], axis=1)
        dtype = np.dtype(
            {
                'names': [f'f{j}' for j in range(len(self.paths))],
                'formats': [PRIMITIVES[first.offsets[p][1]] for p in self.paths],
                'offsets': [first.offsets[p][0] for p in self.paths],
                'itemsize': size,
            }
        )
        records = np.ascontiguousarray(raw).reshape(-1).view(dtype)
        for j in range(len(self.paths)):
            table[rows, j] = records[f'f{j}']
        walked = np.ones(n, dtype=np.bool_)
        walked[rows[fits]] = False
        for i in np.flatnonzero(walked).tolist():
            try:
                table[i] = self._fallback(payload(i))
            except CdrError as err:
                raise CdrError(f'message {i}: {err}') from err
        return table
