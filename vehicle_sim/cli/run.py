"""Run a scenario through the live ROS 2 node graph (one process per node) and record a bag.

Examples:
  vehicle-sim run ex4_step_steer_small                  # as fast as possible, bag in bags/
  vehicle-sim run ex4_braking --rate 1.0 --no-bag       # real time, no recording
  vehicle-sim run my_scenario.yaml --vehicle my_car.yaml --bag /tmp/run1
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from scenario_player.scenario import load_scenario

from ..bag.output import MIN_SPLIT_BYTES, prepare_bag_parent
from ..errors import ScenarioError
from ..launcher import (
    Graph,
    Interrupted,
    StopSignals,
    graph_nodes,
    log_dir_for,
    ros_environment,
    write_params_file,
)
from .checks import split_size

RECORDER_WINDOW = 200  # steps the chassis may run ahead of the recorder (< QoS depth)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        'scenario', help='scenario name (see `vehicle-sim scenarios`) or YAML path'
    )
    parser.add_argument(
        '--vehicle',
        metavar='PRESET|FILE',
        help="vehicle preset or params file instead of the scenario's own",
    )
    parser.add_argument(
        '--rate',
        type=float,
        default=0.0,
        help='pacing: 0 = as fast as possible (default), 1 = real time, or any positive factor',
    )
    parser.add_argument(
        '--bag', metavar='DIR', help='bag directory (default: bags/<scenario>-<timestamp>)'
    )
    parser.add_argument('--no-bag', action='store_true', help='do not record')
    add_recording_arguments(parser)
    parser.add_argument('--quiet', action='store_true', help='no progress bar')


def add_recording_arguments(parser: argparse.ArgumentParser) -> None:
    """Graph and recorder options shared by `run` and `live`."""
    parser.add_argument(
        '--timeout',
        type=float,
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
        choices=('zstd', 'lz4', 'none'),
        default='zstd',
        help='MCAP chunk compression (default zstd)',
    )
    group.add_argument(
        '--topic-regex',
        default='',
        metavar='RE',
        help='record only topics matching RE (default: every graph topic)',
    )
    group.add_argument(
        '--exclude-regex', default='', metavar='RE', help='do not record topics matching RE'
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
        type=float,
        default=0.0,
        metavar='S',
        help='split after this much sim time [s] (0: never)',
    )


def recorder_parameters(bag: Path, args: argparse.Namespace) -> dict[str, object]:
    """Recorder node parameters for ``bag`` from the recording options."""
    return {
        'output': str(bag.resolve()), 'overwrite': bool(args.overwrite),
        'compression': args.compression, 'topic_regex': args.topic_regex,
        'exclude_regex': args.exclude_regex, 'max_bag_size': int(args.max_bag_size),
        'max_bag_duration': float(args.max_bag_duration),
    }  # fmt: skip


def default_bag_dir(name: str) -> Path:
    stamp = datetime.datetime.now().strftime('%Y%m%d-%H%M%S')
    return Path('bags') / f'{name}-{stamp}'


class Progress:
    """A progress line on stderr for runs longer than a couple of seconds.

    On a terminal it redraws one bar; otherwise it prints a line every 10 % of the run.
    """

    def __init__(self, total_s: float, enabled: bool) -> None:
        self.total_s, self.enabled = total_s, enabled
        self.tty = sys.stderr.isatty()
        self.start = time.monotonic()
        self.shown = False
        self.last_decile = -1

    def update(self, sim_s: float) -> None:
        wall = time.monotonic() - self.start
        if not self.enabled or wall < 2.0 or self.total_s <= 0:
            return
        frac = min(max(sim_s / self.total_s, 0.0), 1.0)
        text = f'{sim_s:7.2f}/{self.total_s:g} s sim, {wall:6.1f} s wall'
        if self.tty:
            print(f'\r[{"#" * int(30 * frac):<30s}] {text}', end='', file=sys.stderr, flush=True)
            self.shown = True
        elif int(frac * 10) > self.last_decile:
            self.last_decile = int(frac * 10)
            print(f'progress {100 * frac:3.0f} %: {text}', file=sys.stderr, flush=True)

    def done(self) -> None:
        if self.shown:
            print(file=sys.stderr)


def sim_progress(log: Path) -> float:
    """Latest sim time the chassis reported on stdout (``progress <t>`` lines)."""
    try:
        with log.open('rb') as fh:
            fh.seek(0, 2)
            size = fh.tell()
            fh.seek(max(size - 200, 0))
            lines = fh.read().decode(errors='replace').splitlines()
    except OSError:
        return 0.0
    for line in reversed(lines):
        if line.startswith('progress '):
            try:
                return float(line.split()[1])
            except (IndexError, ValueError):
                return 0.0
    return 0.0


@dataclass(frozen=True)
class GraphRun:
    """Timing of one graph run: sim seconds, wall seconds (with start-up) and of the loop.

    ``teardown``: what went wrong when a tyre or the player was stopped after the chassis had
    finished the run (the results are complete; the CLI prints these as warnings). ``log_dir``:
    the nodes' logs (``<bag>/log`` when recording).
    """

    sim_s: float
    wall_s: float
    loop_wall_s: float
    steps: int
    teardown: tuple[str, ...] = ()
    log_dir: Path | None = None


def loop_summary(log: Path) -> tuple[int, float]:
    """(steps, loop wall seconds) from the chassis' final ``summary`` stdout line."""
    for line in reversed(log.read_text(errors='replace').splitlines()):
        if line.startswith('summary '):
            fields = dict(part.split('=', 1) for part in line.split()[1:])
            return int(fields['steps']), float(fields['wall'])
    return 0, float('nan')


def run_graph(
    scenario_ref: str,
    vehicle_ref: str | None = None,
    rate: float = 0.0,
    bag: Path | None = None,
    overwrite: bool = False,
    timeout: float = 5.0,
    network: bool = False,
    progress: bool = False,
    recording: dict[str, object] | None = None,
) -> GraphRun:
    """Run a scenario through the graph (recording into ``bag`` unless None).

    SIGINT, SIGTERM and SIGHUP stop the graph cleanly (the recorder finalizes the bag), then
    raise :class:`Interrupted`; the node logs stay in ``GraphRun.log_dir`` either way.
    """
    scenario = load_scenario(scenario_ref)
    vehicle = scenario.load_vehicle(vehicle_ref)
    if bag is not None and bag.exists() and not overwrite:
        raise ScenarioError(f'{bag}: bag directory exists; choose another --bag or --overwrite')
    if bag is not None:
        prepare_bag_parent(bag)
    log_dir = log_dir_for(scenario.name, bag)
    params = write_params_file(vehicle, log_dir / 'vehicle.yaml')
    chassis = {
        'dt': scenario.dt, 'duration': scenario.duration, 'rate': float(rate),
        'use_player': True, 'timeout': float(timeout),
        'initial_u': scenario.initial_u, 'initial_v': scenario.initial_v,
        'initial_r': scenario.initial_r, 'report_progress': True,
        'recorder_window': RECORDER_WINDOW if bag is not None else 0,
    }  # fmt: skip
    scenario_file = str(Path(scenario.source).resolve())
    recorder = None
    if bag is not None:
        recorder = {
            'output': str(bag.resolve()), 'overwrite': overwrite, **(recording or {}),
            'scenario': scenario_file, 'vehicle': str(params.resolve()),
        }  # fmt: skip
    nodes = graph_nodes(params, chassis, scenario_file, recorder=recorder)
    env = ros_environment(network)
    bar = Progress(scenario.duration, progress)
    start = time.monotonic()
    with StopSignals() as signals, Graph(nodes, env, log_dir, echo=sys.stderr) as graph:
        graph.start()
        try:
            graph.wait(
                'chassis',
                on_tick=lambda: bar.update(sim_progress(log_dir / 'chassis.stdout')),
                stop=signals,
            )
        finally:
            bar.done()
        wall = time.monotonic() - start
        codes = graph.stop()
        if signals():
            # Stopped early: what the nodes reported on the way out is secondary.
            for problem in teardown_problems(graph, codes, raise_recorder=False):
                print(f'warning: {problem}', file=sys.stderr)
            raise Interrupted(signals.signum, log_dir)
        teardown = teardown_problems(graph, codes)
        steps, loop = loop_summary(log_dir / 'chassis.stdout')
    return GraphRun(scenario.duration, wall, loop, steps, teardown, log_dir)


def teardown_problems(
    graph: Graph, codes: dict[str, int | None], raise_recorder: bool = True
) -> tuple[str, ...]:
    """What went wrong stopping the nodes after the chassis finished a run.

    The recorder failing then is a LaunchError (its bag may be incomplete) unless not
    ``raise_recorder``; a tyre or the player failing is only reported, as the run's results are
    complete.
    """
    problems = []
    for name, code in codes.items():
        if code in (0, None) or name == 'chassis':
            continue
        if name == 'recorder' and raise_recorder:
            raise graph.failure(name, code)
        problems.append(f'{graph.failure(name, code)} (after the run was complete)')
    return tuple(problems)


def main(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    bag = None if args.no_bag else Path(args.bag) if args.bag else default_bag_dir(scenario.name)
    try:
        res = run_graph(
            args.scenario,
            args.vehicle,
            args.rate,
            bag,
            args.overwrite,
            args.timeout,
            args.network,
            progress=not args.quiet,
            recording=recorder_parameters(bag, args) if bag is not None else None,
        )
    except Interrupted as stop:
        kept = f'bag {bag}' if bag is not None else f'logs {stop.log_dir}'
        with contextlib.suppress(OSError):  # SIGHUP: the terminal may be gone
            print(f'{scenario.name}: {stop}; {kept} kept', file=sys.stderr)
        return stop.exit_code
    for warning in res.teardown:
        print(f'warning: {warning}', file=sys.stderr)
    where = f', bag {bag}' if bag is not None else f', logs {res.log_dir}'
    print(
        f'{scenario.name}: {res.sim_s:g} s sim in {res.wall_s:.2f} s wall '
        f'({res.loop_wall_s:.2f} s stepping), real-time factor {res.sim_s / res.wall_s:.2f}'
        f'{where}'
    )
    return 0
