"""The run description over DDS, for a graph split over hosts (``--nodes``): the chassis' side
announces it, the other side fetches it before it starts its nodes (:mod:`.hosts` compares).

``python -m vehicle_sim.launcher.run_topic --ros-args -r __node:=run_description -p
description:=FILE`` publishes FILE's text (YAML) on :data:`RUN_TOPIC`, reliable and transient
local (a side started later still gets it), until SIGINT or SIGTERM.
``python -m vehicle_sim.launcher.run_topic --fetch RUN_ID --wait S`` prints the description
of run RUN_ID and exits 0, or after S seconds prints one ``error:`` line naming the runs it
saw and exits 1. Both run with the graph's environment (domain, discovery, transports).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import rclpy
import yaml
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from ..graph.domain import domain_of
from ..graph.topics import RUN_DESCRIPTION
from ..nodes.lockstep import prepare_process, try_shutdown
from ..nodes.ros_params import declare
from ..nodes.signals import ignore_shutdown_signals, signalled

RUN_TOPIC = RUN_DESCRIPTION  # its row in the interface reference: graph/fields.py
ANNOUNCER = 'run_description'  # the announcing node's name
POLL_S = 0.1  # how often the announcer looks for a stop signal [s]


def _qos(depth: int) -> QoSProfile:
    """Reliable, transient local, the last ``depth`` samples."""
    return QoSProfile(
        depth=depth,
        history=HistoryPolicy.KEEP_LAST,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


def announce(args: list[str]) -> int:
    """Publish the description file named by the ``description`` parameter until stopped."""
    if not prepare_process():
        return 2
    rclpy.init(args=args)
    try:
        node = rclpy.create_node(ANNOUNCER)
        values = declare(node, {'description': ('', 'the run description file (YAML)')})
        text = Path(str(values['description'])).read_text()
        node.create_publisher(String, RUN_TOPIC, _qos(1)).publish(String(data=text))
        while rclpy.ok() and not signalled():
            time.sleep(POLL_S)  # DDS serves late readers from its own threads
        node.destroy_node()
    finally:
        try_shutdown()
        ignore_shutdown_signals()
    return 0


def fetch(run_id: str, wait_s: float) -> int:
    """Print the description of run ``run_id`` (0), or an error line after ``wait_s`` (1)."""
    if not prepare_process():
        return 2
    rclpy.init(args=[])
    seen: set[str] = set()
    try:
        node = rclpy.create_node(f'run_fetch_{os.getpid()}')
        found: list[str] = []

        def take(msg: String) -> None:
            described = yaml.safe_load(msg.data)
            other = str(described.get('run_id')) if isinstance(described, dict) else '?'
            if other == run_id:
                found.append(msg.data)
            seen.add(other)

        node.create_subscription(String, RUN_TOPIC, take, _qos(16))
        deadline = time.monotonic() + wait_s
        while not found and rclpy.ok() and not signalled() and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=POLL_S)
        node.destroy_node()
    finally:
        try_shutdown()
        ignore_shutdown_signals()
    if found:
        print(found[0], end='', flush=True)
        return 0
    others = f'; it saw the run(s) {", ".join(sorted(seen))}' if seen else ''
    print(
        f'error: no chassis of run {run_id!r} announced itself in ROS_DOMAIN_ID={domain_of()} '
        f'within {wait_s:g} s{others}: start the chassis side with --run-id {run_id}, the same '
        'ROS_DOMAIN_ID and a discovery that reaches this host (--network or ROS_STATIC_PEERS)',
        file=sys.stderr,
        flush=True,
    )
    return 1


def main(argv: list[str] | None = None) -> int:
    """The process entry point: announce (``--ros-args ...``) or ``--fetch``."""
    argv = sys.argv[1:] if argv is None else argv
    if '--fetch' not in argv:
        return announce(argv)
    parser = argparse.ArgumentParser(prog='run_topic')
    parser.add_argument('--fetch', required=True, metavar='RUN_ID')
    parser.add_argument('--wait', type=float, default=60.0, metavar='S')
    args = parser.parse_args(argv)
    return fetch(args.fetch, args.wait)


if __name__ == '__main__':
    sys.exit(main())
