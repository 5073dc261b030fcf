"""Run a scenario through the live ROS 2 node graph (a process per node; the scenario's
controllers hosted in the chassis), recording a bag: the library side of ``vehicle-sim run``
and ``vehicle-sim report --engine graph``."""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..control.timing import DEFAULT_PERIOD
from ..errors import ScenarioError
from ..params import VehicleParams
from ..scenario import Scenario, load_scenario
from .defaults import DEFAULT_RECORDER
from .environment import run_environment
from .hosts import Split, require_domain, split_graph
from .leftovers import prepare_bag, said_kept, unless_recorded
from .logs import log_dir_for
from .nodes import NodeSpec, graph_nodes, write_params_file
from .processes import Graph
from .signals import Interrupted, StopSignals
from .watch import Watch, last_progress

RECORDER_WINDOW = 200  # steps the chassis may run ahead of the recorder (< QoS depth)


class Progress:
    """A progress line on stderr for runs longer than a couple of seconds.

    On a terminal it redraws one bar; otherwise it prints a line every 10 % of the run.
    """

    def __init__(self, total_s: float, *, enabled: bool) -> None:
        self.total_s, self.enabled = total_s, enabled
        self.tty = sys.stderr.isatty()
        self.start = time.monotonic()
        self.shown = False
        self.last_decile = -1

    def update(self, sim_s: float) -> None:
        """Show progress at sim time ``sim_s`` [s] (nothing in the first 2 s of wall time)."""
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
        """End the redrawn bar's line, if one was shown."""
        if self.shown:
            print(file=sys.stderr)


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


@dataclass(frozen=True)
class SyncControl:
    """External synchronous controllers the chassis waits for (README "Synchronous
    controllers"): their node names, the control period and delay [steps; delay 0: = period];
    None: not given (10 and 0, or a scenario's own when it lists controllers)."""

    names: tuple[str, ...] = ()
    period: int | None = None
    delay: int | None = None

    def parameters(self) -> dict[str, object]:
        """The chassis parameters (none without controllers: the step loop as ever)."""
        if not self.names:
            return {}
        return {
            'sync_controllers': list(self.names),
            'control_period': int(self.period or DEFAULT_PERIOD),
            'control_delay': int(self.delay or 0),
        }

    def with_scenario(self, scenario: Scenario) -> SyncControl:
        """The controllers of a run of ``scenario``: its ``controllers:`` (started with the
        graph, in their listed order) and then these; the scenario's period and delay, which a
        different period or delay given here contradicts (ScenarioError)."""
        if not scenario.controllers:
            return self
        timing = scenario.control
        delay = None if self.delay is None else self.delay or timing.period  # 0: the period
        asked = {'period': (self.period, timing.period), 'delay': (delay, timing.steps_of_delay)}
        for what, (given, own) in asked.items():
            if given is not None and given != own:
                raise ScenarioError(
                    f'{scenario.source}: control_{what} = {own} (the scenario starts '
                    f'controllers), but the run asks for a control {what} of {given} steps; '
                    f'leave --control-{what} out'
                )
        names = tuple(spec.name for spec in scenario.controllers)
        twice = sorted(set(names) & set(self.names))
        if twice:
            raise ScenarioError(
                f'{scenario.source}: controller {twice[0]!r} is started with the graph; '
                'an external --sync-controller needs another node name'
            )
        return SyncControl(names + self.names, timing.period, timing.delay or 0)


def loop_summary(log: Path) -> tuple[int, float]:
    """(steps, loop wall seconds) from the chassis' final ``summary`` stdout line."""
    for line in reversed(log.read_text(errors='replace').splitlines()):
        if line.startswith('summary '):
            fields = dict(part.split('=', 1) for part in line.split()[1:])
            return int(fields['steps']), float(fields['wall'])
    return 0, float('nan')


def run_graph(
    scenario_ref: str,
    *,
    vehicle_ref: str | None = None,
    rate: float = 0.0,
    bag: Path | None = None,
    overwrite: bool = False,
    timeout: float = 5.0,
    network: bool = False,
    progress: bool = False,
    recording: dict[str, object] | None = None,
    sync: SyncControl = SyncControl(),
    controller_processes: bool = False,
    on_start: Callable[[Mapping[str, str]], None] | None = None,
    recorder: str = DEFAULT_RECORDER,
    split: Split | None = None,
) -> GraphRun:
    """Run a scenario through the graph; the external controllers of ``sync`` must join its
    ROS_DOMAIN_ID. SIGINT, SIGTERM and SIGHUP stop it cleanly (the recorder finalizes the bag),
    then raise :class:`Interrupted`; the node logs stay in ``GraphRun.log_dir``.

    Args:
        scenario_ref: Shipped scenario name or scenario file.
        vehicle_ref: Preset or params file instead of the scenario's vehicle.
        rate: Pacing (0: as fast as possible, 1: real time).
        bag: Bag directory (None: no recording).
        overwrite: Replace an existing bag.
        timeout: Seconds a node may take to answer a step.
        network: Let DDS discovery leave this machine.
        progress: Show a progress line on stderr.
        recording: The recorder's parameters.
        sync: External synchronous controllers.
        controller_processes: A process per scenario controller (else hosted in the chassis).
        on_start: Called with the nodes' environment (their ROS_DOMAIN_ID) before they start.
        recorder: ``hosted``, ``piped`` or ``process`` (``RECORDERS``: where it runs).
        split: Only these nodes of the graph run here (:mod:`.hosts`; None: all).

    Returns:
        The timing, teardown problems and log directory.

    Raises:
        ScenarioError: The bag exists (without ``overwrite``) or the scenario does not load.
        ParameterError: ``ROS_DOMAIN_ID`` is invalid (before anything starts).
        Interrupted: A stop signal ended the run."""
    local_bag = bag if split is None or split.recorder else None  # the bag of this side
    scenario = _graph_scenario(scenario_ref, local_bag, overwrite=overwrite)
    vehicle, external = scenario.load_vehicle(vehicle_ref), sync.names
    sync = sync.with_scenario(scenario)
    with _environment(network=network, split=split) as env:  # before any file is made
        new_bag, log_dir = prepare_bag(local_bag), log_dir_for(scenario.name, local_bag)
        nodes = _side_nodes(
            scenario, vehicle, log_dir, env, split=split, bags=(bag, new_bag), rate=rate,
            timeout=timeout, overwrite=overwrite, recording=recording, sync=sync,
            controller_processes=controller_processes, recorder=recorder)  # fmt: skip
        _announce(external, env, on_start)
        watch = Watch(timeout, step_wall_s=scenario.dt / rate if rate > 0 else 0.0)
        kept = said_kept(local_bag, scenario.name, log_dir)
        with kept, unless_recorded(new_bag, scenario.name, log_dir):
            return _play(nodes, env, log_dir, scenario.duration, progress=progress, watch=watch,
                         main=None if split and not split.chassis else 'chassis')  # fmt: skip


def _side_nodes(
    scenario: Scenario,
    vehicle: VehicleParams,
    log_dir: Path,
    env: Mapping[str, str],
    *,
    split: Split | None,
    bags: tuple[Path | None, Path | None],
    controller_processes: bool,
    recorder: str,
    **options: Any,
) -> list[NodeSpec]:
    """The nodes this side starts: :func:`scenario_nodes` (``options`` its own), or with
    ``split`` this side's part of it (:func:`.hosts.split_graph`); ``bags``: the run's bag and
    the bag directory this run made; ``recorder``: where the recorder runs (``hosted`` and
    ``piped`` need the chassis and the recorder here, else it is a process)."""
    bag, new_bag = bags
    with_chassis = split is None or split.chassis_recorder
    nodes = scenario_nodes(
        scenario, vehicle, log_dir, bag=bag, controller_processes=controller_processes,
        hosted_recorder=recorder == 'hosted' and with_chassis,
        piped_recorder=recorder == 'piped' and with_chassis,
        run_id=None if split is None else split.run_id, **options,
    )  # fmt: skip
    if split is None:
        return nodes
    return split_graph(nodes, split, scenario=scenario, vehicle=vehicle, env=env,
                       log_dir=log_dir, recorded=bag is not None, new_bag=new_bag,
                       controller_processes=controller_processes)  # fmt: skip


def _environment(
    *, network: bool, split: Split | None
) -> contextlib.AbstractContextManager[dict[str, str]]:
    """The nodes' environment for the run (:func:`.environment.run_environment`: a domain it
    reserved is given back when the run ends); a split graph's needs its ROS_DOMAIN_ID given
    (:func:`.hosts.require_domain`)."""
    if split is not None:
        require_domain()
    return run_environment(network=network)


def _play(
    nodes: list[NodeSpec],
    env: Mapping[str, str],
    log_dir: Path,
    duration: float,
    *,
    progress: bool,
    watch: Watch,
    main: str | None = 'chassis',
) -> GraphRun:
    """Start the nodes, wait for the chassis to finish the run of ``duration`` sim seconds (a
    progress bar with ``progress``; ``watch`` fails a stopped or stuck node) and stop them;
    Interrupted on a stop signal. ``main`` None (a side without the chassis): wait for every
    node to end (they do when the chassis announces the run's end)."""
    bar = Progress(duration, enabled=progress and main is not None)
    start = time.monotonic()
    with StopSignals() as signals, Graph(nodes, env, log_dir, echo=sys.stderr) as graph:

        def tick() -> None:
            sim = last_progress(log_dir / 'chassis.stdout') if main is not None else None
            bar.update(sim or 0.0)
            watch.check(graph.procs, sim)

        graph.start()
        try:
            for name in [main] if main is not None else list(graph.procs):
                graph.wait(name, on_tick=tick, stop=signals)
        finally:
            bar.done()
        wall = time.monotonic() - start
        codes = graph.stop()
        if signals.signum is not None:
            # Stopped early: what the nodes reported on the way out is secondary.
            for problem in teardown_problems(graph, codes, raise_recorder=False):
                print(f'warning: {problem}', file=sys.stderr)
            raise Interrupted(signals.signum, log_dir)
        teardown = teardown_problems(graph, codes)
        steps, loop = loop_summary(log_dir / 'chassis.stdout') if main else (0, float('nan'))
    return GraphRun(duration, wall, loop, steps, teardown, log_dir)


def _announce(
    external: tuple[str, ...],
    env: Mapping[str, str],
    on_start: Callable[[Mapping[str, str]], None] | None = None,
) -> None:
    """Call ``on_start`` with the nodes' environment; tell the user which domain the external
    controllers ``external`` must join."""
    if on_start is not None:
        on_start(env)
    if external:
        print(
            f'waiting for the synchronous controller(s) {", ".join(external)} in '
            f'ROS_DOMAIN_ID={env["ROS_DOMAIN_ID"]}',
            file=sys.stderr,
            flush=True,
        )


def _graph_scenario(scenario_ref: str, bag: Path | None, *, overwrite: bool) -> Scenario:
    """The scenario, if the graph can run it into ``bag`` (ScenarioError if not)."""
    scenario = load_scenario(scenario_ref)
    if bag is not None and bag.exists() and not overwrite:
        raise ScenarioError(f'{bag}: bag directory exists; choose another --bag or --overwrite')
    return scenario


def scenario_nodes(
    scenario: Scenario,
    vehicle: VehicleParams,
    log_dir: Path,
    *,
    rate: float,
    timeout: float,
    bag: Path | None,
    overwrite: bool,
    recording: dict[str, object] | None,
    sync: SyncControl,
    controller_processes: bool = False,
    hosted_recorder: bool = False,
    piped_recorder: bool = False,
    run_id: str | None = None,
) -> list[NodeSpec]:
    """The graph of a scenario run (the launch file's too): chassis, tyres, player, the
    scenario's controllers and a recorder.

    Args:
        scenario: The scenario.
        vehicle: Its resolved vehicle.
        log_dir: Where the nodes' logs and the vehicle's params file go.
        rate: Pacing (0: as fast as possible, 1: real time).
        timeout: Seconds a node may take to answer a step.
        bag: Bag directory (None: no recorder).
        overwrite: Replace an existing bag.
        recording: The recorder's parameters.
        sync: External synchronous controllers.
        controller_processes: A process per scenario controller.
        hosted_recorder: The recorder in the chassis' process.
        piped_recorder: The recorder a process the chassis feeds through a pipe.
        run_id: The run's id (None: a fresh one).

    Returns:
        The nodes of the run."""
    params = write_params_file(vehicle, log_dir / 'vehicle.yaml')
    chassis = {
        'dt': scenario.dt, 'duration': scenario.duration, 'rate': float(rate), 'use_player': True,
        'timeout': float(timeout), 'initial_u': scenario.initial_u,
        'initial_v': scenario.initial_v, 'initial_r': scenario.initial_r, 'report_progress': True,
        'recorder_window': RECORDER_WINDOW if bag is not None else 0,
        **sync.parameters(),
    }  # fmt: skip
    scenario_file = str(Path(scenario.source).resolve())
    recorder = None
    if bag is not None:
        recorder = {
            'output': str(bag.resolve()), 'overwrite': overwrite, **(recording or {}),
            'scenario': scenario_file, 'vehicle': str(params.resolve()),
        }  # fmt: skip
    controllers = [spec.name for spec in scenario.controllers]
    if controllers and not controller_processes:
        chassis['controllers_scenario'] = scenario_file
        controllers = []
    return graph_nodes(params, chassis, scenario_file, recorder=recorder, run_id=run_id,
                       controllers=controllers, hosted_recorder=hosted_recorder,
                       piped_recorder=piped_recorder)  # fmt: skip


def teardown_problems(
    graph: Graph, codes: Mapping[str, int | None], *, raise_recorder: bool = True
) -> tuple[str, ...]:
    """What went wrong stopping the nodes after the chassis finished a run.

    The recorder failing then is a LaunchError (its bag may be incomplete) unless not
    ``raise_recorder``; a tyre or the player failing is only reported, as the run's results are
    complete.

    Args:
        graph: The stopped graph.
        codes: Exit code of each node (None: killed).
        raise_recorder: Raise on a failed recorder.

    Returns:
        One sentence per node that failed.

    Raises:
        LaunchError: The recorder failed, with ``raise_recorder``."""
    problems = []
    for name, code in codes.items():
        if code in (0, None) or name == 'chassis':
            continue
        if name == 'recorder' and raise_recorder:
            raise graph.failure(name, code)
        problems.append(f'{graph.failure(name, code)} (after the run was complete)')
    return tuple(problems)
