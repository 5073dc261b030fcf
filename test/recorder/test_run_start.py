"""Nothing before the recorder's run begins (``recorder/run_start.py``): another graph's
messages are dropped, the run's own step-0 messages held and handed on in order."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from vehicle_sim.bag import schema
from vehicle_sim.graph import fields, messages
from vehicle_sim.graph import topics as graph
from vehicle_sim.recorder.channel import Channel
from vehicle_sim.recorder.run_start import RunStart

TYPES = {t.name: t for t in fields.graph_topics()}


@dataclass
class FakeSubscription:
    msg_type: type


@dataclass
class FakeNode:
    """What RunStart uses of the recorder node: its logger."""

    warnings: list[str] = field(default_factory=list)

    def get_logger(self) -> Any:
        return self

    def warning(self, text: str) -> None:
        self.warnings.append(text)


def channel(name: str) -> Channel:
    spec = TYPES[name]
    return Channel(spec, FakeSubscription(object), schema.stamp_kind(spec.type_name))


def clock(ns: int) -> bytes:
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = divmod(ns, 1_000_000_000)
    return serialize_message(msg)


def odometry(ns: int) -> bytes:
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
    return serialize_message(msg)


def tyre_inputs(run_id: str, step: int) -> bytes:
    values = (float(step), 0.001, *[0.0] * (messages.TYRE_INPUT_SIZE - 2))
    return messages.tyre_inputs_codec(run_id).encode(values)


@pytest.fixture
def node() -> FakeNode:
    return FakeNode()


def start_of(node: FakeNode, run_id: str = 'mine') -> tuple[RunStart, list[Any]]:
    begun: list[Any] = []
    names = [graph.CLOCK, graph.ODOMETRY, graph.TYRE_INPUTS, graph.CMD_STEERING]
    start = RunStart(node, run_id, [channel(n) for n in names], on_begin=begun.append)
    return start, begun


def test_another_graphs_messages_before_the_run_are_never_handed_on(node: FakeNode) -> None:
    start, begun = start_of(node)
    clk, odo, inputs = channel(graph.CLOCK), channel(graph.ODOMETRY), channel(graph.TYRE_INPUTS)
    assert not start.admit(clk, clock(3_200_000_000))  # the other graph, 3.2 s in
    assert not start.admit(odo, odometry(3_200_000_000))
    assert start.admit(inputs, tyre_inputs('other', 3200))  # the usual way drops it
    assert not start.begun and begun == []
    start.never_begun()
    assert node.warnings == [
        "run 'mine' never began: 2 messages of another graph in ROS_DOMAIN_ID="
        f'{os.environ.get("ROS_DOMAIN_ID", "0")} not written'
    ]


def test_the_runs_own_step_0_messages_are_handed_on_in_order(node: FakeNode) -> None:
    start, begun = start_of(node)
    clk, odo, inputs = channel(graph.CLOCK), channel(graph.ODOMETRY), channel(graph.TYRE_INPUTS)
    steer = channel(graph.CMD_STEERING)
    command = serialize_message(Float64(data=0.1))
    assert not start.admit(odo, odometry(1_000_000))  # ours at step 1, before step 0's inputs
    assert not start.admit(clk, clock(0))  # ours, before our first tyre inputs
    assert not start.admit(steer, command)
    assert start.admit(inputs, tyre_inputs('mine', 0))
    assert start.begun
    assert begun == [[(odo, odometry(1_000_000)), (clk, clock(0)), (steer, command)]]
    assert node.warnings == []  # nothing dropped


def test_without_a_run_id_everything_is_recorded_from_the_start(node: FakeNode) -> None:
    start, _ = start_of(node, run_id='')
    assert start.begun and start.subscription is None
