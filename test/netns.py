"""Two network namespaces made here and joined by a veth pair, with addresses from the
documentation range 192.0.2.0/24 and nothing else routed: two "hosts" for the graph across
hosts (test/launcher/test_hosts_netns.py, benchmarks/bench_netem.py).

Needs CAP_NET_ADMIN (root, as in CI); :class:`Unavailable` says why a pair cannot be made. The
namespaces are named ``vsim-hosts-<n>-<a|b>-<pid>`` and deleted on the way out, also on a
failure (deleting a namespace deletes its end of the veth, and so the pair); no other
namespace is touched. Inside them Fast DDS is limited to UDPv4 (:meth:`Pair.env`).
:func:`names`, :func:`namespaces` and :func:`configure` are the pieces, also for a pair joined
otherwise (test/tapdelay.py: TAP devices and a delay line).
"""

from __future__ import annotations

import contextlib
import itertools
import os
import signal
import subprocess
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

ADDRESSES = ('192.0.2.1', '192.0.2.2')  # RFC 5737 TEST-NET-1
PREFIX_LENGTH = 24
MULTICAST = '224.0.0.0/4'  # IPv4 multicast, routed out of the veth only (RFC 5771)
_PAIRS = itertools.count()


class Unavailable(RuntimeError):
    """The namespaces cannot be made here (not root, no ``ip``, no netns support)."""


def _ip(*args: str) -> subprocess.CompletedProcess[str]:
    """``ip ARGS`` (never raises on a failure: the caller reads the result)."""
    return subprocess.run(['ip', *args], capture_output=True, text=True, check=False, timeout=30)


@dataclass(frozen=True)
class Pair:
    """Two namespaces (``names``), each with its end of the veth (``links``) and its address."""

    names: tuple[str, str]
    links: tuple[str, str]
    addresses: tuple[str, str] = ADDRESSES

    def inside(self, side: int, argv: list[str]) -> list[str]:
        """``argv`` run in namespace ``side`` (0 or 1)."""
        return ['ip', 'netns', 'exec', self.names[side], *argv]

    def env(self, base: Mapping[str, str], domain: int) -> dict[str, str]:
        """A namespace process's environment: ``domain``, Fast DDS on UDPv4 only (no shared
        memory: the namespaces talk over the veth), discovery range SUBNET (the veth's
        subnet: nothing else is routed)."""
        env = dict(base)
        env['ROS_DOMAIN_ID'] = str(domain)
        env['FASTDDS_BUILTIN_TRANSPORTS'] = 'UDPv4'
        env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SUBNET'
        env.pop('ROS_STATIC_PEERS', None)
        return env

    def tc(self, side: int, *args: str) -> subprocess.CompletedProcess[str]:
        """``tc ARGS`` in namespace ``side`` (on its veth end: ``dev`` is added)."""
        return subprocess.run(
            self.inside(side, ['tc', *args[:2], 'dev', self.links[side], *args[2:]]),
            capture_output=True, text=True, check=False, timeout=30,
        )  # fmt: skip


def _must(done: subprocess.CompletedProcess[str], what: str) -> None:
    if done.returncode != 0:
        raise Unavailable(f'{what}: {done.stderr.strip() or f"exit {done.returncode}"}')


def names() -> tuple[tuple[str, str], tuple[str, str]]:
    """Fresh names for two namespaces and their two links (``vh<n><a|b><pid>``, at most 15
    characters: a Linux interface name)."""
    n, pid = next(_PAIRS), os.getpid()
    return (
        (f'vsim-hosts-{n}-a-{pid}', f'vsim-hosts-{n}-b-{pid}'),
        (f'vh{n}a{pid}'[:15], f'vh{n}b{pid}'[:15]),
    )


@contextlib.contextmanager
def namespaces(pair_names: tuple[str, str]) -> Iterator[None]:
    """Make the namespaces ``pair_names`` (Unavailable if they cannot be made); delete the
    ones made on the way out, also on a failure."""
    made: list[str] = []
    try:
        for name in pair_names:
            _must(_ip('netns', 'add', name), f'ip netns add {name}')
            made.append(name)
        yield
    finally:
        for name in made:
            _ip('netns', 'del', name)


def configure(name: str, link: str, address: str) -> None:
    """Give ``link`` (already in namespace ``name``) ``address``/24, bring it and the
    namespace's loopback up and route IPv4 multicast out of it (its only route)."""
    _must(_ip('-n', name, 'addr', 'add', f'{address}/{PREFIX_LENGTH}', 'dev', link), name)
    _must(_ip('-n', name, 'link', 'set', 'lo', 'up'), name)
    _must(_ip('-n', name, 'link', 'set', link, 'up'), name)
    # multicast (DDS discovery with --network) leaves by the link: the only route
    _must(_ip('-n', name, 'route', 'add', MULTICAST, 'dev', link), name)


@contextlib.contextmanager
def namespace_pair() -> Iterator[Pair]:
    """Make two namespaces joined by a veth pair (Unavailable if they cannot be made); delete
    them on the way out."""
    pair_names, links = names()
    with namespaces(pair_names):
        _must(
            _ip('link', 'add', links[0], 'netns', pair_names[0], 'type', 'veth',
                'peer', 'name', links[1], 'netns', pair_names[1]),
            'ip link add (veth pair)',
        )  # fmt: skip
        for name, link, address in zip(pair_names, links, ADDRESSES, strict=True):
            configure(name, link, address)
        yield Pair(pair_names, links)


def stop_session(proc: subprocess.Popen[bytes]) -> None:
    """Stop ``proc`` (a session leader: ``start_new_session``) if it still runs: SIGINT to its
    session, then SIGKILL after 30 s."""
    if proc.poll() is not None:
        return
    os.killpg(proc.pid, signal.SIGINT)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
