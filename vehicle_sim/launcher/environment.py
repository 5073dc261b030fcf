"""The children's environment: loopback discovery, a free ROS domain, the Fast DDS profile."""

from __future__ import annotations

import contextlib
import fcntl
import os
import socket
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

from ..graph.dds import use_profile
from ..graph.domain import DOMAIN_ENV, LAUNCHER_DOMAINS, domain_id, participant_port
from .processes import LaunchError


def ros_environment(
    *, network: bool = False, base: Mapping[str, str] | None = None
) -> dict[str, str]:
    """Environment for the children: loopback discovery, a private domain (when
    ``ROS_DOMAIN_ID`` is unset or empty) and the graph's Fast DDS profile
    (vehicle_sim.graph.dds), each unless set.

    Raises:
        ParameterError: ``ROS_DOMAIN_ID`` is set to a domain the RMW refuses
            (:func:`vehicle_sim.graph.domain.domain_id`): before anything starts."""
    env = dict(os.environ if base is None else base)
    if domain_id(env) is None:
        env[DOMAIN_ENV] = str(free_domain())
    if network:
        env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SUBNET'
    else:
        env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    use_profile(env)
    prefix = sys.prefix
    paths = env.get('AMENT_PREFIX_PATH', '')
    if prefix not in paths.split(os.pathsep):
        env['AMENT_PREFIX_PATH'] = os.pathsep.join(p for p in (prefix, paths) if p)
    return env


@contextlib.contextmanager
def run_environment(*, network: bool = False) -> Iterator[dict[str, str]]:
    """:func:`ros_environment` for one run: the domain it reserved (``ROS_DOMAIN_ID`` unset in
    this process) is given back when the context ends, however the run ended; one the user set
    is none of its business.

    Raises:
        ParameterError: ``ROS_DOMAIN_ID`` is set to a domain the RMW refuses."""
    reserves = domain_id(os.environ) is None
    env = ros_environment(network=network)
    try:
        yield env
    finally:
        if reserves:
            release_domain(int(env[DOMAIN_ENV]))


PARTICIPANTS_CHECKED = 20  # a participant that left frees its id; later ones keep theirs
DOMAINS = LAUNCHER_DOMAINS
RESERVATIONS = Path(tempfile.gettempdir()) / 'vehicle_sim-domains'
_held: dict[int, int] = {}  # domain -> the descriptor whose lock reserves it, in this process


def domain_in_use(domain: int) -> bool:
    """Whether a DDS participant of ``domain`` runs on this host (one of the first
    ``PARTICIPANTS_CHECKED`` participant ids holds its discovery port)."""
    for participant in range(PARTICIPANTS_CHECKED):
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            try:
                sock.bind(('0.0.0.0', participant_port(domain, participant)))
            except OSError:
                return True
    return False


def _reserve(domain: int) -> bool:
    """Take ``domain``'s lock file (:data:`RESERVATIONS`), held until :func:`release_domain` or
    this process ends (the kernel drops the lock of a process that died: nothing goes stale);
    False when another launcher holds it."""
    if domain in _held:
        return False
    RESERVATIONS.mkdir(mode=0o1777, exist_ok=True)
    fd = os.open(RESERVATIONS / f'{domain}.lock', os.O_RDONLY | os.O_CREAT | os.O_CLOEXEC, 0o444)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return False
    _held[domain] = fd
    return True


def release_domain(domain: int) -> None:
    """Give back a domain :func:`free_domain` reserved (no-op for one it did not)."""
    fd = _held.pop(domain, None)
    if fd is not None:
        os.close(fd)


def free_domain(domains: Sequence[int] = DOMAINS) -> int:
    """A domain id in which no ROS participant is present on this host, reserved for this
    process: launchers started together never pick the same one, however close their starts
    (each holds a lock file the others see before they look at the DDS ports, which fill only
    once the nodes run).

    The search starts at a place of its own per process, so that launchers started together
    seldom contend for one lock; LaunchError when every domain is in use.
    """
    start = (os.getpid() * 7919 + time.monotonic_ns()) % len(domains)
    for i in range(len(domains)):
        domain = domains[(start + i) % len(domains)]
        if _reserve(domain):
            if not domain_in_use(domain):
                return domain
            release_domain(domain)
    raise LaunchError(
        f'every ROS domain {domains[0]}..{domains[-1]} has a DDS participant on this host, or '
        'another launcher reserved it; set ROS_DOMAIN_ID yourself'
    )
