"""Gamepad node: ``sensor_msgs/Joy`` on ``/joy`` (the standard ``joy`` node's) to the three
command topics, behind a dead-man button (:mod:`vehicle_sim.control.joy`: the mapping, its
defaults for an Xbox 360 pad, and when it publishes).

A thin adapter: it takes each Joy message (reliable, depth 10, as ``joy_node`` publishes),
asks the mapping what to publish and publishes it on ``/vehicle/cmd/steering_angle``,
``drive_torque`` and ``brake_torque`` (``std_msgs/Float64``), the topics anyone else commands
on; a Joy older than ``timeout`` wall seconds counts as released. The steer limit is the
vehicle's ``chassis.max_steering_angle`` (a params file, as the chassis takes it).

Run: ``ros2 run vehicle_sim joy_teleop --ros-args --params-file <vehicle params file>``
beside ``ros2 run joy joy_node``.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Joy
from std_msgs.msg import Float64

from ..command_limits import CommandLimits
from ..control.joy import JoyMapping, JoyTeleop, PedalAxis
from ..graph import topics
from ..graph.qos import COMMAND_QOS
from ..physics.chassis import Commands
from .lockstep import RawInbox, run_node
from .ros_params import check, declare, declare_vehicle

JOY_TOPIC = topics.JOY.removeprefix('/')  # relative, as joy_node publishes it
AXIS_ENDS = ('rest', 'full')
POLL_S = 0.05  # [s] how often a stale Joy is looked for
_D = JoyMapping()
NODE_PARAMS: dict[str, tuple[Any, str]] = {
    'steer_axis': (_D.steer_axis, 'Joy.axes index of the steer (default: left stick, left +1)'),
    'steer_scale': (_D.steer_scale, 'steer [rad] at steer axis +1 (negative: inverted)'),
    'drive_axis': (_D.drive.index, 'Joy.axes index of the drive torque (default: RT)'),
    'drive_axis_rest': (_D.drive.rest, 'drive axis value released'),
    'drive_axis_full': (_D.drive.full, 'drive axis value fully pressed'),
    'drive_scale': (_D.drive.scale, 'drive torque [N m] fully pressed'),
    'brake_axis': (_D.brake.index, 'Joy.axes index of the brake torque (default: LT)'),
    'brake_axis_rest': (_D.brake.rest, 'brake axis value released'),
    'brake_axis_full': (_D.brake.full, 'brake axis value fully pressed'),
    'brake_scale': (_D.brake.scale, 'brake torque [N m] fully pressed'),
    'enable_button': (_D.enable_button, 'Joy.buttons index of the dead-man button (LB); -1: none'),
    'released_brake': (_D.released_brake, 'brake torque [N m] on release (0: coast)'),
    'timeout': (0.5, 'wall seconds without a Joy message after which it counts as released'),
}


def mapping_of(values: dict[str, Any]) -> JoyMapping:
    """The mapping of the node's parameter ``values``; ParameterError naming a bad one."""
    for name in ('steer_axis', 'drive_axis', 'brake_axis'):
        check(name, values[name], values[name] >= 0, 'an axis index >= 0')
    check('enable_button', values['enable_button'], values['enable_button'] >= -1, '>= -1')
    for name in ('steer_scale', *(f'{p}_axis_{e}' for p in ('drive', 'brake') for e in AXIS_ENDS)):
        check(name, values[name], math.isfinite(values[name]), 'a finite number')
    for pedal in ('drive', 'brake'):
        rest, full = values[f'{pedal}_axis_rest'], values[f'{pedal}_axis_full']
        check(f'{pedal}_axis_full', full, full != rest, f'other than {pedal}_axis_rest = {rest}')
    for name in ('drive_scale', 'brake_scale', 'released_brake'):
        v = values[name]
        check(name, v, math.isfinite(v) and v >= 0.0, 'a finite number >= 0')
    timeout = values['timeout']
    check('timeout', timeout, math.isfinite(timeout) and timeout > 0.0, 'a finite number > 0 s')
    return JoyMapping(
        steer_axis=values['steer_axis'],
        steer_scale=values['steer_scale'],
        drive=PedalAxis(
            values['drive_axis'],
            values['drive_axis_rest'],
            values['drive_axis_full'],
            values['drive_scale'],
        ),
        brake=PedalAxis(
            values['brake_axis'],
            values['brake_axis_rest'],
            values['brake_axis_full'],
            values['brake_scale'],
        ),
        enable_button=values['enable_button'],
        released_brake=values['released_brake'],
    )


class JoyTeleopNode(Node):
    """Joy messages in, the mapping's commands out on the three command topics."""

    def __init__(self, **options: Any) -> None:
        """``options`` go to rclpy's Node (a test's ``context``)."""
        super().__init__('joy_teleop', **options)
        values = declare(self, NODE_PARAMS)
        mapping = mapping_of(values)
        vehicle = declare_vehicle(self, ('chassis.',))
        self.teleop = JoyTeleop(mapping, CommandLimits.of(vehicle.chassis), values['timeout'])
        self.pubs = [self.create_publisher(Float64, t, COMMAND_QOS) for t in topics.COMMAND_TOPICS]
        self.inbox = RawInbox(self)
        self.inbox.subscribe(Joy, JOY_TOPIC, QoSProfile(depth=10), self._on_joy)
        button = 'none' if mapping.enable_button < 0 else f'button {mapping.enable_button}'
        self.get_logger().info(
            f'steer axis {mapping.steer_axis} x {mapping.steer_scale:g} rad, drive axis '
            f'{mapping.drive.index}, brake axis {mapping.brake.index}; dead-man: {button}'
        )

    def _on_joy(self, data: bytes) -> None:
        msg = deserialize_message(data, Joy)
        self._publish(self.teleop.on_joy(list(msg.axes), list(msg.buttons), time.monotonic()))

    def _publish(self, cmd: Commands | None) -> None:
        if cmd is None:
            return
        for pub, value in zip(self.pubs, cmd, strict=True):
            pub.publish(Float64(data=float(value)))

    def run(self) -> int:
        """Map Joy messages until shut down (SIGINT, SIGTERM); the exit code."""
        while True:
            self.inbox.poll(POLL_S)
            self._publish(self.teleop.on_time(time.monotonic()))


def main(args: list[str] | None = None) -> int:
    """Entry point ``ros2 run vehicle_sim joy_teleop``; the exit code."""
    return run_node('joy_teleop', JoyTeleopNode, args)


if __name__ == '__main__':
    sys.exit(main())
