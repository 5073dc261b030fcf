"""A minimal synchronous controller in plain rclpy (README "Synchronous controllers").

Holds the car on the line y = 0 with a proportional steer on the lateral offset and the
heading, and drives with a constant torque; the brake is left to the scenario (NaN). On every
control tick (odometry stamped t_k with k % control_period == 0) it answers on
/vehicle/cmd/sync with the stamp t_k and its node name; it exits on /vehicle/run_end (and,
with exit code 1, when the chassis has left the graph for 2 s without announcing the end:
stopped on another host, or its announcement lost).

Run it in the ROS_DOMAIN_ID the graph uses, with the graph's step and control period:
  python examples/minimal_controller.py --ros-args -r __node:=lateral -p control_period:=10
  vehicle-sim run ex4_step_steer_small --sync-controller lateral
"""

from __future__ import annotations

import math
import sys
import time

import rclpy
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

CHASSIS_GONE_S = 2.0  # [s] wall time without the chassis' subscription before giving up


class MinimalController(Node):
    """Steer = -(k_y y + k_yaw yaw), clipped to max_steer; drive = a constant torque."""

    def __init__(self) -> None:
        super().__init__('minimal_controller')
        self.dt_ns = round(self.declare_parameter('dt', 0.001).value * 1e9)  # the graph's step
        self.period = self.declare_parameter('control_period', 10).value  # [steps]
        self.k_y = self.declare_parameter('k_y', 0.05).value  # [rad/m]
        self.k_yaw = self.declare_parameter('k_yaw', 0.5).value  # [rad/rad]
        self.max_steer = self.declare_parameter('max_steer', 0.5).value  # [rad]
        self.drive = self.declare_parameter('drive_torque', 200.0).value  # [N m]
        self.think = self.declare_parameter('sleep', 0.0).value  # wall seconds per tick
        self.answers = self.create_publisher(Vector3Stamped, '/vehicle/cmd/sync', 10)
        self.create_subscription(Float64MultiArray, '/vehicle/run_end', self.on_end, 10)
        # The chassis starts once it sees our odometry subscription: create it only when our
        # answers are sure to reach the chassis (our publisher matched its subscription).
        self.timer = self.create_timer(0.01, self.subscribe_when_matched)
        self.gone_since: float | None = None  # monotonic time the chassis was last missed

    def subscribe_when_matched(self) -> None:
        """Timer: subscribe to the odometry once the chassis takes our answers."""
        if self.answers.get_subscription_count() == 0:
            return
        self.timer.cancel()
        self.create_subscription(Odometry, '/vehicle/odometry', self.on_odometry, 10)
        self.create_timer(0.25, self.watch_chassis)

    def watch_chassis(self) -> None:
        """Timer: exit 1 once the chassis (the reader of our answers) is gone for
        CHASSIS_GONE_S without the end of the run: nothing else would end the spin."""
        if self.answers.get_subscription_count():
            self.gone_since = None
        elif self.gone_since is None:
            self.gone_since = time.monotonic()
        elif time.monotonic() - self.gone_since >= CHASSIS_GONE_S:
            self.get_logger().error(
                f'the chassis left the graph {CHASSIS_GONE_S:g} s ago without announcing '
                'the end of the run on /vehicle/run_end'
            )
            raise SystemExit(1)

    def on_odometry(self, msg: Odometry) -> None:
        """Answer a control tick: steer back to y = 0, drive on."""
        stamp = msg.header.stamp
        k = (stamp.sec * 1_000_000_000 + stamp.nanosec + self.dt_ns // 2) // self.dt_ns
        if k % self.period:
            return  # not a control tick
        q = msg.pose.pose.orientation
        yaw = 2.0 * math.atan2(q.z, q.w)
        y = msg.pose.pose.position.y
        steer = -(self.k_y * y + self.k_yaw * yaw)
        answer = Vector3Stamped()
        answer.header.stamp = stamp  # t_k: the tick answered
        answer.header.frame_id = self.get_name()
        answer.vector.x = max(-self.max_steer, min(self.max_steer, steer))
        answer.vector.y = float(self.drive)
        answer.vector.z = math.nan  # the brake stays the scenario's
        if self.think > 0.0:
            time.sleep(self.think)  # a slow controller: the numbers stay the same
        self.answers.publish(answer)

    def on_end(self, msg: Float64MultiArray) -> None:
        """The run is over: leave rclpy.spin."""
        raise SystemExit(0)


def main() -> int:
    """Spin the controller until the run ends (or SIGINT)."""
    rclpy.init(args=sys.argv)
    node = MinimalController()
    code = 0
    try:
        rclpy.spin(node)
    except SystemExit as end:
        code = int(end.code or 0)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
