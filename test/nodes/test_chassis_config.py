"""The chassis' synchronous-control parameters: defaults and clear errors (the rest of the
chassis parameters: test_ros_params.py)."""

from __future__ import annotations

import pytest
import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter

from vehicle_sim.errors import ParameterError
from vehicle_sim.nodes.chassis_config import ChassisConfig, declare_config
from vehicle_sim.ros_names import MAX_NODE_NAME_LENGTH, NODE_NAME_RULE

pytestmark = pytest.mark.graph


def config_with(context: Context, **overrides: object) -> ChassisConfig:
    params = [Parameter(name, value=value) for name, value in overrides.items()]
    node = rclpy.create_node('chassis', context=context, parameter_overrides=params)
    try:
        return declare_config(node)
    finally:
        node.destroy_node()


def test_no_synchronous_control_by_default(context: Context) -> None:
    config = config_with(context)
    assert config.sync_controllers == ()
    assert (config.control_period, config.control_delay) == (10, 10)


def test_the_delay_defaults_to_the_period(context: Context) -> None:
    config = config_with(context, sync_controllers=['a', 'b_2'], control_period=4)
    assert config.sync_controllers == ('a', 'b_2')
    assert (config.control_period, config.control_delay) == (4, 4)


@pytest.mark.parametrize(
    ('name', 'value', 'allowed'),
    [
        ('control_period', 0, 'an integer in [1, 1000] steps'),
        ('control_period', 1001, 'an integer in [1, 1000] steps'),
        ('control_period', 2.5, 'an integer'),
        ('control_delay', -1, 'an integer in [1, 1000] steps (0: equal to control_period)'),
        ('sync_controllers', ['ok', '9lives'], f'ROS node names ({NODE_NAME_RULE})'),
        ('sync_controllers', ['ñandú'], f'ROS node names ({NODE_NAME_RULE})'),
        ('sync_controllers', ['x' * (MAX_NODE_NAME_LENGTH + 1)],
         f'ROS node names ({NODE_NAME_RULE})'),
        ('sync_controllers', ['a', 'a'], 'names listed once each'),
    ],
)  # fmt: skip
def test_bad_values_are_parameter_errors(
    context: Context, name: str, value: object, allowed: str
) -> None:
    with pytest.raises(ParameterError) as info:
        config_with(context, **{name: value})
    assert str(info.value) == f'parameter {name} = {value!r}: must be {allowed}'
