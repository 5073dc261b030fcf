"""The tyres' streams to the piped recorder (recorder/tyre_stream.py), without DDS.

A tyre's :class:`StreamServer` listens at once; the recorder's :class:`StreamSource` connects
(retrying while nothing listens: it may start first) and is ``connected`` only then; what the
tyre framed reaches the feed whole and in order once flushed (the names first), and the end of
the stream ends the source without an error. A recorder gone ends the tyre's stream quietly;
a recorder that never connects fails the tyre's first flush by name. The recorder's parameters
file names the streams by wheel, and that key is no recorder parameter. The stop of the piped
recorder waits, after the end of the chassis' pipe, for the connected streams to end (their
grace at most).
"""

from __future__ import annotations

import secrets
import socket
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from vehicle_sim.errors import ParameterError
from vehicle_sim.graph import topics
from vehicle_sim.graph.process import TYRE_STREAMS_KEY
from vehicle_sim.recorder import pipe_recorder, tyre_stream
from vehicle_sim.recorder.hosted import recorder_parameters
from vehicle_sim.recorder.pipe_recorder import Stop
from vehicle_sim.recorder.tyre_stream import (
    StreamServer,
    StreamSource,
    address,
    stream_names,
    stream_topics,
)

SLIP, JOINT = stream_topics('front')


class Wake:
    def __init__(self) -> None:
        self.triggered = threading.Event()

    def trigger(self) -> None:
        self.triggered.set()


class Feed:
    """What a source uses of recorder/feed.Feed: the topics, put_many, wake."""

    def __init__(self) -> None:
        self.topics = frozenset((SLIP, JOINT))
        self.put_: list[tuple[str, bytes]] = []
        self.wake = Wake()

    def put_many(self, messages: list[tuple[str, bytes]]) -> int:
        self.put_ += messages
        return len(messages)


@pytest.fixture
def name() -> str:
    return f'vehicle_sim-test-{secrets.token_hex(6)}'


@pytest.fixture
def server(name: str) -> Iterator[StreamServer]:
    made = StreamServer(name, (SLIP, JOINT))
    yield made
    made.close()


def test_a_tyre_streams_its_slip_and_wheel_state() -> None:
    """The chassis pipes the force it receives: a tyre streams the two others, of its wheel."""
    assert stream_topics('rear') == (topics.tyre_slip('rear'), topics.wheel_joint_state('rear'))
    per_wheel = {t for w in topics.WHEELS for t in stream_topics(w)}
    assert per_wheel <= set(topics.PER_STEP_TOPICS)


def test_the_source_connects_once_the_tyre_listens_and_gets_its_frames_in_order(
    name: str,
) -> None:
    feed = Feed()
    source = StreamSource(name, feed)
    source.start()
    try:
        assert not source.connected.wait(0.1)  # nobody listens yet: it retries
        server = StreamServer(name, (SLIP, JOINT))
        assert source.connected.wait(10.0)
        sent = [(SLIP, b's0'), (JOINT, b'j0'), (SLIP, b's1'), (JOINT, b'j1')]
        for topic, data in sent:
            server.put(topic, data)
        server.flush()
        server.put(SLIP, b's2')
        server.close()  # writes the rest, ends the stream
        assert source.ended.wait(10.0)
        assert feed.put_ == [*sent, (SLIP, b's2')]
        assert source.error is None
        assert feed.wake.triggered.is_set()
    finally:
        source.close()
        source.join(5.0)


def test_a_recorder_gone_ends_the_tyres_stream_quietly(server: StreamServer, name: str) -> None:
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as recorder:
        recorder.connect(address(name))
        server.put(SLIP, b's0')
        server.flush()
        assert recorder.recv(1 << 16)  # the names and s0
    for _ in range(100):  # a closed peer is seen at a write after the first (EPIPE / ECONNRESET)
        server.put(SLIP, b'x' * 4096)
        server.flush()
        if not server.open:
            break
    assert not server.open
    server.put(SLIP, b'dropped')  # nothing more is framed
    server.flush()


def test_a_recorder_that_never_connects_fails_the_first_flush_by_name(
    server: StreamServer, name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(tyre_stream, 'ACCEPT_TIMEOUT_S', 0.05)
    server.put(SLIP, b's0')
    with pytest.raises(TimeoutError, match=f'no recorder connected to stream {name!r}'):
        server.flush()


def test_a_stream_name_taken_is_a_parameter_error(server: StreamServer, name: str) -> None:
    with pytest.raises(ParameterError, match=f'record_stream = {name!r}: cannot listen'):
        StreamServer(name, (SLIP, JOINT))


def test_the_parameters_file_names_the_streams_and_they_are_no_parameter(tmp_path: Path) -> None:
    path = tmp_path / 'recorder.yaml'
    path.write_text(f'output: /tmp/bag\n{TYRE_STREAMS_KEY}:\n  front: a\n  rear: b\n')
    assert stream_names(str(path)) == {'front': 'a', 'rear': 'b'}
    assert [p.name for p in recorder_parameters(str(path))] == ['output']
    path.write_text('output: /tmp/bag\n')
    assert stream_names(str(path)) == {}
    path.write_text(f'{TYRE_STREAMS_KEY}:\n  middle: a\n')
    with pytest.raises(ParameterError, match="tyre_streams = {'middle': 'a'}, must map"):
        stream_names(str(path))


class Ended:
    """What Stop reads of a source: ``ended`` and ``connected``."""

    def __init__(self, *, ended: bool, connected: bool = True) -> None:
        self.ended, self.connected = threading.Event(), threading.Event()
        if ended:
            self.ended.set()
        if connected:
            self.connected.set()


@pytest.mark.parametrize(
    ('streams', 'grace_s', 'stops'),
    [
        ([Ended(ended=True), Ended(ended=True)], 60.0, True),  # every stream ended
        ([Ended(ended=False, connected=False)], 60.0, True),  # never connected: not waited for
        ([Ended(ended=True), Ended(ended=False)], 60.0, False),  # one still open: waits
        ([Ended(ended=False)], -1.0, True),  # ... at most its grace
    ],
)
def test_the_end_of_the_pipe_waits_for_the_connected_streams(
    streams: list[Ended], grace_s: float, stops: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(pipe_recorder, 'STREAM_GRACE_S', grace_s)
    stop = Stop(Ended(ended=True), streams)
    stop()  # the first call notes when the pipe ended
    assert stop() is stops
    assert Stop(Ended(ended=False), streams)() is False  # the pipe open: no stop
