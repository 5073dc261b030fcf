"""The userspace delay line (test/tapdelay.py) that stands in for ``tc netem`` in
benchmarks/bench_netem.py: the relay passes each frame in order, none earlier than its delay
(on socket pairs, anywhere); between two namespaces joined by it (root, as in CI; skipped with
the reason elsewhere) a UDP round trip takes at least twice the delay while one over a
namespace's loopback does not, and the relay, its devices and the namespaces are gone
afterwards, also after a failure."""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import threading
import time
from collections.abc import Iterator

import pytest
from netns import Unavailable
from tapdelay import TapPair, relay, round_trips, tap_pair

DELAY_MS = 2.0
DELAY_NS = round(DELAY_MS * 1e6)
PROBES = 5


def _ends() -> tuple[socket.socket, socket.socket]:
    """A socket pair standing in for a TAP device: one frame per message; the relay's end
    non-blocking, as a TAP fd is."""
    relay_end, host_end = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    relay_end.settimeout(0.0)  # non-blocking
    host_end.settimeout(10.0)
    return relay_end, host_end


def test_the_relay_passes_each_frame_in_order_and_no_earlier_than_its_delay() -> None:
    (relay_a, host_a), (relay_b, host_b) = _ends(), _ends()
    control, control_w = os.pipe()
    reply_r, reply = os.pipe()
    taps = (relay_a.fileno(), relay_b.fileno())
    worker = threading.Thread(target=relay, args=(taps, control, reply, DELAY_NS), daemon=True)
    worker.start()
    frames = [f'frame {i}'.encode() * (i + 1) for i in range(4)]
    sent = []
    for frame in frames:
        sent.append(time.monotonic_ns())
        host_a.send(frame)
    host_b.send(b'back')
    got = [(host_b.recv(4096), time.monotonic_ns()) for _ in frames]
    assert [frame for frame, _ in got] == frames
    assert all(at - start >= DELAY_NS for (_, at), start in zip(got, sent, strict=True))
    assert host_a.recv(4096) == b'back'
    os.write(control_w, b'stats\n')
    stats = dict(field.split('=') for field in os.read(reply_r, 4096).decode().split()[1:])
    assert int(stats['frames']) == len(frames) + 1 and int(stats['drops']) == 0
    os.close(control_w)  # EOF: the relay ends
    worker.join(timeout=10)
    assert not worker.is_alive()
    for end in (relay_a, host_a, relay_b, host_b):
        end.close()
    for fd in (control, reply_r, reply):
        os.close(fd)


@pytest.fixture(params=[False, True], ids=['process', 'thread'])
def taps(request: pytest.FixtureRequest) -> Iterator[TapPair]:
    """Two namespaces joined through the delay line at DELAY_MS, its relay a process or a
    thread (skipped where namespaces or TAP devices can't be made: the reason is the skip's)."""
    stack = contextlib.ExitStack()
    try:
        made = stack.enter_context(tap_pair(DELAY_MS, thread=request.param))
    except Unavailable as err:
        pytest.skip(f'namespaces joined by TAP devices cannot be made here: {err}')
    with stack:
        yield made


def _namespaces() -> str:
    return subprocess.run(['ip', 'netns', 'list'], capture_output=True, text=True).stdout


@pytest.mark.graph
def test_a_round_trip_through_the_line_takes_at_least_twice_its_delay(taps: TapPair) -> None:
    through = round_trips(taps.pair, PROBES)
    loopback = round_trips(taps.pair, PROBES, server=1, client=1)
    assert len(through) == PROBES
    assert min(through) >= 2 * DELAY_NS  # the datagram and its echo: the line, twice
    assert min(loopback) < 2 * DELAY_NS  # the bound is the line's, not the probe's


@pytest.mark.graph
def test_the_relay_devices_and_namespaces_are_gone_after_a_failure() -> None:
    try:
        with contextlib.suppress(LookupError), tap_pair(DELAY_MS) as made:
            names, pid = made.pair.names, made.line.pid
            assert all(name in _namespaces() for name in names)
            raise LookupError('a failure inside')
    except Unavailable as err:
        pytest.skip(f'namespaces joined by TAP devices cannot be made here: {err}')
    assert not any(name in _namespaces() for name in names)
    assert pid is not None and not os.path.exists(f'/proc/{pid}')
    links = subprocess.run(['ip', '-o', 'link'], capture_output=True, text=True).stdout
    assert not any(link in links for link in made.pair.links)
