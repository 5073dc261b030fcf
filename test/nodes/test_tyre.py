"""Tyre node: its model parameter takes every registered tyre model, and nothing else; it
ends its run when its chassis leaves without announcing the end."""

from __future__ import annotations

import threading

import pytest
from physics.constant_tyre import NAME, ConstantTyre, constant_model  # noqa: F401
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Float64MultiArray

from vehicle_sim.errors import ParameterError
from vehicle_sim.graph import topics
from vehicle_sim.graph.qos import GRAPH_QOS
from vehicle_sim.nodes.lockstep import LockstepError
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


def test_a_chassis_leaving_without_the_end_ends_the_run_as_a_failure(context: Context) -> None:
    # On another host no launcher stops the tyre with its chassis: it outlived a chassis side
    # stopped by Ctrl-C (or killed), waiting for an announcement that never came.
    node = tyre_node(context, extends='ex4_car', wheel='rear', run_id='r1')
    chassis = Node('chassis', context=context)
    announcer = chassis.create_publisher(Float64MultiArray, topics.RUN_END, GRAPH_QOS)
    node.end.CHECK_S, node.end.LEFT_GRACE_S = 0.01, 0.05
    failed: list[BaseException] = []
    done = threading.Event()

    def run() -> None:
        try:
            node.run()
        except LockstepError as err:
            failed.append(err)
        finally:
            done.set()

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    try:
        seen = threading.Event()
        while not seen.wait(0.01):  # until the tyre has looked at its chassis once
            if node.end.chassis_seen or done.is_set():
                seen.set()
        assert not done.is_set()  # the chassis is there: the run goes on
        chassis.destroy_publisher(announcer)
        assert done.wait(10.0)
        assert [str(e) for e in failed] == [
            "the chassis of run 'r1' left the graph without announcing the end of the run "
            '(stopped or killed), gone 0.05 s'
        ]
    finally:
        context.try_shutdown()
        thread.join(10.0)
        chassis.destroy_node()
        node.inbox.close()
        node.destroy_node()
