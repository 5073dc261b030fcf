"""ROS 2 launch file: the same graph as `vehicle-sim run` / `vehicle-sim live`.

A plain mirror of :func:`vehicle_sim.launcher.graph_nodes` for users who have `ros2 launch`
(`launch` is not installable on the development machines, so this file is not exercised by the
tests; keep its node list and parameters in step with vehicle_sim/launcher/nodes.py).

    ros2 launch vehicle_sim vehicle_sim.launch.py scenario:=ex4_step_steer_small
    ros2 launch vehicle_sim vehicle_sim.launch.py          # live mode, real time

Set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (and a ROS_DOMAIN_ID of your own) in the shell first
unless you mean to share the graph with other machines. The launch shuts down when the chassis
exits (after its run's end, which the other nodes exit on too, the recorder after finalizing
its bag).

In a scenario run the chassis' parameters come from the scenario file, as `vehicle-sim run` sets
them (:func:`vehicle_sim.launcher.run.scenario_chassis`): its dt, duration and initial state,
and its `controllers:` hosted in the chassis process, so a closed-loop scenario such as
`iso3888_double_lane_change` gives `simulate`'s numbers here too.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchContext, LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    OpaqueFunction,
    RegisterEventHandler,
)
from launch.conditions import IfCondition
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

from vehicle_sim.launcher.run import RECORDER_WINDOW, SyncControl, scenario_chassis
from vehicle_sim.scenario import load_scenario


def chassis(context: LaunchContext, *args: object, **kwargs: object) -> list[object]:
    """The chassis, and the launch's end when it exits (its run over, or failed). In a scenario
    run its parameters come from the scenario file; in live mode it runs until stopped."""
    name, rate, bag, speed = (
        LaunchConfiguration(arg).perform(context)
        for arg in ('scenario', 'rate', 'bag', 'initial_u')
    )
    if name:
        scenario = load_scenario(name)
        sync = SyncControl().with_scenario(scenario)
        params = scenario_chassis(scenario, sync, rate=float(rate), recording=bag != '')
    else:
        params = {
            'use_player': False, 'duration': 0.0, 'rate': float(rate), 'initial_u': float(speed),
            'recorder_window': RECORDER_WINDOW if bag else 0,
        }  # fmt: skip
    common = {'use_sim_time': True, 'run_id': LaunchConfiguration('run_id')}
    node = Node(
        package='vehicle_sim',
        executable='chassis',
        name='chassis',
        parameters=[LaunchConfiguration('vehicle'), common, params],
    )
    return [node, RegisterEventHandler(OnProcessExit(
        target_action=node, on_exit=[EmitEvent(event=Shutdown(reason='chassis exited'))],
    ))]  # fmt: skip


def generate_launch_description() -> LaunchDescription:
    """The graph's nodes with their parameters; the launch ends when the chassis exits."""
    share = get_package_share_directory('vehicle_sim')
    scenario = LaunchConfiguration('scenario')
    vehicle = LaunchConfiguration('vehicle')
    bag = LaunchConfiguration('bag')
    scenario_mode = PythonExpression(["'", scenario, "' != ''"])
    recording = PythonExpression(["'", bag, "' != ''"])
    run_id = LaunchConfiguration('run_id')
    common = [vehicle, {'use_sim_time': True, 'run_id': run_id}]

    nodes = [
        Node(
            package='vehicle_sim', executable='recorder', name='recorder',
            parameters=[{'use_sim_time': True, 'output': bag, 'expect_per_step_topics': True,
                         'commands_from_chassis': True, 'run_id': run_id,
                         'scenario': scenario, 'vehicle': vehicle}],
            condition=IfCondition(recording),
        ),
        Node(
            package='vehicle_sim', executable='tyre', name='front_tyre',
            parameters=[*common, {'wheel': 'front'}],
        ),
        Node(
            package='vehicle_sim', executable='tyre', name='rear_tyre',
            parameters=[*common, {'wheel': 'rear'}],
        ),
        Node(
            package='vehicle_sim', executable='player', name='player',
            parameters=[{'use_sim_time': True, 'scenario': scenario, 'run_id': run_id}],
            condition=IfCondition(scenario_mode),
        ),
    ]  # fmt: skip
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='',
                              description='scenario name or path; empty = live mode'),
        DeclareLaunchArgument('vehicle', default_value=os.path.join(share, 'config',
                                                                     'ex4_car.yaml'),
                              description='vehicle params file (--params-file format)'),
        DeclareLaunchArgument('rate', default_value='1.0',
                              description='pacing: 0 = as fast as possible, 1 = real time'),
        DeclareLaunchArgument('initial_u', default_value='20.0',
                              description='live mode: initial speed [m/s]'),
        DeclareLaunchArgument('bag', default_value='', description='record into this bag dir'),
        DeclareLaunchArgument('run_id', default_value='launch',
                              description='identity of this run (every node carries it)'),
        *nodes,
        OpaqueFunction(function=chassis),
    ])  # fmt: skip
