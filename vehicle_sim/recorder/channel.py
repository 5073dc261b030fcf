"""One recorded topic of the recorder: its subscription and what was written of it."""

from __future__ import annotations

import importlib
import struct
from typing import Any

from vehicle_sim.graph import topics as graph

_STAMP = struct.Struct('<iI')
_STAMP_BE = struct.Struct('>iI')


def message_class(type_name: str) -> type:
    """The Python message class of 'pkg/msg/Type'."""
    package, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


def stamp_ns(data: bytes, offset: int = 4) -> int:
    """Sim time [ns] of a CDR message that starts with builtin_interfaces/Time (at ``offset``
    bytes: 4, after the encapsulation header)."""
    sec, nanosec = (_STAMP if data[1] else _STAMP_BE).unpack_from(data, offset)
    return sec * 1_000_000_000 + nanosec


def unstamped_log_ns(topic: str, data: bytes, clock_ns: int) -> int:
    """Log time [ns] of a message of an unstamped type (no lockstep array).

    Args:
        topic: Its topic.
        data: Its CDR bytes.
        clock_ns: The latest /clock written [ns].

    Returns:
        On the markers topic the stamp of the array's first marker, the step the markers draw
        (after the array's length: offset 8); else ``clock_ns``."""
    if topic == graph.MARKERS and len(data) >= 16 and any(data[4:8]):
        return stamp_ns(data, 8)
    return clock_ns


class Channel:
    """A recorded topic: its raw subscription (None: handed in, :mod:`.feed`), how its
    messages are stamped (``kind``: a :func:`~vehicle_sim.bag.schema.stamp_kind`, None:
    unstamped), the latest log time [ns] written and the jumps in it."""

    __slots__ = (
        'spec',
        'subscription',
        'msg_type',
        'kind',
        'latest_ns',
        'has_publisher',
        'seen',
        'per_step',
        'jumps',
        'echo',
    )

    def __init__(self, spec: graph.TopicSpec, subscription: Any, kind: str | None) -> None:
        self.spec = spec
        self.subscription = subscription
        self.msg_type = None if subscription is None else subscription.msg_type
        self.kind = kind
        self.latest_ns: int | None = None
        self.has_publisher = False
        self.seen = False
        self.per_step = spec.name in graph.PER_STEP_TOPICS
        # (previous, next) log times [ns] whose difference was not the smallest step seen
        self.jumps: list[tuple[int, int]] = []
        self.echo = False  # recorded from the chassis' echo of it (recorder/echoes.py)
