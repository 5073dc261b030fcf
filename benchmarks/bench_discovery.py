"""How long a new node takes to discover two writers of one topic already in the domain.

``python benchmarks/bench_discovery.py [TRIES]`` starts two writer processes of
``/vehicle/cmd/sync`` with one node name (two processes of one controller), then, TRIES times,
creates a fresh participant (a chassis' start) and times until its reader has matched both and
DDS has named both nodes. It prints the median, the 90th percentile and the maximum, and how
many tries took longer than Fast DDS' 3 s announcement period. The chassis waits
``DISCOVERY_SETTLE_S`` from its creation before step 0 for exactly this
(:mod:`vehicle_sim.nodes.chassis_sync`).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time

from bench_common import private_loopback

TOPIC = '/vehicle/cmd/sync'
NAME = 'lateral'
PERIOD_S = 3.0  # Fast DDS' default participant announcement period
WRITER = f"""
import rclpy
from geometry_msgs.msg import Vector3Stamped
rclpy.init()
node = rclpy.create_node({NAME!r})
node.create_publisher(Vector3Stamped, {TOPIC!r}, 10)
try:
    rclpy.spin(node)
except BaseException:
    pass
"""


def one_try(limit_s: float) -> float:
    """Seconds from a new node's creation until it has matched and named both writers."""
    import rclpy
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.context import Context

    start = time.monotonic()
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('chassis', context=context)
    try:
        sub = node.create_subscription(Vector3Stamped, TOPIC, lambda _msg: None, 10)
        while time.monotonic() - start < limit_s:
            names = [i.node_name for i in node.get_publishers_info_by_topic(TOPIC)]
            if sub.get_publisher_count() >= 2 and names.count(NAME) == 2:
                break
            time.sleep(0.0005)
        return time.monotonic() - start
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)


def main() -> None:
    tries = int(sys.argv[1]) if len(sys.argv) > 1 else 40
    private_loopback()
    writers = [subprocess.Popen([sys.executable, '-c', WRITER]) for _ in range(2)]
    try:
        times = sorted(one_try(limit_s=20.0) for _ in range(tries))
    finally:
        for writer in writers:
            writer.terminate()
            writer.wait()
    p90 = times[int(0.9 * (len(times) - 1))]
    print(
        f'created -> both writers named, {tries} tries (load {os.getloadavg()[0]:.1f}): '
        f'median {statistics.median(times):.3f} s, p90 {p90:.3f} s, max {times[-1]:.3f} s; '
        f'over {PERIOD_S:g} s: {sum(t > PERIOD_S for t in times)}'
    )


if __name__ == '__main__':
    main()
