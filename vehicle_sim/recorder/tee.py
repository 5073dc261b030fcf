"""Publishers that also hand each message they publish to a sink: how the chassis feeds a
hosted recorder (:mod:`.hosted`) or its pipe (:mod:`.piped`), and a tyre its stream
(:mod:`.tyre_stream`). No ROS import: a tyre that loads it loads no recorder."""

from __future__ import annotations

from typing import Any, Protocol


class Tee:
    """A publisher that also hands each message it publishes to ``put(topic, data)``."""

    def __init__(self, publisher: Any, put: Any) -> None:
        self._publisher, self._put = publisher, put
        self._topic = publisher.topic_name

    def publish(self, data: bytes) -> None:
        """Publish the serialized ``data``, then hand it on."""
        self._publisher.publish(data)
        self._put(self._topic, data)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._publisher, name)


class Sink(Protocol):
    """What teed publishers hand their messages to (a :class:`~vehicle_sim.recorder.feed.Feed`,
    a :class:`~vehicle_sim.recorder.pipe.FrameWriter`)."""

    topics: frozenset[str]

    def put(self, topic: str, data: bytes) -> None:
        """Take one serialized message of ``topic`` (one of ``topics``)."""


def tee(holders: list[Any], feed: Sink) -> list[str]:
    """Make the publishers (attributes of ``holders``) of the fed topics hand their messages to
    ``feed`` too; the topics teed."""
    teed = []
    for holder in holders:
        for name, value in list(vars(holder).items()):
            topic = getattr(value, 'topic_name', None)
            if topic in feed.topics:
                setattr(holder, name, Tee(value, feed.put))
                teed.append(topic)
    return teed
