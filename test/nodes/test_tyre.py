"""Tyre node: its model parameter takes every registered tyre model, and nothing else."""

from __future__ import annotations

import pytest
from physics.constant_tyre import NAME, ConstantTyre, constant_model  # noqa: F401
from rclpy.context import Context
from rclpy.parameter import Parameter

from vehicle_sim.errors import ParameterError
from vehicle_sim.nodes.tyre import TyreNode

pytestmark = pytest.mark.graph


def tyre_node(context: Context, **overrides: object) -> TyreNode:
    params = [Parameter(name, value=value) for name, value in overrides.items()]
    return TyreNode(context=context, parameter_overrides=params)


@pytest.mark.usefixtures('constant_model')
def test_the_node_takes_a_registered_model(context: Context) -> None:
    node = tyre_node(context, extends='ex4_car', wheel='rear', model=NAME)
    try:
        assert isinstance(node.axle.tyre, ConstantTyre)
        assert node.get_parameter(f'rear_tyre.{NAME}.stiffness').value == 50000.0
    finally:
        node.inbox.close()
        node.destroy_node()


def test_the_node_refuses_an_unregistered_model(context: Context) -> None:
    with pytest.raises(ParameterError) as info:
        tyre_node(context, extends='ex4_car', model=NAME)
    assert str(info.value) == (
        f'parameter model = \'{NAME}\': must be "" or one of brush, magic_formula, linear'
    )
