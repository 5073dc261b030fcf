"""Node parameters: an integer is accepted for a float, real type errors are ``error:`` lines.

Also ``extends: <preset>`` in a params file read by a node (``ros2 run ... --params-file``).
"""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from vehicle_sim.errors import ParameterError
from vehicle_sim.graph import topics
from vehicle_sim.graph.qos import GRAPH_QOS
from vehicle_sim.nodes import chassis_config
from vehicle_sim.nodes.ros_params import declare, declare_vehicle
from vehicle_sim.params import load_vehicle

from .graph_helpers import DEADLINE_S, Probe, fresh_domain_id, reap, ros_env

pytestmark = pytest.mark.graph

FLOATS = sorted(
    name for name, (default, _) in chassis_config.NODE_PARAMS.items() if type(default) is float
)


def node_with(context: Context, **overrides: object) -> Node:
    params = [Parameter(name, value=value) for name, value in overrides.items()]
    return rclpy.create_node('chassis', context=context, parameter_overrides=params)


def test_integers_are_taken_for_every_float_parameter(context: Context) -> None:
    assert {'rate', 'duration', 'dt', 'max_drive_torque'} <= set(FLOATS)
    node = node_with(context, **{name: 3 for name in FLOATS})
    try:
        values = declare(node, chassis_config.NODE_PARAMS)
    finally:
        node.destroy_node()
    for name in FLOATS:
        assert values[name] == 3.0 and type(values[name]) is float, name


@pytest.mark.parametrize(
    ('name', 'value', 'allowed'),
    [('rate', 'fast', 'a number'), ('use_player', 1, 'true or false'),
     ('recorder_window', 2.5, 'an integer'), ('duration', True, 'a number')],
)  # fmt: skip
def test_wrong_types_are_parameter_errors(
    context: Context, name: str, value: object, allowed: str
) -> None:
    node = node_with(context, **{name: value})
    try:
        with pytest.raises(ParameterError) as info:
            declare(node, chassis_config.NODE_PARAMS)
    finally:
        node.destroy_node()
    assert str(info.value) == f'parameter {name} = {value!r}: must be {allowed}'


def test_a_node_reads_extends_from_its_params_file(context: Context) -> None:
    node = node_with(context, **{'extends': 'handling_vehicle1', 'chassis.mass': 1200})
    try:
        vehicle = declare_vehicle(node, ('chassis.',))
    finally:
        node.destroy_node()
    assert vehicle.chassis == load_vehicle('handling_vehicle1', {'chassis.mass': 1200.0}).chassis


def test_extends_must_name_a_preset(context: Context) -> None:
    node = node_with(context, extends='no_such_car')
    try:
        with pytest.raises(ParameterError, match="extends = 'no_such_car': must name a shipped"):
            declare_vehicle(node, ('chassis.',))
    finally:
        node.destroy_node()


def run_chassis(repo_root: Path, *args: str) -> tuple[int, str]:
    proc = subprocess.run(
        [sys.executable, '-m', 'vehicle_sim.nodes.chassis', '--ros-args',
         '--params-file', 'vehicle_sim/presets/ex4_car.yaml', *args],
        env=ros_env(fresh_domain_id()), cwd=repo_root, capture_output=True, text=True,
        timeout=DEADLINE_S,
    )  # fmt: skip
    return proc.returncode, proc.stderr


@pytest.mark.parametrize(
    ('args', 'line'),
    [
        # an integer is taken as the float: the range check is what refuses dt = 1 s
        (['-p', 'dt:=1'], 'error: chassis: parameter dt = 1.0: must be in [1e-5, 0.01] s'),
        (['-p', 'rate:=fast'], "error: chassis: parameter rate = 'fast': must be a number"),
    ],
)
def test_chassis_command_line(repo_root: Path, args: list[str], line: str) -> None:
    code, err = run_chassis(repo_root, *args)
    assert code == 2, err
    assert line in err.splitlines()
    assert 'Traceback' not in err


def test_recorder_takes_an_integer_max_bag_duration(repo_root: Path, tmp_path: Path) -> None:
    domain = fresh_domain_id()
    probe = Probe('duration_probe', domain)
    proc = subprocess.Popen(
        [sys.executable, '-m', 'vehicle_sim.recorder.node', '--ros-args',
         '-p', f'output:={tmp_path / "bag"}', '-p', 'max_bag_duration:=5'],
        env=ros_env(domain), cwd=repo_root, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    try:
        pub = probe.node.create_publisher(Clock, topics.CLOCK, GRAPH_QOS)
        probe.spin_until(
            lambda: pub.get_subscription_count() > 0, 'the recorder subscribing', {'rec': proc}
        )
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=DEADLINE_S)
        assert proc.returncode == 0, err
        assert (tmp_path / 'bag' / 'metadata.yaml').is_file()
    finally:
        reap(proc)
        probe.close()
