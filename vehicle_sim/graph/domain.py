"""The ROS domain: which ``ROS_DOMAIN_ID`` values the RMW accepts, the ports a domain uses, and
how a process names its domain and discovery range in what it prints.

rcl reads ``ROS_DOMAIN_ID`` with ``strtoul(value, NULL, 0)``: an empty value is the default
domain 0, ``010`` is octal (domain 8), ``0x10`` hex, ``12abc`` domain 12 and ``-1`` domain 0
(rcl's "default" value). Fast DDS then maps domain d to UDP ports (RTPS 2.x well-known ports)
and fails once one is above 65535, which is above domain 232, with "Calculated port number is
too high" on stdout and exit code 1 of the node process. So a domain id is accepted here only
as a plain decimal integer 0..:data:`DOMAIN_ID_MAX`, or empty or unset (the default).
"""

from __future__ import annotations

import os
import re
from collections import Counter
from collections.abc import Mapping, Sequence

from ..errors import ParameterError, shown

DOMAIN_ENV = 'ROS_DOMAIN_ID'
RANGE_ENV = 'ROS_AUTOMATIC_DISCOVERY_RANGE'

# Fast DDS's well-known ports: participant p of domain d uses PB + DG d + offset (+ PG p for
# the unicast ones): offsets d0 = 0 (discovery multicast), d1 = 10 (discovery unicast), d2 = 1
# (user multicast), d3 = 11 (user unicast). Each must be a UDP port (<= 65535).
PORT_BASE, DOMAIN_GAIN, PARTICIPANT_GAIN = 7400, 250, 2
UNICAST_OFFSET, USER_UNICAST_OFFSET = 10, 11
MAX_PORT = 65535
DEFAULT_DOMAIN_ID = 0  # rcl's, for an unset or empty ROS_DOMAIN_ID
DEFAULT_RANGE = 'SUBNET'  # rmw's, for an unset or empty ROS_AUTOMATIC_DISCOVERY_RANGE

# The largest domain whose participant 0 has every port: 232 (Fast DDS: "Probably the domainId
# is over 232").
DOMAIN_ID_MAX = (MAX_PORT - PORT_BASE - USER_UNICAST_OFFSET) // DOMAIN_GAIN
# The split of the domains: the test suite's default range (``VEHICLE_SIM_TEST_DOMAINS`` names
# another), and the range a launcher picks a free domain from when ``ROS_DOMAIN_ID`` is unset,
# so that a user's run and a test session on one machine never reach for the same domain.
TEST_DOMAINS = range(1, 102)
LAUNCHER_DOMAINS = range(TEST_DOMAINS.stop, DOMAIN_ID_MAX + 1)

_DECIMAL = re.compile(r'0|[1-9][0-9]{0,2}')  # no leading zero, at most 3 digits
_OCTAL = re.compile(r'0[0-7]{1,3}')  # what strtoul(value, NULL, 0) reads as octal


def participant_port(domain: int, participant: int) -> int:
    """UDP port of participant ``participant``'s unicast discovery locator in ``domain``."""
    return PORT_BASE + DOMAIN_GAIN * domain + UNICAST_OFFSET + PARTICIPANT_GAIN * participant


def domain_id(env: Mapping[str, str] | None = None) -> int | None:
    """The ``ROS_DOMAIN_ID`` of ``env`` (default: this process'): None when unset or empty.

    Raises:
        ParameterError: It is no decimal integer 0..DOMAIN_ID_MAX (one line, with the value)."""
    value = (os.environ if env is None else env).get(DOMAIN_ENV, '')
    if value == '':
        return None
    if _DECIMAL.fullmatch(value) and int(value) <= DOMAIN_ID_MAX:
        return int(value)
    octal = f'; rcl would read {value} as octal {int(value, 8)}' if _OCTAL.fullmatch(value) else ''
    raise ParameterError(
        f'{DOMAIN_ENV} = {shown(value)}: must be an integer 0..{DOMAIN_ID_MAX} in decimal, or '
        f'unset (Fast DDS gives domain d the UDP ports {PORT_BASE} + {DOMAIN_GAIN} d + '
        f'0..{USER_UNICAST_OFFSET}, at most {MAX_PORT}){octal}'
    )


def domain_of(env: Mapping[str, str] | None = None) -> int:
    """The domain a process of ``env`` (default: this one) joins: its checked
    ``ROS_DOMAIN_ID``, or rcl's default 0 when unset or empty (ParameterError if invalid)."""
    found = domain_id(env)
    return DEFAULT_DOMAIN_ID if found is None else found


def discovery_text(env: Mapping[str, str]) -> str:
    """``ROS_DOMAIN_ID=D ROS_AUTOMATIC_DISCOVERY_RANGE=R`` of ``env``: what ``run``, ``live``
    and the launch file print at the start, so that another shell can join the graph."""
    return f'{DOMAIN_ENV}={domain_of(env)} {RANGE_ENV}={env.get(RANGE_ENV) or DEFAULT_RANGE}'


# The node name rmw gives an endpoint whose node is not discovered yet (rmw_dds_common).
UNKNOWN_NODE = '_NODE_NAME_UNKNOWN_'

# [s] how long after its creation a participant has discovered every participant already in
# the domain, and their endpoints: Fast DDS' participants announce themselves every 3 s (its
# default announcement period), and one that the first exchange missed is found at the next.
# Measured here (benchmarks/bench_discovery.py, docs/BENCHMARKS.md): a new node had matched
# and named both writers of a topic within 3.90 s of its creation in 120 tries at load 10,
# above 3 s in 8. This bound is one announcement period plus twice the worst lag past it.
DISCOVERY_SETTLE_S = 5.0


def publishers_text(topic: str, nodes: Sequence[str]) -> str:
    """``TOPIC is published by /a, 2 nodes named /chassis``: the publishers' node names, each
    once (two graphs' chassis have the same name); one whose name DDS has not told yet is
    counted as such."""
    counts = Counter(n for n in nodes if not n.endswith(UNKNOWN_NODE))
    by = [n if c == 1 else f'{c} nodes named {n}' for n, c in sorted(counts.items())]
    unknown = sum(n.endswith(UNKNOWN_NODE) for n in nodes)
    if unknown:
        by.append(f'{unknown} node{"s" * (unknown > 1)} whose name is not discovered yet')
    return f'{topic} is published by {", ".join(by)}'


def domain_conflict(what: str) -> str:
    """Error text for a domain that already holds a running graph."""
    domain = domain_of()
    return (
        f'ROS_DOMAIN_ID={domain} already holds a running graph ({what}); refusing to start. '
        'Stop it, or start every node of this run with another ROS_DOMAIN_ID (one no other '
        'graph uses; `vehicle-sim run` and `live` pick a free one themselves)'
    )
