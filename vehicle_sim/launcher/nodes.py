"""The graph's node list: which nodes, their parameters, and the command line of each."""

from __future__ import annotations

import itertools
import os
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..params import VehicleParams, param_specs

NODE_MODULES = {
    'chassis': 'vehicle_sim.nodes.chassis',
    'chassis_recording': 'vehicle_sim.recorder.hosted',  # the chassis hosting the recorder
    'chassis_piped': 'vehicle_sim.recorder.piped',  # the chassis feeding its recorder process
    'tyre': 'vehicle_sim.nodes.tyre',
    'player': 'scenario_player.player_node',
    'recorder': 'vehicle_sim.recorder.node',
    'controller': 'vehicle_sim.nodes.controller',  # a scenario's controller, named like its entry
    'cmd_vel': 'vehicle_sim.nodes.cmd_vel',
    'foxglove_bridge': 'vehicle_sim.foxglove_bridge.node',  # live --foxglove
    'run_topic': 'vehicle_sim.launcher.run_topic',  # --nodes: the chassis' side's description
}


@dataclass
class NodeSpec:
    """One node process of the graph: its name, what it runs and its ROS parameters."""

    name: str  # ROS node name (and the label in reports)
    executable: str  # key of NODE_MODULES
    parameters: dict[str, Any] = field(default_factory=dict)


def write_params_file(vehicle: VehicleParams, path: Path) -> Path:
    """The vehicle as a ROS params file (``/**: ros__parameters:``) every node loads."""
    tree: dict[str, Any] = {}
    for spec in param_specs(vehicle):
        node = tree
        *parents, leaf = spec.name.split('.')
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = spec.default
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': tree}}, sort_keys=False))
    return path


_RUNS = itertools.count()


def graph_nodes(
    vehicle_file: Path,
    chassis: Mapping[str, Any],
    scenario: str | None,
    *,
    tyre_models: Mapping[str, str] | None = None,
    recorder: Mapping[str, Any] | None = None,
    run_id: str | None = None,
    controllers: Sequence[str] = (),
    hosted_recorder: bool = False,
    piped_recorder: bool = False,
) -> list[NodeSpec]:
    """The node list of one graph (the launch file mirrors this); every node gets ``run_id``
    (default: a fresh one, ``vsim-<pid>-<n>``). ``controllers``: the node names of the
    ``scenario``'s controllers (each runs its entry of the scenario file).

    Args:
        vehicle_file: The vehicle's params file.
        chassis: The chassis node's parameters.
        scenario: Scenario file of the player (None: no player, live).
        tyre_models: Tyre node parameters by wheel (None: from the vehicle file).
        recorder: The recorder's parameters (None: no recorder).
        run_id: The run id (None: a fresh one).
        controllers: Node names of the scenario's controller processes.
        hosted_recorder: Host the recorder in the chassis' process (its parameters in
            ``recorder.yaml`` beside ``vehicle_file``), not as a process of its own.
        piped_recorder: The chassis starts the recorder and feeds it through a pipe (as hosted).

    Returns:
        The nodes, each with its parameters."""
    if run_id is None:
        run_id = f'vsim-{os.getpid()}-{next(_RUNS)}'
    nodes = []
    recording = None
    if recorder is not None:
        recording = {'expect_per_step_topics': True, 'commands_from_chassis': True, **recorder}
        if not (hosted_recorder or piped_recorder):
            nodes.append(NodeSpec('recorder', 'recorder', recording))
    for wheel in ('front', 'rear'):
        tyre: dict[str, Any] = {'wheel': wheel}
        if tyre_models and tyre_models.get(wheel):
            tyre['model'] = tyre_models[wheel]
        nodes.append(NodeSpec(f'{wheel}_tyre', 'tyre', tyre))
    if scenario is not None:
        nodes.append(NodeSpec('player', 'player', {'scenario': scenario}))
        # A controller reads no clock: without sim time the chassis' /clock has no reader there.
        control = {'scenario': scenario, 'use_sim_time': False}
        nodes += [NodeSpec(name, 'controller', dict(control)) for name in controllers]
    if recording is not None and (hosted_recorder or piped_recorder):
        nodes.append(
            _recording_chassis(chassis, recording, run_id, vehicle_file, piped=piped_recorder)
        )
    else:
        nodes.append(NodeSpec('chassis', 'chassis', dict(chassis)))
    for node in nodes:
        node.parameters['run_id'] = run_id
        node.parameters.setdefault('use_sim_time', True)
        node.parameters.setdefault('__params_file', str(vehicle_file))
    return nodes


def _recording_chassis(
    chassis: Mapping[str, Any],
    recording: Mapping[str, Any],
    run_id: str,
    vehicle_file: Path,
    *,
    piped: bool,
) -> NodeSpec:
    """The chassis hosting the recorder (or feeding its own recorder process, ``piped``), the
    recorder's parameters in ``recorder.yaml`` beside ``vehicle_file``."""
    # No sim time: the recorder's /clock reader would cost the chassis a delivery.
    recording = {**recording, 'run_id': run_id, 'use_sim_time': False}
    path = vehicle_file.parent / 'recorder.yaml'
    path.write_text(yaml.safe_dump(recording, sort_keys=False))
    executable = 'chassis_piped' if piped else 'chassis_recording'
    return NodeSpec('chassis', executable, {**chassis, 'recorder_params': str(path)})


def _ros_value(value: Any) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(_ros_value(v) for v in value) + ']'
    if isinstance(value, str):
        return "'" + value + "'" if value == '' or value[0].isdigit() else value
    return str(value)


def command_line(node: NodeSpec) -> list[str]:
    """argv of one node: ``python -m <module> --ros-args ...``."""
    argv = [
        sys.executable,
        '-m',
        NODE_MODULES[node.executable],
        '--ros-args',
        '-r',
        f'__node:={node.name}',
    ]
    for key, value in node.parameters.items():
        if key == '__params_file':
            argv += ['--params-file', str(value)]
        else:
            argv += ['-p', f'{key}:={_ros_value(value)}']
    return argv
