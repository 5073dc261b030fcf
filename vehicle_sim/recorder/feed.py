"""Messages handed to a recorder in the same process, instead of read from DDS.

The chassis that hosts the recorder (:mod:`.hosted`) puts each serialized message it publishes
on a fed topic here (:meth:`Feed.put`, from its stepping thread): the topic then has no reader
of the recorder's, and publishing it costs the chassis no delivery. The recorder's thread takes
them (:meth:`Feed.drain`) and writes them the way it writes what it reads from DDS (log time
from the message, gaps, the run's start), so the bag holds the same bytes either way. The
recorder process fed through a pipe (:mod:`.pipe_recorder`) hands in what each read of the
pipe brought at once (:meth:`Feed.put_many`), and a drain writes the whole queue in one go.

A message is padded with zeros to a multiple of 4 bytes, as Fast DDS delivers a serialized
message to its readers (the markers, 13957 bytes published, reach a recorder process as 13960):
the bag holds what a recorder process would write. A put costs a deque append; the recorder's
wait is woken (a guard condition) once per ``WAKE_EVERY`` messages queued, so that it does not
wake per message.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from .channel import Channel

WAKE_EVERY = 32  # messages queued per wake-up of the recorder's wait


class Feed:
    """Fed messages of ``channels`` (topics with no subscription), in the order put."""

    def __init__(self, node: Any, channels: Sequence[Channel]) -> None:
        self._channels = {c.spec.name: c for c in channels}
        self._queue: deque[tuple[Channel, bytes]] = deque()
        self.wake = node.create_guard_condition(_ignore)
        self.topics = frozenset(self._channels)

    def put(self, topic: str, data: bytes) -> None:
        """Hand in one serialized message of fed ``topic`` (any thread)."""
        queue = self._queue
        if len(data) % 4:
            data = data + bytes(-len(data) % 4)
        queue.append((self._channels[topic], data))
        if len(queue) == WAKE_EVERY:
            self.wake.trigger()

    def put_many(self, messages: Iterable[tuple[str, bytes]]) -> int:
        """Hand in serialized messages ``(topic, data)`` in order, as :meth:`put` of each
        would, except that those of a topic not fed are dropped; the count handed in."""
        queue, channels = self._queue, self._channels
        before = len(queue)
        for topic, data in messages:
            channel = channels.get(topic)
            if channel is not None:
                queue.append((channel, data + bytes(-len(data) % 4) if len(data) % 4 else data))
        after = len(queue)
        if before < WAKE_EVERY <= after:
            self.wake.trigger()
        return after - before

    def pending(self) -> bool:
        """Messages are waiting to be written."""
        return bool(self._queue)

    def drain(self, write: Callable[[list[tuple[Channel, bytes]]], int]) -> int:
        """Write every message queued now: ``write(queued)`` gets them, ``(channel, data)`` in
        the order put, and returns how many it wrote; that count (0: nothing queued)."""
        queue = self._queue
        popleft = queue.popleft
        queued = [popleft() for _ in range(len(queue))]  # later puts wait for the next drain
        return write(queued) if queued else 0


def _ignore() -> None:
    """Callback of the guard condition; never called, the recorder's own wait set sees it."""
