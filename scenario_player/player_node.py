"""Scenario player node: supplies the commands of every step of a scenario, in lockstep.

On ``/clock`` = t_k it publishes the command for step k+1 on ``/vehicle/player/command``
(geometry_msgs/Vector3Stamped: x steer [rad], y drive [N m], z brake [N m], stamped t_{k+1});
on t_0 it first publishes step 0's. It runs until shut down (the chassis may still be
waiting for the last command when the last clock arrives).

Run: ``ros2 run vehicle_sim player --ros-args -p scenario:=ex4_braking``
"""

from __future__ import annotations

import sys

import rclpy
from geometry_msgs.msg import Vector3Stamped
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from vehicle_sim import topics
from vehicle_sim.errors import ParameterError, ScenarioError
from vehicle_sim.nodes import messages
from vehicle_sim.nodes.lockstep import RawInbox, Shutdown, stamp_of_step, step_of_stamp
from vehicle_sim.nodes.ros_params import declare
from vehicle_sim.qos import GRAPH_QOS

from .scenario import load_scenario

NODE_PARAMS = {
    'scenario': ('', 'scenario name (see `vehicle-sim scenarios`) or path to its YAML file'),
}


class PlayerNode(Node):
    def __init__(self) -> None:
        super().__init__('player')
        values = declare(self, NODE_PARAMS)
        if not values['scenario']:
            raise ParameterError('parameter scenario = \'\': must name a scenario or a file')
        self.scenario = load_scenario(values['scenario'])
        self.dt_ns = round(self.scenario.dt * 1e9)
        self.pub = self.create_publisher(Vector3Stamped, topics.PLAYER_COMMAND, GRAPH_QOS)
        self.codec = messages.vector3_codec('')
        self.clock_codec = messages.clock_codec()
        self.inbox = RawInbox(self)
        self.inbox.subscribe(Clock, topics.CLOCK, GRAPH_QOS, self._on_clock)
        self.sent = -1
        self.get_logger().info(
            f'scenario {self.scenario.name}: {self.scenario.duration:g} s, '
            f'{len(self.scenario.events)} events'
        )

    def _send(self, k: int) -> None:
        if k <= self.sent or k > self.scenario.steps:
            return
        sec, nsec = stamp_of_step(k, self.dt_ns)
        self.pub.publish(self.codec.encode((sec, nsec, *self.scenario.commands(k))))
        self.sent = k

    def _on_clock(self, data: bytes) -> None:
        k = step_of_stamp(*self.clock_codec.decode(data), self.dt_ns)
        self._send(k)
        self._send(k + 1)

    def run(self) -> int:
        while True:
            self.inbox.poll(None)


def main(args: list[str] | None = None) -> int:
    rclpy.init(args=args)
    node = None
    try:
        node = PlayerNode()
        return node.run()
    except (ParameterError, ScenarioError) as err:
        print(f'error: player: {err}', file=sys.stderr)
        return 2
    except (Shutdown, KeyboardInterrupt):
        return 0
    finally:
        if node is not None:
            node.inbox.close()
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
