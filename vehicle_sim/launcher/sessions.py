"""The graph runs the command line starts: a scenario (``vehicle-sim run``) and the live graph
(``vehicle-sim live``), with the recorder options both take."""

from __future__ import annotations

import datetime
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from ..bag.output import refuse_existing_bag
from ..params import VehicleParams, load_vehicle
from ..scenario import load_scenario
from .cmd_vel import with_cmd_vel
from .defaults import LIVE_VEHICLE as LIVE_VEHICLE
from .environment import run_environment
from .feedback import LiveFeedback
from .foxglove import FoxgloveOptions, check_options, with_bridge
from .hosts import Split, require_domain, split_graph
from .leftovers import prepare_bag, said_kept, unless_recorded
from .logs import log_dir_for
from .nodes import NodeSpec, graph_nodes, write_params_file
from .processes import Graph
from .run import DEFAULT_RECORDER, RECORDER_WINDOW, GraphRun, SyncControl, run_graph
from .signals import Interrupted, StopSignals
from .watch import Watch

LIVE_DT_S = 0.001  # the live chassis' step [s]


@dataclass(frozen=True, kw_only=True)
class Recording:
    """Recorder options: MCAP compression, topic filters (regular expressions, '' for none) and
    split limits (bytes, sim seconds; 0: never); ``overwrite`` replaces an existing bag;
    ``place``: where a scenario run's recorder runs (``piped``, ``hosted`` or ``process``,
    :func:`~vehicle_sim.launcher.run.run_graph`'s ``recorder``; ``live`` records from a
    process)."""

    overwrite: bool = False
    compression: str = 'zstd'
    topic_regex: str = ''
    exclude_regex: str = ''
    max_bag_size: int = 0
    max_bag_duration: float = 0.0
    place: str = DEFAULT_RECORDER

    def parameters(self, bag: Path) -> dict[str, object]:
        """Recorder node parameters for recording into ``bag``."""
        return {
            'output': str(bag.resolve()),
            'overwrite': bool(self.overwrite),
            'compression': self.compression,
            'topic_regex': self.topic_regex,
            'exclude_regex': self.exclude_regex,
            'max_bag_size': int(self.max_bag_size),
            'max_bag_duration': float(self.max_bag_duration),
        }


@dataclass(frozen=True, kw_only=True)
class GraphOptions:
    """Pacing ``rate`` (0: as fast as possible, 1: real time), the seconds a node may take to
    answer one step, whether DDS discovery may leave this machine, the external
    synchronous controllers of a scenario run, and whether the scenario's own controllers run
    each in a process of its own (default: as nodes hosted in the chassis process); ``cmd_vel``:
    the live graph also runs the cmd_vel node (``/cmd_vel`` Twists drive the car); the live
    graph's Foxglove bridge (None: none); ``split``: only these nodes of the graph run here
    (``--nodes``, :mod:`.hosts`; None: all)."""

    rate: float = 0.0
    timeout: float = 5.0
    network: bool = False
    sync: SyncControl = SyncControl()
    controller_processes: bool = False
    cmd_vel: bool = False
    foxglove: FoxgloveOptions | None = None
    split: Split | None = None


def default_bag_dir(name: str) -> Path:
    """``bags/<name>-<local time stamp>``."""
    stamp = datetime.datetime.now().strftime('%Y%m%d-%H%M%S')
    return Path('bags') / f'{name}-{stamp}'


class RunInterrupted(Interrupted):
    """A scenario run stopped by a signal; the message names the scenario and what was kept."""

    def __init__(self, signum: int, log_dir: Path | None, message: str) -> None:
        super().__init__(signum, log_dir)
        self.message = message

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class ScenarioRun:
    """A finished ``run``: the scenario's name, the bag (None: not recorded) and the timing."""

    name: str
    bag: Path | None
    result: GraphRun


def run_scenario(
    scenario_ref: str,
    *,
    vehicle_ref: str | None = None,
    bag: Path | None = None,
    record: bool = True,
    graph: GraphOptions = GraphOptions(),
    recording: Recording = Recording(),
    progress: bool = False,
    on_start: Callable[[Mapping[str, str]], None] | None = None,
) -> ScenarioRun:
    """Run a scenario through the graph, recording into ``bag`` (default:
    :func:`default_bag_dir`) unless not ``record``; RunInterrupted on a stop signal.

    Args:
        scenario_ref: Shipped scenario name or scenario file.
        vehicle_ref: Preset or params file instead of the scenario's vehicle.
        bag: Bag directory (None: :func:`default_bag_dir`).
        record: Record a bag.
        graph: Pacing, timeout, discovery and controller options.
        recording: Recorder options.
        progress: Show a progress line on stderr.
        on_start: Called with the nodes' environment (their ROS_DOMAIN_ID) before they start.

    Returns:
        The scenario's name, the bag and the timing.

    Raises:
        RunInterrupted: A stop signal ended the run."""
    name = load_scenario(scenario_ref).name
    if record and bag is None:
        bag = default_bag_dir(name)
    elif not record:
        bag = None
    try:
        result = run_graph(
            scenario_ref,
            vehicle_ref=vehicle_ref,
            rate=graph.rate,
            bag=bag,
            overwrite=recording.overwrite,
            timeout=graph.timeout,
            network=graph.network,
            progress=progress,
            recording=recording.parameters(bag) if bag is not None else None,
            sync=graph.sync,
            controller_processes=graph.controller_processes,
            on_start=on_start,
            recorder=recording.place,
            split=graph.split,
        )
    except Interrupted as stop:
        kept = f'bag {bag}' if bag is not None else f'logs {stop.log_dir}'
        raise RunInterrupted(stop.signum, stop.log_dir, f'{name}: {stop}; {kept} kept') from stop
    here = graph.split is None or graph.split.recorder
    return ScenarioRun(name, bag if here else None, result)


@dataclass(frozen=True)
class LiveRun:
    """A finished ``live`` run: wall seconds, the bag (None: not recorded), the nodes' logs,
    the sim time reached [s] (None: the chassis never stepped)."""

    wall_s: float
    bag: Path | None
    log_dir: Path
    sim_s: float | None = None


def run_live(
    *,
    vehicle_ref: str = LIVE_VEHICLE,
    speed: float = 20.0,
    duration: float = 0.0,
    bag: Path | None = None,
    graph: GraphOptions = GraphOptions(rate=1.0),
    recording: Recording = Recording(),
    on_start: Callable[[Mapping[str, str]], None] | None = None,
    echo: TextIO | None = None,
    stop: Callable[[], bool] | None = None,
    label: str = 'live',
) -> LiveRun:
    """Run the graph without a player from ``speed`` [m/s] for ``duration`` sim seconds (0:
    until SIGINT, SIGTERM or SIGHUP, which stop it cleanly); ``on_start`` gets the nodes'
    environment (their ROS_DOMAIN_ID) before they start.

    Args:
        vehicle_ref: Preset or params file.
        speed: Start speed [m/s].
        duration: Sim seconds to run (0: until stopped).
        bag: Bag directory (None: no recording).
        graph: Pacing, timeout, discovery and Foxglove bridge options (checked first).
        recording: Recorder options.
        on_start: Called with the nodes' environment before they start.
        echo: Where the nodes' warnings and status lines go (None: stderr; :mod:`.feedback`).
        stop: Also stops the run cleanly when it returns True (polled every 0.1 s).
        label: The command the status lines name (``live: ...``).

    Returns:
        The wall time, the bag, the log directory and the sim time reached.

    Raises:
        BagError: The bag exists (without ``recording.overwrite``)."""
    vehicle = load_vehicle(vehicle_ref)
    check_options(graph.foxglove)
    split = graph.split
    local_bag = bag if split is None or split.recorder else None  # the bag of this side
    if local_bag is not None and not recording.overwrite:
        refuse_existing_bag(local_bag, 'choose another --bag or --overwrite')
    if split is not None:
        require_domain()
    with run_environment(network=graph.network) as env:  # given back when the run ends
        new_bag = prepare_bag(local_bag)
        log_dir = log_dir_for('live', local_bag)
        nodes = live_nodes(vehicle, log_dir, speed=speed, duration=duration, bag=bag,
                           graph=graph, recording=recording)  # fmt: skip
        if split is not None:
            nodes = split_graph(nodes, split, scenario=None, vehicle=vehicle, env=env,
                                log_dir=log_dir, recorded=bag is not None,
                                new_bag=new_bag)  # fmt: skip
        if on_start is not None:
            on_start(env)
        start = time.monotonic()
        feedback = LiveFeedback(
            log_dir / 'chassis.stdout', graph.rate, echo or sys.stderr, label=label
        )
        with said_kept(local_bag, 'live', log_dir), unless_recorded(new_bag, 'live', log_dir):
            _run_until_stopped(nodes, env, log_dir, graph=graph, feedback=feedback, stop=stop)
    return LiveRun(time.monotonic() - start, local_bag, log_dir, feedback.finish(local_bag))


def _run_until_stopped(
    nodes: list[NodeSpec],
    env: Mapping[str, str],
    log_dir: Path,
    *,
    graph: GraphOptions,
    feedback: LiveFeedback,
    stop: Callable[[], bool] | None,
) -> None:
    """Run the live ``nodes`` until the chassis ends, a stop signal or ``stop()``; then stop
    the chassis first and the others after it (watched as :class:`Watch` says)."""
    with (
        StopSignals() as signals,
        Graph(nodes, env, log_dir, echo=feedback.out) as running,
    ):
        watch = Watch(graph.timeout, step_wall_s=LIVE_DT_S / graph.rate if graph.rate else 0.0)
        running.start()
        chassis = graph.split is None or graph.split.chassis
        for name in ['chassis'] if chassis else list(running.procs):  # else: until all end
            running.wait(
                name,
                on_tick=lambda: watch.check(running.procs, feedback.update() if chassis else None),
                stop=lambda: signals() or (stop is not None and stop()),
            )
        running.stop(['chassis'])
        running.stop()


def live_nodes(
    vehicle: VehicleParams,
    log_dir: Path,
    *,
    speed: float,
    duration: float,
    bag: Path | None,
    graph: GraphOptions,
    recording: Recording,
) -> list[NodeSpec]:
    """The live graph (no player) from ``speed`` [m/s] for ``duration`` sim seconds (0: until
    stopped), its vehicle as a params file in ``log_dir``, a recorder into ``bag`` unless None
    (the launch file's too).

    Args:
        vehicle: The vehicle.
        log_dir: Where the vehicle file goes.
        speed: Start speed [m/s].
        duration: Sim seconds to run (0: until stopped).
        bag: Bag directory (None: no recorder).
        graph: Pacing, timeout and Foxglove bridge options.
        recording: Recorder options.

    Returns:
        The nodes of the live graph (the Foxglove bridge first, if any)."""
    params = write_params_file(vehicle, log_dir / 'vehicle.yaml')
    chassis = {
        'dt': LIVE_DT_S,
        'duration': float(duration),
        'rate': float(graph.rate),
        'use_player': False,
        'timeout': float(graph.timeout),
        'initial_u': float(speed),
        # into its log: for the launcher's watch, and a failed run tells whether it stepped
        'report_progress': True,
        'recorder_window': RECORDER_WINDOW if bag is not None else 0,
    }
    recorder = None
    if bag is not None:
        recorder = {**recording.parameters(bag), 'vehicle': str(params.resolve())}
    run_id = None if graph.split is None else graph.split.run_id
    nodes = graph_nodes(params, chassis, None, recorder=recorder, run_id=run_id)
    return with_bridge(graph.foxglove, with_cmd_vel(nodes, LIVE_DT_S) if graph.cmd_vel else nodes)
