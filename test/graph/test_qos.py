"""The graph's QoS: why two profiles cannot match, naming the policies (rcl's check)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from rclpy.duration import Duration
from rclpy.qos import LivelinessPolicy, QoSProfile, ReliabilityPolicy

from vehicle_sim.graph.qos import COMMAND_QOS, GRAPH_QOS, qos_mismatch
from vehicle_sim.nodes.chassis_inputs import ChassisInputs

BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)


@pytest.mark.parametrize(
    ('offered', 'requested', 'expected'),
    [
        (QoSProfile(depth=10), COMMAND_QOS, ''),  # rclpy's default publisher
        (GRAPH_QOS, QoSProfile(depth=1), ''),
        (
            BEST_EFFORT,
            COMMAND_QOS,
            'incompatible QoS, policy reliability (Best effort publisher and reliable '
            'subscription)',
        ),
        (
            BEST_EFFORT,
            GRAPH_QOS,
            'incompatible QoS, policy durability, reliability (Best effort publisher and '
            'reliable subscription; Volatile publisher and transient local subscription)',
        ),
        (  # a subscription of a tick controller asking for a deadline
            GRAPH_QOS,
            QoSProfile(depth=10, deadline=Duration(seconds=0.5)),
            'incompatible QoS, policy deadline (Subscription has a deadline, but publisher '
            'does not)',
        ),
        (
            QoSProfile(depth=10, liveliness=LivelinessPolicy.AUTOMATIC),
            QoSProfile(depth=10, liveliness=LivelinessPolicy.MANUAL_BY_TOPIC),
            "incompatible QoS, policy liveliness (Publisher's liveliness is automatic and "
            "subscription's is manual by topic)",
        ),
    ],
)
def test_a_mismatch_names_the_policies(
    offered: QoSProfile, requested: QoSProfile, expected: str
) -> None:
    assert qos_mismatch(offered, requested) == expected


def test_a_timeout_names_a_publisher_whose_qos_cannot_match() -> None:
    """Not "hung, or died before DDS noticed": its samples can never arrive."""
    infos = {
        '/a': [SimpleNamespace(node_name='ctl', qos_profile=BEST_EFFORT)],
        '/b': [SimpleNamespace(node_name='tyre', qos_profile=GRAPH_QOS)],
    }
    ours = {  # the chassis' subscriptions
        '/a': [SimpleNamespace(node_name='chassis', node_namespace='/', qos_profile=COMMAND_QOS)],
        '/b': [SimpleNamespace(node_name='chassis', node_namespace='/', qos_profile=GRAPH_QOS)],
    }
    node = SimpleNamespace(
        get_publishers_info_by_topic=infos.__getitem__,
        get_subscriptions_info_by_topic=ours.__getitem__,
        get_name=lambda: 'chassis',
        get_namespace=lambda: '/',
    )
    fake = SimpleNamespace(node=node)
    state = ChassisInputs._publishers_state(fake, ('/a', '/b'))  # type: ignore[arg-type]
    assert state == (
        "node 'ctl' publishes on /a with incompatible QoS, policy reliability (Best effort "
        'publisher and reliable subscription): nothing it publishes can arrive'
    )
    assert ChassisInputs._publishers_state(fake, ('/b',)) == (  # type: ignore[arg-type]
        'still matched to tyre: hung, or died before DDS noticed'
    )


def test_a_timeout_waiting_for_a_subscription_names_the_subscribers_not_the_publishers() -> None:
    """It said "still matched to chassis, chassis: hung, or died before DDS noticed" (the
    chassis' own odometry publishers) for a controller that never subscribed."""
    subscribed = {'/o': [SimpleNamespace(node_name='recorder')], '/t': []}
    fake = SimpleNamespace(
        config=SimpleNamespace(startup_timeout=60.0),
        inbox=SimpleNamespace(poll_until=lambda *_, **__: False),
        node=SimpleNamespace(get_subscriptions_info_by_topic=subscribed.__getitem__),
    )
    with pytest.raises(TimeoutError) as failed:
        ChassisInputs.wait(
            fake,  # type: ignore[arg-type]
            lambda: False,
            'subscription (controller not started?)',
            ('/o', '/t'),
            'lateral',
            first=True,
            subscription=True,
        )
    assert str(failed.value) == (
        "no subscription (controller not started?) from node 'lateral' on /o or /t within 60 s "
        '(subscribed there: recorder)'
    )
