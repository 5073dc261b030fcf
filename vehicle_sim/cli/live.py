"""Start the node graph in live mode: no player, commands come from any publisher, e.g.

  vehicle-sim live &
  ros2 topic pub --once /vehicle/cmd/steering_angle std_msgs/msg/Float64 "{data: 0.05}"

Runs in real time (--rate 1) until Ctrl-C; records only with --bag DIR.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from pathlib import Path

from ..bag.output import prepare_bag_parent
from ..launcher import Graph, graph_nodes, ros_environment, temp_dir, write_params_file
from ..params import load_vehicle
from .run import RECORDER_WINDOW, add_recording_arguments, recorder_parameters


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        '--vehicle',
        metavar='PRESET|FILE',
        default='ex4_car',
        help='vehicle preset or params file (default: ex4_car)',
    )
    parser.add_argument(
        '--rate',
        type=float,
        default=1.0,
        help='pacing: 1 = real time (default), 0 = as fast as possible',
    )
    parser.add_argument('--speed', type=float, default=20.0, help='initial speed u [m/s]')
    parser.add_argument(
        '--duration',
        type=float,
        default=0.0,
        help='stop after this much sim time [s] (default: run until Ctrl-C)',
    )
    parser.add_argument('--bag', metavar='DIR', help='record into this bag directory')
    add_recording_arguments(parser)


def main(args: argparse.Namespace) -> int:
    vehicle = load_vehicle(args.vehicle)
    bag = Path(args.bag) if args.bag else None
    env = ros_environment(args.network)
    stop = {'now': False}

    def request_stop(signum: int, frame: object) -> None:
        del signum, frame
        stop['now'] = True

    old = signal.signal(signal.SIGINT, request_stop)
    old_term = signal.signal(signal.SIGTERM, request_stop)
    try:
        with temp_dir() as tmp:
            tmp_path = Path(tmp)
            params = write_params_file(vehicle, tmp_path / 'vehicle.yaml')
            chassis = {
                'duration': float(args.duration), 'rate': float(args.rate),
                'use_player': False, 'timeout': float(args.timeout),
                'initial_u': float(args.speed),
                'recorder_window': RECORDER_WINDOW if bag is not None else 0,
            }  # fmt: skip
            recorder = None
            if bag is not None:
                prepare_bag_parent(bag)
                recorder = recorder_parameters(bag, args)
            nodes = graph_nodes(params, chassis, None, recorder=recorder)
            print(
                f'live: ROS_DOMAIN_ID={env["ROS_DOMAIN_ID"]} '
                f'ROS_AUTOMATIC_DISCOVERY_RANGE={env["ROS_AUTOMATIC_DISCOVERY_RANGE"]} '
                f'(pid {os.getpid()}); Ctrl-C to stop',
                file=sys.stderr,
                flush=True,
            )
            start = time.monotonic()
            with Graph(nodes, env, tmp_path) as graph:
                graph.start()
                graph.wait('chassis', stop=lambda: stop['now'])
                graph.stop(['chassis'])
                graph.stop()
            print(
                f'live: stopped after {time.monotonic() - start:.1f} s wall'
                + (f', bag {bag}' if bag else '')
            )
    finally:
        signal.signal(signal.SIGINT, old)
        signal.signal(signal.SIGTERM, old_term)
    return 0
