"""Topic names and types of the node graph: the public interface and the lockstep exchange.

Frames: ``odom`` (world, z up), ``base_link`` (body at the CG, x forward, y left),
``front_wheel`` / ``rear_wheel`` (wheel frame: x along the wheel heading, y left, z up).
"""

from __future__ import annotations

from typing import NamedTuple

CLOCK = '/clock'

CMD_STEERING = '/vehicle/cmd/steering_angle'
CMD_DRIVE = '/vehicle/cmd/drive_torque'
CMD_BRAKE = '/vehicle/cmd/brake_torque'
COMMAND_TOPICS = (CMD_STEERING, CMD_DRIVE, CMD_BRAKE)


def received_command(topic: str) -> str:
    """The chassis' echo of every message it received on command ``topic`` (same bytes).

    The recorder of a graph records the command topics from these echoes: a reader of its own
    on a command topic could be matched first by a publisher that sends once as soon as one
    reader matched (``ros2 topic pub --once``), and the chassis would miss that message.
    """
    return '/vehicle/chassis/received' + topic.removeprefix('/vehicle')


# Synchronous controllers answer each control tick here (nodes/chassis_sync.py).
CMD_SYNC = '/vehicle/cmd/sync'

ODOMETRY = '/vehicle/odometry'
# With synchronous controllers the chassis also publishes each control tick's odometry here
# (the same message): a controller reading only the ticks gets a tenth of the samples at
# period 10 (nodes/chassis_sync.py).
CONTROL_TICK = '/vehicle/odometry/control_tick'
ACCELERATION = '/vehicle/acceleration'
CMD_APPLIED = '/vehicle/cmd_applied'
# Body, wheels, tyre-force arrows and path trail for a 3D view (frame odom; no tf is published,
# the markers carry their own poses), every ``markers_every`` steps (graph/markers.py).
MARKERS = '/vehicle/markers'

# Teleop inputs, in the root namespace as their publishers name them (teleop_twist_keyboard and
# Nav2; the joy package's joy_node); the nodes reading them subscribe the relative names.
CMD_VEL = '/cmd_vel'
JOY = '/joy'

# Lockstep exchange: one message from the chassis per step with both axles' inputs, one force
# message back from each tyre node; in scenario mode the chassis asks the player for the
# commands of the coming steps and the player answers with a batch of them.
TYRE_INPUTS = '/vehicle/tyre_inputs'
PLAYER_REQUEST = '/vehicle/player/request'
PLAYER_COMMAND = '/vehicle/player/command'
LOCKSTEP_TOPICS = (TYRE_INPUTS, PLAYER_REQUEST, PLAYER_COMMAND)  # the exchange, not outputs
RECORDER_PROGRESS = '/vehicle/recorder/progress'
# The chassis announces the end of its run; every other node of the run exits on it.
RUN_END = '/vehicle/run_end'
# A graph split over hosts (``--nodes``): the chassis' side announces its run's description,
# the other side compares its own with it before it starts (launcher/run_topic.py).
RUN_DESCRIPTION = '/vehicle_sim/run'

WHEELS = ('front', 'rear')


def tyre_force(wheel: str) -> str:
    """Wrench of the tyre on the wheel, wheel frame: Fx, Fy, Fz [N], Mz [N m] in torque.z."""
    return f'/vehicle/{wheel}_tyre/force'


def tyre_slip(wheel: str) -> str:
    """Slip of the tyre: x = kappa [-], y = alpha [rad]."""
    return f'/vehicle/{wheel}_tyre/slip'


def wheel_joint_state(wheel: str) -> str:
    """Wheel spin: velocity = omega [rad/s], position = integrated angle [rad]."""
    return f'/vehicle/{wheel}_wheel/joint_state'


# Published once per step by the graph (the recorder's flow control waits for all of them).
PER_STEP_TOPICS = (
    CLOCK,
    ODOMETRY,
    ACCELERATION,
    CMD_APPLIED,
    TYRE_INPUTS,
    *(tyre_force(w) for w in WHEELS),
    *(tyre_slip(w) for w in WHEELS),
    *(wheel_joint_state(w) for w in WHEELS),
)


class TopicSpec(NamedTuple):
    """A topic and its type (:func:`vehicle_sim.graph.fields.graph_topics` lists the graph's)."""

    name: str
    type_name: str  # ROS 2 type name, 'pkg/msg/Type'
