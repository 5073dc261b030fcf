"""Run a scenario through the live ROS 2 node graph (a process per node; the scenario's
controllers hosted in the chassis) and record a bag.

Examples:
  vehicle-sim run ex4_step_steer_small                  # as fast as possible, bag in bags/
  vehicle-sim run ex4_braking --rate 1.0 --no-bag       # real time, no recording
  vehicle-sim run my_scenario.yaml --vehicle my_car.yaml --bag /tmp/run1
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from ..bag.compressions import COMPRESSION_NAMES
from ..bag.output import MIN_SPLIT_BYTES
from ..graph import limits
from ..launcher.defaults import DEFAULT_RECORDER, RECORDERS
from ..ros_names import GRAPH_NODE_NAMES, is_node_name
from .checks import (
    UsageError,
    add_vehicle_option,
    controller_name,
    in_range,
    output_path,
    split_size,
    topic_regex,
)

if TYPE_CHECKING:
    from ..launcher.hosts import Split
    from ..launcher.sessions import GraphOptions, Recording


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the run options to ``parser``."""
    parser.add_argument(
        'scenario', help='scenario name (see `vehicle-sim scenarios`) or YAML path'
    )
    add_vehicle_option(parser)
    parser.add_argument(
        '--rate',
        type=in_range(limits.RATE),
        default=0.0,
        help='pacing: 0 = as fast as possible (default), 1 = real time, or any positive factor',
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        '--bag',
        type=output_path,
        metavar='DIR',
        help='bag directory (default: bags/<scenario>-<timestamp>)',
    )
    where.add_argument('--no-bag', action='store_true', help='do not record')
    add_recording_arguments(parser)
    add_host_arguments(parser, player=True)
    parser.add_argument('--recorder', choices=RECORDERS, default=DEFAULT_RECORDER, help=(
        'where the recorder runs: piped, a process the chassis feeds through a pipe (default: '
        "costs the graph least); hosted on a thread of the chassis' process; or process, a "
        'process of its own reading DDS, as `ros2 run vehicle_sim recorder`'))  # fmt: skip
    parser.add_argument('--quiet', action='store_true', help='no progress bar')
    group = parser.add_argument_group('synchronous controllers (docs/guide/controllers.md)')
    group.add_argument(
        '--sync-controller',
        action='append',
        type=controller_name,
        default=[],
        metavar='NAME',
        help='node name of an external controller the chassis waits for on every control tick '
        '(repeat for several); start it with the ROS_DOMAIN_ID the run prints',
    )
    group.add_argument(
        '--control-period',
        type=in_range(limits.CONTROL_STEPS),
        default=None,
        metavar='N',
        help=f'steps from one control tick to the next, in [1, {limits.CONTROL_STEPS.high:g}] '
        "(default 10, or the scenario's when it lists controllers: a different N is refused)",
    )
    group.add_argument(
        '--control-delay',
        type=in_range(limits.CONTROL_STEPS),
        default=None,
        metavar='N',
        help='steps from a tick to the step its answer applies from, in '
        f'[1, {limits.CONTROL_STEPS.high:g}] (default: the period, or the scenario'
        "'s when it lists controllers: a different N is refused)",
    )
    group.add_argument(
        '--controller-processes',
        action='store_true',
        help="run the scenario's own controllers each in a process of its own (default: as "
        "nodes hosted in the chassis' process, which costs the real-time factor far less)",
    )


def add_recording_arguments(parser: argparse.ArgumentParser) -> None:
    """Graph and recorder options shared by `run` and `live`."""
    parser.add_argument(
        '--timeout',
        type=in_range(limits.TIMEOUT),
        default=5.0,
        help='seconds a node may take to answer one step before the run fails',
    )
    parser.add_argument(
        '--network',
        action='store_true',
        help='opt in to network-wide DDS discovery (default: this machine only)',
    )
    group = parser.add_argument_group('recording')
    group.add_argument('--overwrite', action='store_true', help='replace an existing bag DIR')
    group.add_argument(
        '--compression',
        choices=COMPRESSION_NAMES,
        default='zstd',
        help='MCAP chunk compression (default zstd)',
    )
    group.add_argument(
        '--topic-regex',
        type=topic_regex,
        default='',
        metavar='RE',
        help='record only topics matching RE (default: every graph topic)',
    )
    group.add_argument(
        '--exclude-regex',
        type=topic_regex,
        default='',
        metavar='RE',
        help='do not record topics matching RE',
    )
    group.add_argument(
        '--max-bag-size',
        type=split_size,
        default=0,
        metavar='BYTES',
        help=f'split into <bag>_0.mcap, _1, ... at this size, at least {MIN_SPLIT_BYTES} '
        '(0: never)',
    )
    group.add_argument(
        '--max-bag-duration',
        type=in_range(limits.MAX_BAG_DURATION),
        default=0.0,
        metavar='S',
        help='split after this much sim time [s] (0: never)',
    )


def node_list(*, player: bool) -> Callable[[str], tuple[str, ...]]:
    """argparse type of ``--nodes``: comma-separated names of the graph's nodes, each once
    (``run``: a scenario's controllers too, any other ROS node name, checked once the scenario
    is loaded; ``live``, ``player`` False: no player, no controllers)."""
    allowed = tuple(n for n in GRAPH_NODE_NAMES if player or n != 'player')
    others = ", and the scenario's controllers by name" if player else ''
    names_text = f'{", ".join(allowed)}{others}'

    def parse(text: str) -> tuple[str, ...]:
        names = [part.strip() for part in text.split(',')]
        if not all(names):
            raise argparse.ArgumentTypeError(
                f'{text!r}: a comma-separated list of node names, none empty: {names_text}'
            )
        for i, name in enumerate(names):
            if name in names[:i]:
                raise argparse.ArgumentTypeError(
                    f'{text!r}: {name!r} is named twice; name each node once: {names_text}'
                )
            if name not in allowed and not (player and is_node_name(name)):
                raise argparse.ArgumentTypeError(
                    f'{text!r}: {name!r} is no node of the graph; its nodes: {names_text}'
                )
        return tuple(names)

    return parse


def add_host_arguments(parser: argparse.ArgumentParser, *, player: bool) -> None:
    """``--nodes LIST`` and ``--run-id ID``: a graph split over hosts (docs/guide/hosts.md)."""
    group = parser.add_argument_group('the graph across hosts (docs/guide/hosts.md)')
    allowed = ', '.join(n for n in GRAPH_NODE_NAMES if player or n != 'player')
    group.add_argument(
        '--nodes',
        type=node_list(player=player),
        metavar='LIST',
        help=f'start only these nodes here (comma-separated: {allowed}'
        f'{", controllers by name" if player else ""}); the same command with the other nodes '
        'on another host completes the graph; needs ROS_DOMAIN_ID set (the same on both)',
    )
    group.add_argument(
        '--run-id',
        metavar='ID',
        help='with --nodes: the run both sides join (default: a fresh one, printed: give it '
        'to the other side)',
    )


def split_of(args: argparse.Namespace) -> Split | None:
    """The ``--nodes`` split of ``args`` (None: the whole graph here)."""
    if getattr(args, 'nodes', None) is None:
        if getattr(args, 'run_id', None) is not None:
            raise UsageError('--run-id: only with --nodes (a whole graph here takes a fresh one)')
        return None
    from ..launcher.hosts import Split, check_run_id, new_run_id

    run_id = check_run_id(args.run_id) if args.run_id is not None else new_run_id()
    return Split(tuple(args.nodes), run_id)


def split_line(command: str, split: Split | None) -> list[str]:
    """What a side of a split graph says at its start: its nodes and the run id."""
    if split is None:
        return []
    return [
        f'{command}: nodes here: {", ".join(split.here)}; run_id {split.run_id} (the other '
        f'side: the same command with the other nodes and --run-id {split.run_id})'
    ]


def recording(args: argparse.Namespace) -> Recording:
    """The recorder options of ``args`` (of :func:`add_recording_arguments`); UsageError if its
    topic filters select no topic (the recorder would refuse them once the graph is up)."""
    from ..graph.fields import graph_topics
    from ..launcher.sessions import Recording
    from ..recorder.config import select_topics

    if not select_topics([t.name for t in graph_topics()], args.topic_regex, args.exclude_regex):
        raise UsageError(
            f'--topic-regex {args.topic_regex!r} and --exclude-regex {args.exclude_regex!r} '
            'select no topic to record; `vehicle-sim bag info` of a bag lists the topics'
        )
    return Recording(
        overwrite=args.overwrite,
        compression=args.compression,
        topic_regex=args.topic_regex,
        exclude_regex=args.exclude_regex,
        max_bag_size=int(args.max_bag_size),
        max_bag_duration=float(args.max_bag_duration),
        place=getattr(args, 'recorder', DEFAULT_RECORDER),
    )


def graph_options(args: argparse.Namespace) -> GraphOptions:
    """The pacing, timeout and discovery options of ``args``."""
    from ..launcher.run import SyncControl
    from ..launcher.sessions import GraphOptions

    sync = SyncControl(
        tuple(getattr(args, 'sync_controller', ())),
        getattr(args, 'control_period', None),
        getattr(args, 'control_delay', None),
    )
    processes = bool(getattr(args, 'controller_processes', False))
    return GraphOptions(
        rate=float(args.rate),
        timeout=float(args.timeout),
        network=bool(args.network),
        sync=sync,
        controller_processes=processes,
        cmd_vel=bool(getattr(args, 'cmd_vel', False)),
        split=split_of(args),
    )


def start_line(command: str, env: Mapping[str, str]) -> str:
    """What ``run`` and ``live`` print when their nodes start: the domain and discovery range
    another shell needs to join the graph (``ros2 topic echo``), the launcher's pid."""
    from ..graph.domain import discovery_text

    return f'{command}: {discovery_text(env)} (pid {os.getpid()}); Ctrl-C to stop'


def main(args: argparse.Namespace) -> int:
    """Run the scenario and print its timing (warnings on stderr for a troubled teardown)."""
    from ..launcher.sessions import run_scenario

    graph = graph_options(args)

    def started(env: Mapping[str, str]) -> None:
        for line in [start_line('run', env), *split_line('run', graph.split)]:
            print(line, file=sys.stderr, flush=True)

    done = run_scenario(
        args.scenario,
        vehicle_ref=args.vehicle,
        bag=Path(args.bag) if args.bag else None,
        record=not args.no_bag,
        graph=graph,
        recording=recording(args),
        progress=not args.quiet,
        on_start=started,
    )
    res = done.result
    for warning in res.teardown:
        print(f'warning: {warning}', file=sys.stderr)
    where = f', bag {done.bag}' if done.bag is not None else f', logs {res.log_dir}'
    if graph.split is not None and not graph.split.chassis:
        print(f'{done.name}: {", ".join(graph.split.here)} done in {res.wall_s:.2f} s wall (the '
              f'chassis on the other side; run_id {graph.split.run_id}){where}')  # fmt: skip
        return 0
    print(
        f'{done.name}: {res.sim_s:g} s sim in {res.wall_s:.2f} s wall '
        f'({res.loop_wall_s:.2f} s stepping), real-time factor {res.sim_s / res.wall_s:.2f}'
        f'{where}'
    )
    return 0
