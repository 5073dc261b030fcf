"""The recorder process's side of the pipe (recorder/pipe_recorder.py), without ROS.

The reader thread hands every framed message of a recorded topic to the feed in the order
written (others dropped), sets ``ended`` at the end of the pipe and wakes the recorder; a pipe
ending inside a frame is its error, the whole frames before it are handed in. The topic names
are read first; a pipe that ends before them is an error. The stop condition: the end of the
pipe at once, a signal only after its grace.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator

import pytest

from vehicle_sim.errors import BagError
from vehicle_sim.recorder import pipe_recorder
from vehicle_sim.recorder.pipe import HEADER, FrameReader, FrameWriter
from vehicle_sim.recorder.pipe_recorder import PipeSource, Stop, read_names

NAMES = ('/clock', '/vehicle/odometry', '/vehicle/markers')


class Wake:
    def __init__(self) -> None:
        self.triggered = 0

    def trigger(self) -> None:
        self.triggered += 1


class Feed:
    """What PipeSource uses of recorder/feed.Feed: the topics it records, put_many (the
    others dropped), wake."""

    def __init__(self, recorded: tuple[str, ...]) -> None:
        self.topics = frozenset(recorded)
        self.put_: list[tuple[str, bytes]] = []
        self.wake = Wake()

    def put_many(self, messages: list[tuple[str, bytes]]) -> int:
        before = len(self.put_)
        self.put_ += [(topic, data) for topic, data in messages if topic in self.topics]
        return len(self.put_) - before


@pytest.fixture
def pipe() -> Iterator[tuple[int, int]]:
    read, write = os.pipe()
    yield read, write
    for fd in (read, write):
        try:
            os.close(fd)
        except OSError:
            continue  # closed by the test


MESSAGES = [('/clock', b'c0'), ('/vehicle/odometry', b'o0'), ('/vehicle/markers', b'm0'),
            ('/clock', b'c1'), ('/vehicle/odometry', b'o1')]  # fmt: skip


def write_and_read(pipe: tuple[int, int], feed: Feed, tail: bytes = b'') -> PipeSource:
    read, write = pipe
    writer = FrameWriter(write, NAMES)
    writer.flush()
    reader = FrameReader()
    names, first = read_names(read, reader)
    assert names.split('\n') == list(NAMES)
    source = PipeSource(read, reader, feed)
    source.start(first)
    for topic, data in MESSAGES:
        writer.put(topic, data)
    writer.flush()
    if tail:
        os.write(write, tail)
    writer.close()
    assert source.ended.wait(30.0)
    return source


def test_the_recorded_topics_reach_the_feed_in_order_and_the_end_wakes_it(
    pipe: tuple[int, int],
) -> None:
    feed = Feed(('/clock', '/vehicle/odometry'))  # the markers not recorded (a topic filter)
    source = write_and_read(pipe, feed)
    assert feed.put_ == [m for m in MESSAGES if m[0] != '/vehicle/markers']
    assert source.error is None and source.messages == len(MESSAGES)
    assert feed.wake.triggered >= 1


def test_a_pipe_ending_inside_a_frame_keeps_the_whole_ones_and_says_so(
    pipe: tuple[int, int],
) -> None:
    feed = Feed(NAMES)
    source = write_and_read(pipe, feed, tail=HEADER.pack(0, 10) + b'abc')
    assert feed.put_ == MESSAGES
    assert isinstance(source.error, BagError)
    assert 'ended inside a frame (9 bytes of it)' in str(source.error)


def test_a_pipe_ending_before_the_names_is_an_error(pipe: tuple[int, int]) -> None:
    read, write = pipe
    os.write(write, HEADER.pack(0xFFFF, 100) + b'/clo')
    os.close(write)
    with pytest.raises(BagError, match='ended before its topic names'):
        read_names(read, FrameReader())


def test_the_recording_stops_at_the_end_of_the_pipe(pipe: tuple[int, int]) -> None:
    source = write_and_read(pipe, Feed(NAMES))
    assert Stop(source)() is True


def test_a_signal_stops_it_only_after_the_grace(
    pipe: tuple[int, int], monkeypatch: pytest.MonkeyPatch
) -> None:
    read, _ = pipe
    source = PipeSource(read, FrameReader(), Feed(NAMES))  # not started: the pipe goes on
    now = [100.0]
    monkeypatch.setattr(pipe_recorder.time, 'monotonic', lambda: now[0])
    signals: list[int] = []
    monkeypatch.setattr(pipe_recorder, 'signalled', lambda: bool(signals))
    stop = Stop(source)
    assert stop() is False
    signals.append(2)
    assert stop() is False
    now[0] += pipe_recorder.SIGNAL_GRACE_S
    assert stop() is False
    now[0] += 0.001
    assert stop() is True


class GoneWake(Wake):
    """The wake-up of a destroyed node: rclpy raises on it."""

    def trigger(self) -> None:
        raise RuntimeError('guard condition destroyed')


def test_a_closed_source_hands_in_nothing_and_reads_to_the_end_quietly(
    pipe: tuple[int, int],
) -> None:
    """The recorder node is being destroyed (a failed bag): the thread must not hand in to
    its feed, nor fail waking it, but still read the pipe to its end."""
    read, write = pipe
    writer = FrameWriter(write, NAMES)
    writer.flush()
    reader = FrameReader()
    read_names(read, reader)
    feed = Feed(NAMES)
    feed.wake = GoneWake()
    source = PipeSource(read, reader, feed)
    source.close()
    source.start()
    for topic, data in MESSAGES * 20:  # more than the feed's WAKE_EVERY
        writer.put(topic, data)
    writer.close()
    assert source.ended.wait(30.0)
    source.join(30.0)
    assert feed.put_ == [] and source.error is None
    assert source.messages == len(MESSAGES) * 20


NICED = """
import os, threading
from vehicle_sim.recorder import pipe_recorder
done = threading.Event()
before = threading.Thread(target=done.wait)  # as numpy's threads, started by the imports
before.start()
pipe_recorder.lower_priority()
after = threading.Thread(target=done.wait)  # as DDS's threads, started by rclpy
after.start()
nices = []
for tid in os.listdir('/proc/self/task'):
    stat = open(f'/proc/self/task/{tid}/stat').read()
    nices.append(int(stat[stat.rindex(')') + 2 :].split()[16]))
done.set()
print(len(nices), sorted(set(nices)))
"""


def test_the_recorder_runs_niced_every_thread_before_and_after() -> None:
    """lower_priority, in a process of its own, sets every thread's nice to RECORDER_NICE (those
    running before by their ids; the ones started afterwards inherit it from the caller)."""
    out = subprocess.run(
        [sys.executable, '-c', NICED], capture_output=True, text=True, check=True, timeout=60
    ).stdout.split(maxsplit=1)
    assert pipe_recorder.RECORDER_NICE > 0
    assert int(out[0]) >= 3  # the caller, one before, one after (and the imports' own)
    assert out[1] == f'[{pipe_recorder.RECORDER_NICE}]\n'
