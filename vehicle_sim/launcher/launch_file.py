"""The library side of ``launch/vehicle_sim.launch.py``: the nodes ``vehicle-sim run`` (a
scenario) or ``vehicle-sim live`` (none) starts, for the launch file's arguments. The file only
turns them into ``launch_ros`` actions, so the two cannot drift apart."""

from __future__ import annotations

import os
import re
import shlex
import shutil
from collections.abc import Mapping
from pathlib import Path

from ..bag.output import prepare_bag_parent, refuse_existing_bag
from ..graph.process import LAUNCHER_PID_ENV
from ..params import load_vehicle
from ..scenario import load_scenario
from .environment import ros_environment
from .logs import log_dir_for
from .nodes import NodeSpec
from .run import SyncControl, scenario_nodes
from .sessions import LIVE_VEHICLE, GraphOptions, Recording, live_nodes


def launch_graph(
    scenario: str, vehicle: str, *, rate: float, bag: str, initial_u: float, run_id: str
) -> list[NodeSpec]:
    """The graph of one launch: ``scenario`` a name or file ('': live mode, from
    ``initial_u`` [m/s] until stopped), ``vehicle`` a preset or params file ('': the scenario's
    own, or LIVE_VEHICLE), paced by ``rate``, recording into ``bag`` unless ''; every node
    carries ``run_id`` ('': a fresh one, as for ``vehicle-sim run``). The scenario's
    controllers are hosted in the chassis.

    Args:
        scenario: Scenario name or file ('': live).
        vehicle: Preset or params file ('': the scenario's own, or LIVE_VEHICLE).
        rate: Pacing (0: as fast as possible, 1: real time).
        bag: Bag directory ('': no recording).
        initial_u: Live mode's start speed [m/s].
        run_id: The nodes' run id ('': a fresh one).

    Returns:
        The nodes to launch."""
    into = Path(bag).resolve() if bag else None
    if into is not None:
        refuse_existing_bag(into, 'choose another bag:=')
    loaded = load_scenario(scenario) if scenario else None
    params = (
        loaded.load_vehicle(vehicle or None) if loaded else load_vehicle(vehicle or LIVE_VEHICLE)
    )
    if into is not None:
        prepare_bag_parent(into)
    log_dir = log_dir_for(loaded.name if loaded else 'live', into)
    options = GraphOptions(rate=rate)
    if loaded is None:
        nodes = live_nodes(
            params,
            log_dir,
            speed=initial_u,
            duration=0.0,
            bag=into,
            graph=options,
            recording=Recording(),
        )
    else:
        nodes = scenario_nodes(
            loaded,
            params,
            log_dir,
            rate=rate,
            timeout=options.timeout,
            bag=into,
            overwrite=False,
            recording=None,
            sync=SyncControl().with_scenario(loaded),
        )
    if run_id:
        for node in nodes:
            node.parameters['run_id'] = run_id
    return nodes


def launch_environment() -> dict[str, str]:
    """What the launch adds to its nodes' environment: the one ``vehicle-sim run`` gives them
    (loopback discovery, a free ROS domain, the graph's Fast DDS profile, each unless the
    launching shell set it)."""
    return {key: value for key, value in ros_environment().items() if os.environ.get(key) != value}


def node_start(
    executable: str, configurations: Mapping[str, str]
) -> tuple[str | None, dict[str, str]]:
    """How the launch starts node ``executable`` as ``vehicle-sim run`` does: (its prefix,
    what it adds to its environment).

    ``vehicle-sim run`` starts each node in a session of its own (``start_new_session``);
    ``launch`` starts them all in its own, the terminal's. With the kernel's CFS autogroup (on
    by default on Linux desktops and servers) a session is one scheduling group, so all the
    graph's processes then share the CPU time of one process against every other session's:
    on a busy machine the lockstep graph stepped 1.9-2.6 times slower (docs/BENCHMARKS.md).
    The prefix is ``setsid`` (a launch child leads no process group, so it runs the node in
    place: the same pid, which launch signals); the launcher's pid makes the node stop when
    ``ros2 launch`` dies, as it stops with ``vehicle-sim run`` (it no longer gets the
    terminal's hang-up). A node a user's ``--launch-prefix`` applies to (``launch-prefix``,
    filtered by ``launch-prefix-filter``, in ``configurations``) is left to launch: (None,
    {}); so is every node where there is no ``setsid``.

    Args:
        executable: The node's executable (its launch ``cmd[0]``'s base name).
        configurations: The launch configurations.

    Returns:
        The prefix (None: launch's own) and the environment the node gets in addition."""
    prefix = configurations.get('launch-prefix', '')
    if prefix and re.match(configurations.get('launch-prefix-filter', ''), executable):
        return None, {}
    setsid = shutil.which('setsid')
    if setsid is None:
        return None, {}
    return f'{shlex.quote(setsid)} --wait', {LAUNCHER_PID_ENV: str(os.getpid())}
