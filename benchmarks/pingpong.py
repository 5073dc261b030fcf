"""Bare rclpy round trip between two processes (WaitSet + take_message, pre-serialized bytes).

``python benchmarks/pingpong.py [N]`` prints the mean and median round trip in microseconds.
The echo side runs as a child process of this script. Discovery stays on loopback.
"""

from __future__ import annotations

import os
import signal
import statistics
import subprocess
import sys
import time

# Network rule: loopback discovery and a private domain, set before rclpy reads them.
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 100))

import rclpy  # noqa: E402
from rclpy.node import Node  # noqa: E402
from std_msgs.msg import Float64

from vehicle_sim.nodes.lockstep import RawInbox
from vehicle_sim.qos import GRAPH_QOS


def echo() -> None:
    rclpy.init()
    node = Node('pong')
    pub = node.create_publisher(Float64, '/bench/pong', GRAPH_QOS)
    inbox = RawInbox(node)
    inbox.subscribe(Float64, '/bench/ping', GRAPH_QOS, pub.publish)
    try:
        while True:
            inbox.poll(None)
    except BaseException:
        pass
    finally:
        inbox.close()
        rclpy.try_shutdown()


def round_trips(n: int) -> list[float]:
    env = dict(os.environ)
    child = subprocess.Popen([sys.executable, __file__, '--echo'], env=env)
    rclpy.init()
    node = Node('ping')
    pub = node.create_publisher(Float64, '/bench/ping', GRAPH_QOS)
    got: list[bytes] = []
    inbox = RawInbox(node)
    inbox.subscribe(Float64, '/bench/pong', GRAPH_QOS, got.append)
    from rclpy.serialization import serialize_message

    data = serialize_message(Float64(data=1.0))
    try:
        # Warm up until the echo answers (discovery).
        while not got:
            pub.publish(data)
            inbox.poll(0.05)
        times = []
        for _ in range(n + 100):
            got.clear()
            t0 = time.perf_counter()
            pub.publish(data)
            while not got:
                inbox.poll(1.0)
            times.append(time.perf_counter() - t0)
        return times[100:]
    finally:
        inbox.close()
        rclpy.try_shutdown()
        child.send_signal(signal.SIGINT)
        try:
            child.wait(10)
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


def main() -> None:
    if '--echo' in sys.argv:
        echo()
        return
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 3000
    t = round_trips(n)
    print(
        f'round trip over {n}: mean {1e6 * statistics.mean(t):.0f} us, '
        f'median {1e6 * statistics.median(t):.0f} us'
    )


if __name__ == '__main__':
    main()
