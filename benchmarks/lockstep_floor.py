"""The floor of one lockstep step: a hub and N echo processes, no physics, no outputs.

``python benchmarks/lockstep_floor.py [--echoes N] [--steps S]`` prints the median time of one
step in which the hub publishes one message that every echo receives and each echo answers on
its own topic; the hub waits for all answers before the next step. With one echo this is the
ping-pong round trip; with two it is the chassis + two tyres exchange of the graph, stripped of
everything else. Same RawInbox, QoS and pre-serialized bytes as the nodes; loopback discovery
and a private domain.
"""

from __future__ import annotations

import argparse
import signal
import statistics
import subprocess
import sys
import time

from bench_common import private_loopback

from vehicle_sim.graph.dds import use_profile

use_profile()  # as every node does

import rclpy  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from vehicle_sim.graph.qos import GRAPH_QOS  # noqa: E402
from vehicle_sim.nodes.lockstep import RawInbox, try_shutdown  # noqa: E402

# rclpy's TimeSource subscribes /clock with this (rclpy/time_source.py).
CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)


def echo(index: int, extra: int, *, clock: bool) -> None:
    rclpy.init()
    node = Node(f'echo_{index}')
    pub = node.create_publisher(Float64, f'/bench/answer_{index}', GRAPH_QOS)
    extras = [
        node.create_publisher(Float64, f'/bench/echo_{index}_extra_{j}', GRAPH_QOS)
        for j in range(extra)
    ]
    if clock:
        # Like rclpy's TimeSource (same QoS) in a node that never spins an executor: delivered,
        # not taken.
        node.create_subscription(Float64, '/bench/clock', lambda _m: None, CLOCK_QOS)

    def answer(data: bytes) -> None:
        pub.publish(data)
        for extra_pub in extras:
            extra_pub.publish(data)

    inbox = RawInbox(node)
    inbox.subscribe(Float64, '/bench/step', GRAPH_QOS, answer)
    try:
        while True:
            inbox.poll(None)
    except BaseException:
        pass
    finally:
        inbox.close()
        try_shutdown()


def step_times(
    echoes: int, steps: int, extra_hub: int, extra_echo: int, *, clock: bool
) -> list[float]:
    """Wall seconds of each of ``steps`` lockstep steps (after 200 warm-up steps)."""
    # Loopback and a private domain of the hub's own; the echo processes inherit both.
    private_loopback()
    flags = ['--extra-echo', str(extra_echo)] + (['--clock'] if clock else [])
    children = [
        subprocess.Popen([sys.executable, __file__, '--echo', str(i), *flags])
        for i in range(echoes)
    ]
    rclpy.init()
    node = Node('hub')
    pub = node.create_publisher(Float64, '/bench/step', GRAPH_QOS)
    after = [node.create_publisher(Float64, '/bench/clock', GRAPH_QOS)] if clock else []
    after += [
        node.create_publisher(Float64, f'/bench/hub_extra_{j}', GRAPH_QOS)
        for j in range(extra_hub)
    ]
    got: set[int] = set()
    inbox = RawInbox(node)
    for i in range(echoes):
        inbox.subscribe(Float64, f'/bench/answer_{i}', GRAPH_QOS, lambda _d, i=i: got.add(i))
    data = serialize_message(Float64(data=1.0))
    try:
        while len(got) < echoes:  # discovery: until every echo answered once
            pub.publish(data)
            inbox.poll(0.05)
        times = []
        for _ in range(steps + 200):
            got.clear()
            t0 = time.perf_counter()
            pub.publish(data)
            for extra_pub in after:
                extra_pub.publish(data)
            while len(got) < echoes:
                inbox.poll(1.0)
            times.append(time.perf_counter() - t0)
        return times[200:]
    finally:
        inbox.close()
        try_shutdown()
        for child in children:
            child.send_signal(signal.SIGINT)
        for child in children:
            try:
                child.wait(10)
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--echoes', type=int, default=2, help='answering processes (default 2)')
    parser.add_argument('--steps', type=int, default=3000)
    parser.add_argument(
        '--extra-hub', type=int, default=0,
        help='extra messages the hub publishes per step, after the step message, unsubscribed',
    )  # fmt: skip
    parser.add_argument(
        '--extra-echo', type=int, default=0,
        help='extra messages each echo publishes per step, after its answer, unsubscribed',
    )  # fmt: skip
    parser.add_argument(
        '--clock', action='store_true',
        help='the hub also publishes a clock every step that every echo subscribes to',
    )  # fmt: skip
    parser.add_argument('--echo', type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.echo is not None:
        echo(args.echo, args.extra_echo, clock=args.clock)
        return
    t = step_times(args.echoes, args.steps, args.extra_hub, args.extra_echo, clock=args.clock)
    extras = f', +{args.extra_hub} hub / +{args.extra_echo} echo messages' + (
        ', +clock' if args.clock else ''
    )
    print(
        f'lockstep floor, hub + {args.echoes} echo process(es){extras}, {args.steps} steps: '
        f'mean {1e6 * statistics.mean(t):.0f} us, median {1e6 * statistics.median(t):.0f} us'
    )


if __name__ == '__main__':
    main()
