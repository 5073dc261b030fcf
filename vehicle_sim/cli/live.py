"""Start the node graph in live mode: no player, commands come from any publisher, e.g.

  vehicle-sim live &
  ros2 topic pub --once /vehicle/cmd/steering_angle std_msgs/msg/Float64 "{data: 0.05}"

Runs in real time (--rate 1) until Ctrl-C (or SIGTERM, SIGHUP); records only with --bag DIR;
serves the outputs to Foxglove on ws://127.0.0.1:8765 with --foxglove [PORT].
Every 5 s a status line gives the sim time, the real-time factor and the speed, or warns when
the graph runs below 0.9 of the asked rate. The nodes' warnings and errors appear here; their
full logs stay in DIR/log, or without --bag in the directory the last line names, with the sim
time reached.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..foxglove_bridge.defaults import DEFAULT_PORT, DEFAULT_RATE_HZ, HOST
from ..graph import limits
from ..launcher.defaults import LIVE_VEHICLE
from .checks import in_range, output_path, vehicle_ref
from .run import (
    add_host_arguments,
    add_recording_arguments,
    graph_options,
    recording,
    split_line,
    start_line,
)

if TYPE_CHECKING:
    from ..launcher.foxglove import FoxgloveOptions
    from ..launcher.sessions import LiveRun


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the live options to ``parser``."""
    parser.add_argument(
        '--vehicle',
        type=vehicle_ref,
        metavar='PRESET|FILE',
        default=LIVE_VEHICLE,
        help=f'vehicle preset or params file (default: {LIVE_VEHICLE})',
    )
    parser.add_argument(
        '--rate',
        type=in_range(limits.RATE),
        default=1.0,
        help='pacing: 1 = real time (default), 0 = as fast as possible',
    )
    parser.add_argument(
        '--speed',
        type=in_range(limits.INITIAL_U),
        default=20.0,
        help=f'initial speed u [m/s], in [{limits.INITIAL_U.low:g}, {limits.INITIAL_U.high:g}]',
    )
    parser.add_argument(
        '--duration',
        type=in_range(limits.DURATION),
        default=0.0,
        help='stop after this much sim time [s] (default: run until Ctrl-C)',
    )
    parser.add_argument(
        '--bag', type=output_path, metavar='DIR', help='record into this bag directory'
    )
    parser.add_argument(
        '--cmd-vel',
        action='store_true',
        help='also run the cmd_vel node: geometry_msgs/Twist on /cmd_vel (linear.x target '
        'speed [m/s], angular.z target yaw rate [rad/s]) drives the car',
    )
    add_recording_arguments(parser)
    add_host_arguments(parser, player=False)
    add_foxglove_arguments(parser)


def add_foxglove_arguments(parser: argparse.ArgumentParser) -> None:
    """``--foxglove [PORT]`` and ``--foxglove-rate HZ``: the Foxglove bridge's options."""
    parser.add_argument(
        '--foxglove',
        nargs='?',
        const=DEFAULT_PORT,
        type=in_range(limits.FOXGLOVE_PORT),
        metavar='PORT',
        help=f'serve the outputs to Foxglove on ws://{HOST}:PORT (default port {DEFAULT_PORT})',
    )
    parser.add_argument(
        '--foxglove-rate',
        type=in_range(limits.FOXGLOVE_RATE),
        default=DEFAULT_RATE_HZ,
        metavar='HZ',
        help=f'most messages sent to Foxglove per topic and second (default {DEFAULT_RATE_HZ:g})',
    )


def foxglove_options(args: argparse.Namespace) -> FoxgloveOptions | None:
    """The bridge's options of ``--foxglove`` (None: no bridge)."""
    if args.foxglove is None:
        return None
    from ..launcher.foxglove import FoxgloveOptions

    return FoxgloveOptions(port=int(args.foxglove), rate_hz=float(args.foxglove_rate))


def session_options(args: argparse.Namespace) -> dict[str, Any]:
    """The keyword arguments of :func:`~vehicle_sim.launcher.sessions.run_live` that the live
    options give (``drive`` starts its graph with the same ones)."""
    return {
        'vehicle_ref': args.vehicle,
        'speed': args.speed,
        'duration': args.duration,
        'bag': Path(args.bag) if args.bag else None,
        'graph': dataclasses.replace(graph_options(args), foxglove=foxglove_options(args)),
        'recording': recording(args),
    }


def stopped_line(command: str, done: LiveRun, *, chassis_here: bool = True) -> str:
    """The last line of a live session: wall time, sim time reached, the bag or the logs.

    Args:
        command: The command's name, leading the line.
        done: The finished session.
        chassis_here: False on a ``--nodes`` side without the chassis (it knows no sim time).

    Returns:
        The line."""
    where = f', bag {done.bag}' if done.bag is not None else f', logs {done.log_dir}'
    sim = 'before step 0' if done.sim_s is None else f'at sim time {done.sim_s:.3f} s'
    if not chassis_here:
        sim = '(the chassis on the other side)'
    return f'{command}: stopped after {done.wall_s:.1f} s wall {sim}{where}'


def start_lines(command: str, args: argparse.Namespace, env: Mapping[str, str]) -> list[str]:
    """What a live session says when its nodes start: the domain, where Foxglove connects.

    Args:
        command: The command's name (``live``, ``drive``), leading each line.
        args: Its parsed options (``--foxglove``).
        env: The nodes' environment (the domain).

    Returns:
        The lines."""
    lines = [start_line(command, env)]
    if args.foxglove is not None:
        lines.append(
            f'{command}: Foxglove: open ws://localhost:{args.foxglove} (served on {HOST})'
        )
    return lines


def main(args: argparse.Namespace) -> int:
    """Run until ``--duration`` or a stop signal (SIGINT, SIGTERM, SIGHUP): exit code 0."""
    from ..launcher.sessions import run_live

    options = session_options(args)

    def started(env: Mapping[str, str]) -> None:
        for line in [*start_lines('live', args, env), *split_line('live', options['graph'].split)]:
            print(line, file=sys.stderr, flush=True)

    done = run_live(**options, on_start=started)
    with contextlib.suppress(OSError):  # SIGHUP: the terminal may be gone
        split = options['graph'].split
        print(stopped_line('live', done, chassis_here=split is None or split.chassis), flush=True)
    return 0
