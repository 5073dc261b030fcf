"""A userspace delay line between two network namespaces, for kernels without ``sch_netem``
(issue 22's network-delay benchmark, benchmarks/bench_netem.py, and its test,
test/launcher/test_tapdelay.py).

The two namespaces (test/netns.py's names, addresses 192.0.2.1 and .2/24, the 224.0.0.0/4
multicast route, nothing else routed) are joined not by a veth pair but by two TAP devices, one
moved into each, and a relay in the root namespace that reads each Ethernet frame from one TAP
fd and writes it to the other D ms later (a FIFO of due times per direction: with one D for
every frame, arrival order is due order; ``select`` with the earliest due time as its timeout;
``time.monotonic_ns``). The relay is a child process by default (``thread=True``: a thread of
the caller's). Closing the relay's TAP fds deletes the devices (they are not persistent), so
the relay's exit, also on a failure or Ctrl-C, takes the devices with it; the namespaces are
deleted after it. ``python test/tapdelay.py relay|echo|probe ...`` runs the relay and the UDP
round-trip probe that measures the line (:func:`round_trips`).
"""

from __future__ import annotations

import contextlib
import ctypes
import fcntl
import os
import select
import socket
import statistics
import struct
import subprocess
import sys
import threading
import time
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO

sys.path.insert(0, str(Path(__file__).resolve().parent))  # netns, when run as a script

from netns import (
    ADDRESSES,
    Pair,
    Unavailable,
    _ip,
    _must,
    configure,
    names,
    namespaces,
)

TUNSETIFF = 0x400454CA  # _IOW('T', 202, int): <linux/if_tun.h>
IFF_TAP, IFF_NO_PI = 0x0002, 0x1000  # Ethernet frames, no packet-information header
PR_SET_TIMERSLACK = 29  # <linux/prctl.h>: the relay's timers fire within 1 ns, not 50 us
FRAME_BYTES = 65_536  # more than any frame at the TAP's MTU (1500)
PORT = 47_000  # the probe's UDP port (on the namespaces' own addresses only)
SCRIPT = Path(__file__).resolve()


def open_tap(name: str) -> int:
    """A new (non-persistent) TAP device ``name`` in this namespace; its fd, non-blocking."""
    try:
        fd = os.open('/dev/net/tun', os.O_RDWR)
    except OSError as err:
        raise Unavailable(f'/dev/net/tun: {err}') from err
    try:
        fcntl.ioctl(fd, TUNSETIFF, struct.pack('16sH', name.encode(), IFF_TAP | IFF_NO_PI))
    except OSError as err:
        os.close(fd)
        raise Unavailable(f'TUNSETIFF {name}: {err}') from err
    os.set_blocking(fd, False)
    return fd


@dataclass
class Counters:
    """What the relay did: frames and bytes passed, frames dropped (a write refused), how late
    frames left after their due time (sum and maximum [ns]), whether it runs at real-time
    priority (1) or not (0); its reply adds its own CPU time [ns]."""

    frames: int = 0
    bytes: int = 0
    drops: int = 0
    late_ns: int = 0
    late_max_ns: int = 0
    realtime: int = 0

    def line(self) -> str:
        """``stats k=v ...``: the reply to ``stats``, CPU included (this thread's)."""
        cpu = time.thread_time_ns()
        fields = ' '.join(f'{k}={v}' for k, v in vars(self).items())
        return f'stats {fields} cpu_ns={cpu}\n'


def _flush(queue: deque[tuple[int, bytes]], out: int, now: int, counts: Counters) -> None:
    """Write the frames of ``queue`` due by ``now`` [ns] to ``out``."""
    while queue and queue[0][0] <= now:
        due, frame = queue.popleft()
        try:
            os.write(out, frame)
        except OSError:  # the device is down or full: lost, as on a wire
            counts.drops += 1
            continue
        late = now - due
        counts.frames += 1
        counts.bytes += len(frame)
        counts.late_ns += late
        counts.late_max_ns = max(counts.late_max_ns, late)


def _read_all(fd: int, queue: deque[tuple[int, bytes]], delay_ns: int) -> None:
    """Queue every frame waiting on ``fd``, due ``delay_ns`` after it was read."""
    while True:
        try:
            frame = os.read(fd, FRAME_BYTES)
        except (BlockingIOError, InterruptedError):
            return
        queue.append((time.monotonic_ns() + delay_ns, frame))


def _command(line: str, counts: Counters) -> tuple[str, int | None]:
    """The reply to control ``line`` and the new delay [ns] it sets (None: unchanged)."""
    word, _, arg = line.partition(' ')
    if word == 'delay':
        return f'delay {float(arg):g}\n', round(float(arg) * 1e6)
    if word == 'stats':
        return counts.line(), None
    return f'unknown {line!r}\n', None


def _wire_like(*, realtime: bool) -> bool:
    """Timers of this thread within 1 ns; with ``realtime``, SCHED_FIFO priority 1, so that a
    due frame leaves when due, not when a loaded machine's scheduler gets round to it (the
    relay takes a few % of a core; the kernel's RT throttling bounds it). True if real time."""
    with contextlib.suppress(OSError, AttributeError):  # best effort: Linux, glibc
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_TIMERSLACK, 1, 0, 0, 0)
    if not realtime:
        return False
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))  # 0: this thread
    except (OSError, AttributeError):  # not root, or no SCHED_FIFO here: an ordinary thread
        return False
    return True


def relay(
    taps: tuple[int, int], control: int, reply: int, delay_ns: int, *, realtime: bool = True
) -> None:
    """Pass frames between the TAP fds ``taps``, each ``delay_ns`` late, until ``control``
    reaches EOF or reads ``quit``; lines ``delay MS`` and ``stats`` on it are answered on
    ``reply``. ``realtime``: at SCHED_FIFO priority where allowed (:func:`_wire_like`)."""
    realtime = _wire_like(realtime=realtime)
    queues: tuple[deque[tuple[int, bytes]], deque[tuple[int, bytes]]] = (deque(), deque())
    counts, pending = Counters(realtime=int(realtime)), b''
    while True:
        now = time.monotonic_ns()
        for side in (0, 1):
            _flush(queues[side], taps[1 - side], now, counts)
        heads = [queue[0][0] for queue in queues if queue]
        timeout = max(0, min(heads) - now) / 1e9 if heads else None
        ready, _, _ = select.select([*taps, control], [], [], timeout)
        for side in (0, 1):
            if taps[side] in ready:
                _read_all(taps[side], queues[side], delay_ns)
        if control in ready:
            data = os.read(control, 4096)
            pending += data
            *lines, pending = pending.split(b'\n')
            for raw in lines:
                if raw == b'quit':
                    return
                text, new = _command(raw.decode(), counts)
                delay_ns = delay_ns if new is None else new
                os.write(reply, text.encode())
            if not data:
                return


class DelayLine:
    """The relay between two TAP fds, as a child process or a thread; owns the fds (they are
    closed, and so the devices deleted, when it ends)."""

    def __init__(
        self, taps: tuple[int, int], delay_ms: float, *, thread: bool, realtime: bool = True
    ) -> None:
        self._thread: threading.Thread | None = None
        self._proc: subprocess.Popen[str] | None = None
        delay = str(delay_ms)
        if thread:
            control, self._control = os.pipe()
            replies, reply = os.pipe()
            self._replies: IO[str] = os.fdopen(replies, 'r')
            self._writer: IO[str] = os.fdopen(self._control, 'w')
            self._thread = threading.Thread(
                target=self._serve, args=(taps, control, reply, round(delay_ms * 1e6), realtime),
                name='tapdelay', daemon=True,
            )  # fmt: skip
            self._thread.start()
            return
        try:
            self._proc = subprocess.Popen(
                [sys.executable, str(SCRIPT), 'relay', str(taps[0]), str(taps[1]), delay,
                 'fifo' if realtime else 'normal'],
                pass_fds=taps, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                start_new_session=True,  # Ctrl-C reaches the caller, which ends it in order
            )  # fmt: skip
        finally:
            for fd in taps:  # the child's now: its exit deletes the devices
                os.close(fd)
        assert self._proc.stdin is not None and self._proc.stdout is not None
        self._writer, self._replies = self._proc.stdin, self._proc.stdout

    @staticmethod
    def _serve(
        taps: tuple[int, int], control: int, reply: int, delay_ns: int, realtime: bool
    ) -> None:
        try:
            relay(taps, control, reply, delay_ns, realtime=realtime)
        finally:
            for fd in (*taps, control, reply):
                os.close(fd)

    @property
    def pid(self) -> int | None:
        """The relay process's id (None for a thread)."""
        return None if self._proc is None else self._proc.pid

    def _ask(self, line: str) -> str:
        self._writer.write(line + '\n')
        self._writer.flush()
        answer = self._replies.readline()
        if not answer:
            raise RuntimeError(f'the delay line ended (asked {line!r})')
        return answer.strip()

    def set_delay(self, delay_ms: float) -> None:
        """Delay every frame from now on by ``delay_ms`` [ms] one way."""
        self._ask(f'delay {delay_ms}')

    def stats(self) -> dict[str, int]:
        """The relay's counters so far (:class:`Counters`' fields and ``cpu_ns``)."""
        fields = self._ask('stats').split()[1:]
        return {key: int(value) for key, value in (field.split('=') for field in fields)}

    def close(self) -> None:
        """End the relay (EOF on its control), which deletes the devices; safe twice."""
        with contextlib.suppress(OSError, ValueError):
            self._writer.close()
        if self._thread is not None:
            self._thread.join(timeout=30)
        if self._proc is not None:
            try:
                self._proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        with contextlib.suppress(OSError, ValueError):
            self._replies.close()


@dataclass(frozen=True)
class TapPair:
    """Two namespaces joined through the delay line: ``pair`` (test/netns.py's, ``links``
    the TAP devices) and ``line``."""

    pair: Pair
    line: DelayLine


@contextlib.contextmanager
def tap_pair(
    delay_ms: float = 0.0, *, thread: bool = False, realtime: bool = True
) -> Iterator[TapPair]:
    """Two namespaces joined by TAP devices and the relay, ``delay_ms`` [ms] one way
    (Unavailable if they cannot be made; ``realtime``: :func:`relay`'s); the relay, devices
    and namespaces are gone on the way out."""
    pair_names, links = names()
    with namespaces(pair_names):
        taps: list[int] = []
        try:
            for link in links:
                taps.append(open_tap(link))
            fds = (taps[0], taps[1])
            for name, link in zip(pair_names, links, strict=True):
                _must(_ip('link', 'set', link, 'netns', name), f'ip link set {link} netns')
        except BaseException:
            for fd in taps:
                os.close(fd)
            raise
        line = DelayLine(fds, delay_ms, thread=thread, realtime=realtime)
        try:
            for name, link, address in zip(pair_names, links, ADDRESSES, strict=True):
                configure(name, link, address)
            yield TapPair(Pair(pair_names, links), line)
        finally:
            line.close()


def echo(address: str, port: int) -> None:
    """Answer every UDP datagram to ``address``:``port`` with itself, until killed."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind((address, port))
        print('ready', flush=True)
        while True:
            data, peer = sock.recvfrom(2048)
            sock.sendto(data, peer)


def probe(address: str, port: int, count: int) -> list[int]:
    """``count`` UDP round trips to an :func:`echo` at ``address``:``port``, each [ns]; a
    probe unanswered within 1 s is sent again under a new number (the first waits on ARP)."""
    rtts: list[int] = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.settimeout(1.0)
        seq = 0
        while len(rtts) < count:
            seq += 1
            sent = time.monotonic_ns()
            sock.sendto(struct.pack('!Q', seq) + bytes(56), (address, port))
            with contextlib.suppress(TimeoutError):
                while True:
                    data = sock.recv(2048)
                    if struct.unpack('!Q', data[:8])[0] == seq:
                        rtts.append(time.monotonic_ns() - sent)
                        break
    return rtts


def round_trips(pair: Pair, count: int, *, server: int = 0, client: int = 1) -> list[int]:
    """``count`` UDP round trips [ns] from namespace ``client`` to an echo in ``server`` at
    its address (the same side: over its loopback), after 3 unmeasured ones (ARP)."""
    address = '127.0.0.1' if server == client else pair.addresses[server]
    argv = [sys.executable, str(SCRIPT)]
    with subprocess.Popen(
        pair.inside(server, [*argv, 'echo', address, str(PORT)]), stdout=subprocess.PIPE,
        text=True,
    ) as echoer:  # fmt: skip
        try:
            assert echoer.stdout is not None
            if echoer.stdout.readline().strip() != 'ready':
                raise RuntimeError(f'echo in {pair.names[server]} did not start')
            done = subprocess.run(
                pair.inside(client, [*argv, 'probe', address, str(PORT), str(count + 3)]),
                capture_output=True, text=True, check=True, timeout=120,
            )  # fmt: skip
        finally:
            echoer.kill()
    return [int(word) for word in done.stdout.split()][3:]


def median_us(rtts: list[int]) -> float:
    """The median of ``rtts`` [ns], in us."""
    return statistics.median(rtts) / 1e3


def main(argv: list[str]) -> int:
    """``relay FD0 FD1 DELAY_MS [fifo|normal]`` (control on stdin, replies on stdout),
    ``echo ADDRESS PORT``, ``probe ADDRESS PORT COUNT`` (prints the round trips [ns])."""
    verb, *args = argv
    try:
        if verb == 'relay':
            fds, delay_ns = (int(args[0]), int(args[1])), round(float(args[2]) * 1e6)
            relay(fds, 0, 1, delay_ns, realtime=args[3:] != ['normal'])
        elif verb == 'echo':
            echo(args[0], int(args[1]))
        elif verb == 'probe':
            print(' '.join(map(str, probe(args[0], int(args[1]), int(args[2])))))
        else:
            print(f'error: verb {verb!r}: one of relay, echo, probe', file=sys.stderr)
            return 2
    except KeyboardInterrupt:
        return 130
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
