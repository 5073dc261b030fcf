"""Fixtures of the bag tests: serialized messages of several graph types."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from vehicle_sim import topics

DT_NS = 10_000_000  # 100 Hz steps

SAMPLE_TOPICS = {
    topics.CLOCK: 'rosgraph_msgs/msg/Clock',
    topics.CMD_STEERING: 'std_msgs/msg/Float64',
    topics.ODOMETRY: 'nav_msgs/msg/Odometry',
    topics.tyre_force('front'): 'geometry_msgs/msg/WrenchStamped',
    topics.tyre_slip('rear'): 'geometry_msgs/msg/Vector3Stamped',
    topics.wheel_joint_state('front'): 'sensor_msgs/msg/JointState',
}


def _stamp(msg: object, t_ns: int) -> None:
    stamp = msg.clock if isinstance(msg, Clock) else msg.header.stamp  # type: ignore[attr-defined]
    stamp.sec, stamp.nanosec = divmod(t_ns, 1_000_000_000)


def sample_message(topic: str, step: int) -> bytes:
    """Serialized message of ``topic`` at step ``step`` (distinct payload per step)."""
    t_ns = step * DT_NS
    type_name = SAMPLE_TOPICS[topic]
    if type_name.endswith('Float64'):
        return serialize_message(Float64(data=0.001 * step))
    msg = {
        'rosgraph_msgs/msg/Clock': Clock,
        'nav_msgs/msg/Odometry': Odometry,
        'geometry_msgs/msg/WrenchStamped': WrenchStamped,
        'geometry_msgs/msg/Vector3Stamped': Vector3Stamped,
        'sensor_msgs/msg/JointState': JointState,
    }[type_name]()
    _stamp(msg, t_ns)
    if isinstance(msg, Odometry):
        msg.pose.pose.position.x = 0.1 * step
    elif isinstance(msg, WrenchStamped):
        msg.wrench.force.y = -10.0 * step
    elif isinstance(msg, Vector3Stamped):
        msg.vector.x = 0.01 * step
    elif isinstance(msg, JointState):
        # All three arrays filled: Fast CDR leaves uninitialised padding after an empty
        # trailing float64[] and rosbags rejects that size (noted for the lead).
        msg.name = ['front_wheel']
        msg.position = [0.5 * step]
        msg.velocity = [float(step)]
        msg.effort = [0.0]
    return serialize_message(msg)


Written = dict[str, list[tuple[int, bytes]]]


@pytest.fixture
def fill_bag() -> Callable[..., Written]:
    """Write ``steps`` steps of every sample topic into a BagWriter; returns what was written."""

    def fill(writer, steps: int, first: int = 0) -> Written:  # noqa: ANN001
        written: Written = {name: [] for name in SAMPLE_TOPICS}
        for name, type_name in SAMPLE_TOPICS.items():
            writer.add_topic(name, type_name)
        for step in range(first, first + steps):
            for name in SAMPLE_TOPICS:
                data = sample_message(name, step)
                writer.write(name, step * DT_NS, data)
                written[name].append((step * DT_NS, data))
        return written

    return fill
