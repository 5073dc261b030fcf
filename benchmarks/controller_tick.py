"""What one controller node costs per control tick, alone: CPU of its process per answered tick.

``./vsim python benchmarks/controller_tick.py [--ticks N] [--gap-ms 5]`` starts the shipped
path_follower node (``iso3888_double_lane_change``, the exercise car) and plays the chassis'
side: it publishes a tick's odometry on the tick topic, waits for the answer, sleeps ``gap-ms``
(a tick every 5 ms is the 100 Hz controller at a real-time factor of 2) and repeats. It prints
the node process's CPU per tick by thread (from /proc, 10 ms clock ticks: a few us over 1000
ticks) and the median round trip tick -> answer. Discovery stays on loopback.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_common import private_loopback, thread_counters

WARMUP = 100  # ticks before the counters are read


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument(
        '--ticks', type=int, default=1100, help=f'ticks (the first {WARMUP} warm up)'
    )
    parser.add_argument('--gap-ms', type=float, default=5.0, help='wall time between ticks [ms]')
    args = parser.parse_args()
    private_loopback()

    from vehicle_sim.graph.dds import use_profile

    use_profile()
    import rclpy
    from geometry_msgs.msg import Vector3Stamped
    from nav_msgs.msg import Odometry

    from vehicle_sim.control.interface import odometry_fields
    from vehicle_sim.graph import messages, topics
    from vehicle_sim.graph.qos import COMMAND_QOS, GRAPH_QOS
    from vehicle_sim.launcher import NodeSpec, command_line, write_params_file
    from vehicle_sim.nodes.lockstep import RawInbox
    from vehicle_sim.params import load_vehicle
    from vehicle_sim.physics.chassis import ChassisState

    rclpy.init()
    node = rclpy.create_node('tick_player')
    pub = node.create_publisher(Odometry, topics.CONTROL_TICK, GRAPH_QOS)
    inbox = RawInbox(node)
    answers: list[int] = []
    inbox.subscribe(
        Vector3Stamped,
        topics.CMD_SYNC,
        COMMAND_QOS,
        lambda _: answers.append(time.perf_counter_ns()),
    )
    with tempfile.TemporaryDirectory() as tmp:
        params = write_params_file(load_vehicle('ex4_car'), Path(tmp) / 'vehicle.yaml')
        spec = NodeSpec(
            'path_follower', 'controller',
            {'scenario': 'iso3888_double_lane_change', 'run_id': 'bench', 'use_sim_time': False,
             '__params_file': str(params)},
        )  # fmt: skip
        proc = subprocess.Popen(command_line(spec))
        try:
            while pub.get_subscription_count() == 0:
                inbox.poll(0.01)
            codec = messages.odometry_codec()
            trips: list[float] = []
            before: dict[str, float] = {}
            for i in range(args.ticks):
                if i == WARMUP:
                    before = {k: v[0] for k, v in thread_counters(proc.pid).items()}
                state = ChassisState(u=18.0, v=0.0, r=0.0, x=30.0 + 0.18 * i)
                sent = len(answers)
                start = time.perf_counter_ns()
                pub.publish(codec.encode(odometry_fields(10 * i, 1_000_000, state)))
                while len(answers) == sent:
                    inbox.poll(1.0)
                trips.append((answers[-1] - start) / 1e3)
                time.sleep(args.gap_ms / 1e3)
            after = {k: v[0] for k, v in thread_counters(proc.pid).items()}
        finally:
            proc.terminate()
            proc.wait()
            inbox.close()
            node.destroy_node()
            rclpy.try_shutdown()
    ticks = args.ticks - WARMUP
    total = 0.0
    for name, cpu in sorted(after.items()):
        used = cpu - before.get(name, 0.0)
        total += used
        if used > 0.0:
            print(f'thread {name:16} {1e6 * used / ticks:6.0f} us of CPU per tick')
    print(
        f'controller process: {1e6 * total / ticks:.0f} us of CPU per tick over {ticks} ticks; '
        f'round trip tick -> answer median {statistics.median(trips[WARMUP:]):.0f} us'
    )


if __name__ == '__main__':
    sys.exit(main())
