"""The graph's messages as fixed-layout codecs (see :mod:`vehicle_sim.nodes.codec`).

Lockstep exchange (documented in the README):

* ``/vehicle/tyre_inputs`` std_msgs/Float64MultiArray, one per step from the chassis, 14
  values: ``k, dt, front: vx, vsy, fz, dfz, drive, brake, rear: vx, vsy, fz, dfz, drive,
  brake`` (step index, step [s], wheel-frame velocities [m/s], axle load and lateral transfer
  [N], drive and brake torque [N m]); the layout's dimension label spells this order.
* ``/vehicle/<wheel>_tyre/force`` geometry_msgs/WrenchStamped, one per tyre per step: Fx, Fy,
  Fz [N] and Mz [N m] (torque.z) in the wheel frame, stamped with the step's sim time.
* ``/vehicle/player/request`` rosgraph_msgs/Clock from the chassis: the sim time of the first
  step whose commands it needs next (it asks ahead, so the player is off the critical path).
* ``/vehicle/player/command`` std_msgs/Float64MultiArray from the player, a batch of
  ``2 + 3 * COMMAND_BATCH`` values: ``k0, n`` and then for each of the n steps k0, k0+1, ...
  ``steering_angle [rad], drive_torque [N m], brake_torque [N m]`` (unused tail zero).
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import AccelStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

from .codec import FixedCodec

STAMP = ('header.stamp.sec', 'header.stamp.nanosec')
TYRE_INPUT_FIELDS = 'k,dt,front:vx,vsy,fz,dfz,drive,brake,rear:vx,vsy,fz,dfz,drive,brake'
TYRE_INPUT_SIZE = 14
COMMAND_BATCH = 100
COMMAND_FIELDS = 'k0,n,per step: steering_angle,drive_torque,brake_torque'


def tyre_inputs_codec() -> FixedCodec:
    msg = Float64MultiArray()
    msg.layout.dim = [
        MultiArrayDimension(label=TYRE_INPUT_FIELDS, size=TYRE_INPUT_SIZE, stride=TYRE_INPUT_SIZE)
    ]
    msg.data = [0.0] * TYRE_INPUT_SIZE
    return FixedCodec(msg, [f'data[{i}]' for i in range(TYRE_INPUT_SIZE)])


def command_batch_codec() -> FixedCodec:
    size = 2 + 3 * COMMAND_BATCH
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=COMMAND_FIELDS, size=size, stride=size)]
    msg.data = [0.0] * size
    return FixedCodec(msg, [f'data[{i}]' for i in range(size)])


def wrench_codec(frame_id: str) -> FixedCodec:
    msg = WrenchStamped()
    msg.header.frame_id = frame_id
    return FixedCodec(
        msg, [*STAMP, 'wrench.force.x', 'wrench.force.y', 'wrench.force.z', 'wrench.torque.z']
    )


def vector3_codec(frame_id: str) -> FixedCodec:
    msg = Vector3Stamped()
    msg.header.frame_id = frame_id
    return FixedCodec(msg, [*STAMP, 'vector.x', 'vector.y', 'vector.z'])


def joint_state_codec(joint: str) -> FixedCodec:
    msg = JointState()
    msg.header.frame_id = ''
    msg.name = [joint]
    msg.position = [0.0]
    msg.velocity = [0.0]
    msg.effort = [0.0]
    return FixedCodec(msg, [*STAMP, 'position[0]', 'velocity[0]', 'effort[0]'])


def odometry_codec() -> FixedCodec:
    msg = Odometry()
    msg.header.frame_id = 'odom'
    msg.child_frame_id = 'base_link'
    msg.pose.pose.orientation.w = 1.0
    return FixedCodec(
        msg,
        [
            *STAMP,
            'pose.pose.position.x',
            'pose.pose.position.y',
            'pose.pose.orientation.z',
            'pose.pose.orientation.w',
            'twist.twist.linear.x',
            'twist.twist.linear.y',
            'twist.twist.angular.z',
        ],
    )


def accel_codec() -> FixedCodec:
    msg = AccelStamped()
    msg.header.frame_id = 'base_link'
    return FixedCodec(msg, [*STAMP, 'accel.linear.x', 'accel.linear.y'])


def clock_codec() -> FixedCodec:
    return FixedCodec(Clock(clock=Time()), ['clock.sec', 'clock.nanosec'])


def float64_codec() -> FixedCodec:
    return FixedCodec(Float64(), ['data'])
