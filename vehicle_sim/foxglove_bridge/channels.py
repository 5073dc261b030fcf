"""What the Foxglove bridge forwards and where: the graph's output topics, their schemas and log
times; the server's address.

Pure of rclpy: the topic list comes from the graph's tables, the schemas from the recorder's
(:mod:`vehicle_sim.bag.schema`, the text rosbag2 writes into MCAP schemas), the stamps from the
recorder's CDR reading (:func:`vehicle_sim.recorder.channel.stamp_ns`).
"""

from __future__ import annotations

from dataclasses import dataclass

from vehicle_sim.bag import schema
from vehicle_sim.foxglove_bridge.defaults import DEFAULT_PORT as DEFAULT_PORT
from vehicle_sim.foxglove_bridge.defaults import DEFAULT_RATE_HZ as DEFAULT_RATE_HZ
from vehicle_sim.foxglove_bridge.defaults import HOST as HOST
from vehicle_sim.graph import fields, topics
from vehicle_sim.recorder.channel import stamp_ns

MESSAGE_ENCODING = 'cdr'  # the bytes as the graph publishes them (rosbag2's name for it)


def forwarded_topics() -> list[topics.TopicSpec]:
    """The graph's output topics: every topic the recorder takes by default
    (:func:`vehicle_sim.graph.fields.graph_topics`) but the command inputs (the chassis' applied
    commands, ``/vehicle/cmd_applied``, are an output) and the lockstep exchange."""
    skipped = {*topics.COMMAND_TOPICS, *topics.LOCKSTEP_TOPICS}
    return [spec for spec in fields.graph_topics() if spec.name not in skipped]


@dataclass(frozen=True)
class ChannelSchema:
    """A Foxglove channel's schema: name (``pkg/msg/Type``), encoding (``ros2msg``), text."""

    name: str
    encoding: str
    data: bytes


def channel_schema(type_name: str) -> ChannelSchema:
    """The ``ros2msg`` schema of ``type_name``: its ``.msg`` text and every dependency's, as
    the recorder writes it into the bag (:func:`vehicle_sim.bag.schema.message_definition`)."""
    text = schema.message_definition(type_name)
    return ChannelSchema(type_name, schema.SCHEMA_ENCODING, text.encode('utf-8'))


class LogTimes:
    """The log time [ns] of each forwarded message: sim time, as in the bag.

    A stamped type's own stamp (its CDR payload starts with it); an unstamped one gets the
    latest stamp seen before it (0 before any).
    """

    def __init__(self) -> None:
        self.latest_ns = 0

    def of(self, data: bytes, *, stamped: bool) -> int:
        """The log time of the CDR message ``data`` (``stamped``: it starts with its stamp)."""
        if stamped:
            self.latest_ns = max(self.latest_ns, stamp_ns(data))
            return stamp_ns(data)
        return self.latest_ns


def is_stamped(type_name: str) -> bool:
    """Whether a message of ``type_name`` starts with its stamp (a header or a time)."""
    return schema.stamp_kind(type_name) is not None
