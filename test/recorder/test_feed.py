"""The recorder's feed: messages handed in (one by one or many at once) are written in the
order put, all queued in one go, and the recorder's wait is woken once per ``WAKE_EVERY``
messages."""

from __future__ import annotations

from typing import Any

import pytest

from vehicle_sim.graph import topics
from vehicle_sim.graph.topics import TopicSpec
from vehicle_sim.recorder.channel import Channel
from vehicle_sim.recorder.feed import WAKE_EVERY, Feed


class Guard:
    def __init__(self) -> None:
        self.triggered = 0

    def trigger(self) -> None:
        self.triggered += 1


class Node:
    def __init__(self) -> None:
        self.guard = Guard()

    def create_guard_condition(self, _callback: Any) -> Guard:
        return self.guard


def channel(name: str) -> Channel:
    return Channel(TopicSpec(name, 'std_msgs/msg/Float64'), None, None)


@pytest.fixture
def feed() -> tuple[Feed, Node, list[Channel]]:
    node = Node()
    channels = [channel(topics.CLOCK), channel(topics.ODOMETRY)]
    return Feed(node, channels), node, channels


def test_drain_writes_everything_queued_in_the_order_put_in_one_go(
    feed: tuple[Feed, Node, list[Channel]],
) -> None:
    fed, _, (clock, odom) = feed
    puts = [(topics.CLOCK, b'c0c0'), (topics.CLOCK, b'c1c1'), (topics.ODOMETRY, b'o0o0')]
    puts += [(topics.CLOCK, b'c2c2')]
    for topic, data in puts:
        fed.put(topic, data)
    calls: list[list[tuple[Channel, bytes]]] = []

    def write(queued: list[tuple[Channel, bytes]]) -> int:
        calls.append(list(queued))
        return len(queued) - 1  # what the recorder wrote of them

    assert fed.pending()
    assert fed.drain(write) == len(puts) - 1
    assert calls == [[(clock, b'c0c0'), (clock, b'c1c1'), (odom, b'o0o0'), (clock, b'c2c2')]]
    assert not fed.pending()
    assert fed.drain(write) == 0
    assert len(calls) == 1  # nothing queued: not called


def test_put_many_queues_as_put_does_and_drops_topics_not_fed(
    feed: tuple[Feed, Node, list[Channel]],
) -> None:
    fed, node, (clock, odom) = feed
    many = [(topics.CLOCK, b'abcde'), (topics.ACCELERATION, b'a'), (topics.ODOMETRY, b'wxyz')]
    assert fed.put_many(many) == 2
    got: list[tuple[Channel, bytes]] = []
    fed.drain(lambda queued: len(got.extend(queued) or queued))
    assert got == [(clock, b'abcde\x00\x00\x00'), (odom, b'wxyz')]
    assert node.guard.triggered == 0


@pytest.mark.parametrize('first', [0, WAKE_EVERY - 1])
def test_put_many_wakes_the_wait_once_when_the_queue_reaches_wake_every(
    feed: tuple[Feed, Node, list[Channel]], first: int
) -> None:
    fed, node, _ = feed
    for i in range(first):
        fed.put(topics.CLOCK, bytes([i]))
    fed.put_many([(topics.CLOCK, b'x')] * (WAKE_EVERY - first + 5))
    assert node.guard.triggered == 1
    fed.put_many([(topics.CLOCK, b'y')] * 3)  # past it: no further wake until drained
    assert node.guard.triggered == 1


def test_the_wait_is_woken_once_per_wake_every_messages(
    feed: tuple[Feed, Node, list[Channel]],
) -> None:
    fed, node, _ = feed
    for i in range(WAKE_EVERY - 1):
        fed.put(topics.CLOCK, bytes([i]))
    assert node.guard.triggered == 0
    fed.put(topics.CLOCK, b'x')
    assert node.guard.triggered == 1
    fed.put(topics.CLOCK, b'y')  # the queue grows past it: no further wake until drained
    assert node.guard.triggered == 1


def test_a_topic_not_fed_is_refused(feed: tuple[Feed, Node, list[Channel]]) -> None:
    fed, _, _ = feed
    assert fed.topics == {topics.CLOCK, topics.ODOMETRY}
    with pytest.raises(KeyError):
        fed.put(topics.ACCELERATION, b'a')


def test_a_message_is_padded_to_four_bytes_as_dds_delivers_it(
    feed: tuple[Feed, Node, list[Channel]],
) -> None:
    fed, _, _ = feed
    fed.put(topics.CLOCK, b'\x00\x01\x00\x00abcde')  # 9 bytes, as the markers' 13957
    fed.put(topics.CLOCK, b'\x00\x01\x00\x00abcd')
    got: list[bytes] = []

    def write(queued: list[tuple[Channel, bytes]]) -> int:
        got.extend(data for _, data in queued)
        return len(queued)

    fed.drain(write)
    assert got == [b'\x00\x01\x00\x00abcde\x00\x00\x00', b'\x00\x01\x00\x00abcd']
