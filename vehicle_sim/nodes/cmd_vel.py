"""cmd_vel node: ``geometry_msgs/Twist`` on ``/cmd_vel`` (linear.x target speed [m/s],
angular.z target yaw rate [rad/s]) to steer, drive and brake, as a synchronous controller.

The law is :class:`~vehicle_sim.control.twist.TwistFollower` (kinematic steer with yaw-rate
PI, the shipped PI speed controller; what a car cannot follow is in its module). The node
answers every control tick of the chassis (``/vehicle/odometry/control_tick``, stamp t_k) on
``/vehicle/cmd/sync`` like the shipped controllers (docs/guide/controllers.md), so the chassis
must list it: ``-p sync_controllers:=[cmd_vel]`` (``vehicle-sim live --cmd-vel`` does). The
loop is then deterministic in sim time: the answer to tick k applies from step k +
``control_delay``, however late it comes; only when a Twist arrives depends on the wall clock
(the bag's ``/vehicle/cmd_applied`` holds what was applied).

Before the first Twist it answers NaN (commands nothing: the live commands stay in force).
A Twist older than ``timeout`` wall seconds (the Nav2 and teleop convention, 0.5 s) is a stop:
target speed 0 and yaw rate 0, the car brakes to standstill and is held there. Non-finite
Twists are ignored with a warning. Exits 0 on the run's ``/vehicle/run_end``.

Run: ``ros2 run vehicle_sim cmd_vel --ros-args --params-file <vehicle params file>`` with the
chassis' ``-p sync_controllers:=[cmd_vel]``.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

from geometry_msgs.msg import Twist, Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message

from ..command_limits import MAX_BRAKE_TORQUE_NM, MAX_DRIVE_TORQUE_NM
from ..control.interface import NOTHING, dt_ns_of, observation_of_odometry
from ..control.loop import tick_answer
from ..control.speed import SpeedControllerParams
from ..control.timing import DEFAULT_PERIOD
from ..control.twist import TwistFollower, TwistParams
from ..errors import SimulationError
from ..graph import limits, messages, topics
from ..graph.qos import COMMAND_QOS, GRAPH_QOS
from ..params import VehicleParams
from .controller import control_tick
from .lockstep import (
    EXIT_FAILED,
    EXIT_OK,
    RawInbox,
    RunEnd,
    Throttle,
    run_node,
    step_of_stamp,
)
from .ros_params import check, declare, declare_vehicle

CMD_VEL = topics.CMD_VEL.removeprefix('/')  # relative, as teleops and Nav2 publish it
MATCH_POLL_S = 0.01  # [s] how often the answer publisher's match is looked at before the run
_T = TwistParams(wheelbase=1.0, max_steering_angle=1.0)  # the defaults of the law's gains
_S = SpeedControllerParams()
NODE_PARAMS: dict[str, tuple[Any, str]] = {
    'dt': (0.001, "the chassis' step [s]"),
    'control_period': (DEFAULT_PERIOD, "the chassis' control_period [steps]"),
    'timeout': (
        0.5,
        'wall seconds a Twist stays in force; older: stop (0 m/s, 0 rad/s); 0: never',
    ),
    'yaw_kp': (_T.yaw_kp, 'yaw-rate error to the kinematic yaw-rate command [-]'),
    'yaw_ki': (_T.yaw_ki, 'integral gain of the yaw-rate error [1/s]'),
    'lateral_fraction': (_T.lateral_fraction, 'target |r| <= this x mu g / u [-]'),
    'min_speed': (_T.min_speed, 'speed [m/s] below which the yaw-rate feedback is off'),
    'speed_kp': (_S.kp, 'speed controller kp [N m / (m/s)]'),
    'speed_ki': (_S.ki, 'speed controller ki [N m / m]'),
    'max_drive_torque': (_S.max_drive_torque, 'largest drive torque it commands [N m]'),
    'max_brake_torque': (_S.max_brake_torque, 'largest brake torque it commands [N m]'),
    'run_id': messages.RUN_ID_PARAM,
}
_RANGES = {  # name -> (low, high) allowed
    'yaw_kp': (0.0, 100.0),
    'yaw_ki': (0.0, 100.0),
    'lateral_fraction': (0.0, 1.0),
    'min_speed': (0.0, 100.0),
    'speed_kp': (0.0, 1e6),
    'speed_ki': (0.0, 1e6),
    'max_drive_torque': (0.0, MAX_DRIVE_TORQUE_NM),
    'max_brake_torque': (0.0, MAX_BRAKE_TORQUE_NM),
    'timeout': (0.0, 3600.0),
}


def twist_params(values: dict[str, Any], vehicle: VehicleParams) -> TwistParams:
    """The law's parameters from the node's ``values`` and the vehicle (ParameterError)."""
    for name, (low, high) in _RANGES.items():
        v = values[name]
        check(name, v, math.isfinite(v) and low <= v <= high, f'in [{low:g}, {high:g}]')
    dt = values['dt']
    check('dt', dt, 1e-5 <= dt <= 0.01, 'in [1e-5, 0.01] s')
    steps = limits.CONTROL_STEPS
    check(
        'control_period',
        values['control_period'],
        steps.allows(values['control_period']),
        steps.allowed,
    )
    c = vehicle.chassis
    frictions = (vehicle.front_tyre.peak_friction, vehicle.rear_tyre.peak_friction)
    mu = None if None in frictions else min(f for f in frictions if f is not None)
    return TwistParams(
        wheelbase=c.a + c.b,
        max_steering_angle=c.max_steering_angle,
        friction=mu,
        g=c.g,
        yaw_kp=values['yaw_kp'],
        yaw_ki=values['yaw_ki'],
        lateral_fraction=values['lateral_fraction'],
        min_speed=values['min_speed'],
        speed=SpeedControllerParams(
            kp=values['speed_kp'],
            ki=values['speed_ki'],
            max_drive_torque=values['max_drive_torque'],
            max_brake_torque=values['max_brake_torque'],
        ),
    )


class CmdVelNode(Node):
    """Answers every control tick with the Twist follower's steer, drive and brake."""

    def __init__(self, **options: Any) -> None:
        """``options`` go to rclpy's Node (a test's ``context``)."""
        super().__init__('cmd_vel', **options)
        values = declare(self, NODE_PARAMS)
        problem = messages.run_id_problem(values['run_id'])
        check('run_id', values['run_id'], not problem, problem)
        vehicle = declare_vehicle(self, ('chassis.', 'front_tyre.', 'rear_tyre.'))
        params = twist_params(values, vehicle)
        self.period = values['control_period']
        self.dt_ns = dt_ns_of(values['dt'])
        self.timeout = values['timeout']
        self.follower = TwistFollower(params, self.period * values['dt'], self.get_name())
        self.twist: tuple[float, float, float] | None = None  # (u_t, r_t, monotonic time)
        self.next_tick = 0
        self.warn = Throttle(1.0)
        self.c_odom = messages.odometry_codec()
        self.c_answer = messages.answer_codec(self.get_name())
        self.pub = self.create_publisher(Vector3Stamped, topics.CMD_SYNC, COMMAND_QOS)
        self.inbox = RawInbox(self)
        self.inbox.subscribe(Twist, CMD_VEL, QoSProfile(depth=10), self._on_twist)
        self.end = RunEnd(self.inbox, messages.RunFilter(self.get_logger(), values['run_id']))
        self.get_logger().info(
            f'{CMD_VEL}: wheelbase {params.wheelbase:g} m, steer limit '
            f'{params.max_steering_angle:g} rad, mu {params.friction}; a tick every '
            f'{self.period} steps of {values["dt"]:g} s'
        )

    def _on_twist(self, data: bytes) -> None:
        msg = deserialize_message(data, Twist)
        u, r = msg.linear.x, msg.angular.z
        if not (math.isfinite(u) and math.isfinite(r)):
            if self.warn.ready('finite'):
                self.get_logger().warning(f'{CMD_VEL}: ignoring a non-finite Twist ({u}, {r})')
            return
        if self.twist is None:
            self.follower.reset()
        self.twist = (u, r, time.monotonic())

    def _target(self) -> tuple[float, float]:
        """The Twist in force: the last one, or a stop once it is older than the timeout."""
        assert self.twist is not None
        u, r, at = self.twist
        if self.timeout > 0.0 and time.monotonic() - at > self.timeout:
            return 0.0, 0.0
        return u, r

    def on_tick(self, data: bytes) -> None:
        """Answer the odometry of a control tick (NaN before the first Twist)."""
        values = self.c_odom.decode(data)
        k = step_of_stamp(values[0], values[1], self.dt_ns)
        if not control_tick(k, period=self.period, expected=self.next_tick, who=self.get_name()):
            return
        answer = NOTHING
        if self.twist is not None:
            self.follower.command(*self._target())
            obs = observation_of_odometry(*values)
            answer = tick_answer(self.follower, k, self.dt_ns, obs)
        self.pub.publish(self.c_answer.encode((values[0], values[1], *answer)))
        self.next_tick = k + self.period

    def run(self) -> int:
        """Subscribe to the ticks once the chassis takes the answers, answer until the run
        ends; the exit code."""
        # As the shipped controllers: the chassis starts once it sees our tick subscription,
        # so it is created only when our answers reach the chassis.
        while not self.end.ended and self.pub.get_subscription_count() == 0:
            self.inbox.poll(MATCH_POLL_S)
        self.inbox.subscribe(Odometry, topics.CONTROL_TICK, GRAPH_QOS, self.on_tick)
        try:
            self.end.wait()
        except SimulationError as err:
            print(f'error: {self.get_name()}: {err}', file=sys.stderr, flush=True)
            return EXIT_FAILED
        return EXIT_OK


def main(args: list[str] | None = None) -> int:
    """Entry point ``ros2 run vehicle_sim cmd_vel``; the exit code."""
    return run_node('cmd_vel', CmdVelNode, args)


if __name__ == '__main__':
    sys.exit(main())
