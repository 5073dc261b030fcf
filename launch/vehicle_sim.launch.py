"""ROS 2 launch file: the same graph as `vehicle-sim run` / `vehicle-sim live`.

For users who have `ros2 launch`: its nodes and their parameters are the ones `vehicle-sim run`
or `vehicle-sim live` starts (:func:`vehicle_sim.launcher.launch_file.launch_graph`), turned
into `launch_ros` actions here (`launch` is not installable on the development machines, so
the tests run this file against stand-ins).

    ros2 launch vehicle_sim vehicle_sim.launch.py scenario:=ex4_step_steer_small
    ros2 launch vehicle_sim vehicle_sim.launch.py          # live mode, real time

As with `vehicle-sim run`, discovery stays on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE =
LOCALHOST) and the nodes get a free ROS_DOMAIN_ID, logged at the start, unless the shell sets
them. Each node runs in a session of its own, as `vehicle-sim run` starts them (on Linux the
graph in the terminal's session, one CFS autogroup, stepped 1.9-2.6 times slower on a busy
machine: :func:`vehicle_sim.launcher.launch_file.node_start`). The launch shuts down when the
chassis exits (after its run's end, which the other nodes exit on too, the recorder after
finalizing its bag).

The vehicle is the scenario's own (with its overrides) unless `vehicle:=` names a preset or
params file; a closed-loop scenario's `controllers:` are hosted in the chassis process, so
`scenario:=iso3888_double_lane_change` gives `simulate`'s numbers here too.
"""

import os

from launch import LaunchContext, LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    LogInfo,
    OpaqueFunction,
    RegisterEventHandler,
)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from vehicle_sim.graph.domain import discovery_text
from vehicle_sim.launcher.launch_file import launch_environment, launch_graph, node_start
from vehicle_sim.launcher.sessions import LIVE_VEHICLE

ARGUMENTS = {  # name: (default, description)
    'scenario': ('', 'scenario name or path; empty = live mode'),
    'vehicle': (
        '',
        f"vehicle preset or params file; empty = the scenario's own (live: {LIVE_VEHICLE})",
    ),
    'rate': ('1.0', 'pacing: 0 = as fast as possible, 1 = real time'),
    'initial_u': ('20.0', 'live mode: initial speed [m/s]'),
    'bag': ('', 'record into this bag dir; empty = no recording'),
    'run_id': ('', 'identity of this run (every node carries it); empty = a fresh one'),
}


def graph(context: LaunchContext, *args: object, **kwargs: object) -> list[object]:
    """The graph's nodes, and the launch's end when the chassis exits (its run over, or
    failed; the other nodes exit on its run's end too, the recorder after finalizing)."""
    value = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
    env = launch_environment()  # first: an invalid ROS_DOMAIN_ID is refused before any file
    specs = launch_graph(
        value['scenario'], value['vehicle'], rate=float(value['rate']), bag=value['bag'],
        initial_u=float(value['initial_u']), run_id=value['run_id'],
    )  # fmt: skip
    nodes = {}
    for spec in specs:  # each in a session of its own, as `vehicle-sim run` starts them
        prefix, own = node_start(spec.executable, context.launch_configurations)
        nodes[spec.name] = Node(
            package='vehicle_sim', executable=spec.executable, name=spec.name,
            parameters=[spec.parameters.pop('__params_file'), spec.parameters],
            exec_name=spec.executable, additional_env={**env, **own}, prefix=prefix,
        )  # fmt: skip
    where = {**os.environ, **env}
    end = EmitEvent(event=Shutdown(reason='chassis exited'))
    return [
        LogInfo(msg=f'vehicle_sim: {discovery_text(where)}'),
        *nodes.values(),
        RegisterEventHandler(OnProcessExit(target_action=nodes['chassis'], on_exit=[end])),
    ]


def generate_launch_description() -> LaunchDescription:
    """The launch arguments, then the graph they describe."""
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text)
          for name, (default, text) in ARGUMENTS.items()),
        OpaqueFunction(function=graph),
    ])  # fmt: skip
