"""One table per topic: each message field, the CSV column it carries and its unit.

Pure Python (no rclpy), so every layer may read it. Derived from it: the codecs of
:mod:`vehicle_sim.graph.messages` (field order = the order nodes pass values to ``encode``),
the lockstep arrays' layout labels and per-axle offsets, the bag decoder
(:mod:`vehicle_sim.analysis.bag_io`), the column units, and the topic tables of
``docs/interfaces.md`` (rendered from :func:`topic_rows` and :func:`field_rows`;
``python -m vehicle_sim.graph.fields`` prints them as Markdown).
The CSV column *order* is the physics step's row (:data:`vehicle_sim.physics.step.COLUMNS`);
this table names the field that carries each of those columns. ``t`` comes from the stamp.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from . import topics
from .layouts import WHEEL as WHEEL
from .layouts import ArrayLayout as ArrayLayout
from .layouts import Field as Field
from .layouts import Group as Group
from .layouts import Layout as Layout

COMMAND_BATCH = 100  # steps of commands in one player batch
TIME = ('t', 's')  # the column every stamp gives, and its unit


def _stamp(what: str = 'header.stamp') -> tuple[Field, Field]:
    return (Field(f'{what}.sec', 'sec'), Field(f'{what}.nanosec', 'nanosec'))


def _float(text: str, unit: str) -> tuple[Field, ...]:
    return (Field('data', 'data', text, unit),)


CLOCK = Layout(
    topics.CLOCK,
    'rosgraph_msgs/msg/Clock',
    'sim time t_k = k dt, published by the chassis at the start of step k; all nodes use sim time',
    _stamp('clock'),
)
CMD_STEERING = Layout(
    topics.CMD_STEERING,
    'std_msgs/msg/Float64',
    'live input, anyone may publish',
    _float('front-wheel steer', 'rad'),
)
CMD_DRIVE = Layout(
    topics.CMD_DRIVE,
    'std_msgs/msg/Float64',
    'live input, split by `chassis.drive_split_front` (0 = RWD, 1 = FWD)',
    _float('total drive torque at the wheels', 'N m'),
)
CMD_BRAKE = Layout(
    topics.CMD_BRAKE,
    'std_msgs/msg/Float64',
    'live input, split by `chassis.brake_bias_front` (0.75)',
    _float('total brake torque >= 0', 'N m'),
)
CMD_APPLIED = Layout(
    topics.CMD_APPLIED,
    'geometry_msgs/msg/Vector3Stamped',
    'commands used in step k',
    (
        *_stamp(),
        Field('vector.x', 'steer', 'steering angle', 'rad', 'steering_angle'),
        Field('vector.y', 'drive', 'drive torque', 'N m', 'drive_torque'),
        Field('vector.z', 'brake', 'brake torque', 'N m', 'brake_torque'),
    ),
    'base_link',
)
CMD_SYNC = Layout(
    topics.CMD_SYNC,
    'geometry_msgs/msg/Vector3Stamped',
    'synchronous controllers -> chassis: the answer to the control tick stamped t_k, '
    "`frame_id` = the controller's node name, NaN = channel not commanded (see "
    '"Synchronous controllers")',
    (
        *_stamp(),
        Field('vector.x', 'steer', 'steering angle', 'rad'),
        Field('vector.y', 'drive', 'drive torque', 'N m'),
        Field('vector.z', 'brake', 'brake torque', 'N m'),
    ),
)
ODOMETRY = Layout(
    topics.ODOMETRY,
    'nav_msgs/msg/Odometry',
    "frame `odom`, child `base_link`; the column `yaw` [rad] is the orientation's rotation "
    'about z, unwrapped',
    (
        *_stamp(),
        Field('pose.pose.position.x', 'x', 'position x', 'm', 'x'),
        Field('pose.pose.position.y', 'y', 'position y', 'm', 'y'),
        Field('pose.pose.orientation.z', 'qz', 'sin(yaw / 2)'),
        Field('pose.pose.orientation.w', 'qw', 'cos(yaw / 2)'),
        Field('twist.twist.linear.x', 'u', 'longitudinal velocity (body)', 'm/s', 'u'),
        Field('twist.twist.linear.y', 'v', 'lateral velocity (body)', 'm/s', 'v'),
        Field('twist.twist.angular.z', 'r', 'yaw rate', 'rad/s', 'r'),
    ),
    'odom',
)
CONTROL_TICK = ODOMETRY._replace(
    topic=topics.CONTROL_TICK,
    about="with `sync_controllers` only: the odometry of each control tick (the step's "
    '`/vehicle/odometry` message, the same bytes), published with it; not recorded',
)
YAW = ('yaw', 'rad')  # odometry's derived column (:func:`quaternion_yaw`)
ACCELERATION = Layout(
    topics.ACCELERATION,
    'geometry_msgs/msg/AccelStamped',
    'acceleration at the CG, body frame (`base_link`)',
    (
        *_stamp(),
        Field('accel.linear.x', 'ax', 'longitudinal acceleration', 'm/s^2', 'ax'),
        Field('accel.linear.y', 'ay', 'lateral acceleration', 'm/s^2', 'ay'),
    ),
    'base_link',
)
MARKERS = Layout(
    topics.MARKERS,
    'visualization_msgs/msg/MarkerArray',
    'chassis, every `markers_every` steps (default 20 ms): namespaces `body` (a CUBE), `wheels` '
    '(4 CYLINDERs), `forces` (2 ARROWs, `markers_force_scale` N per m), `trail` (a LINE_STRIP of '
    '`markers_trail` points); poses in `odom` (no tf: `tf2_msgs` is in no Jazzy wheel here)',
    _stamp('markers[0].header.stamp'),
    'odom',
)
TYRE_FORCE = Layout(
    topics.tyre_force(WHEEL),
    'geometry_msgs/msg/WrenchStamped',
    'wheel frame, from the tyre node (the chassis waits for it)',
    (
        *_stamp(),
        Field('wrench.force.x', 'fx', 'longitudinal force Fx', 'N', f'fx_{WHEEL}'),
        Field('wrench.force.y', 'fy', 'lateral force Fy', 'N', f'fy_{WHEEL}'),
        Field('wrench.force.z', 'fz', 'normal load Fz', 'N', f'fz_{WHEEL}'),
        Field('wrench.torque.z', 'mz', 'self-aligning moment Mz', 'N m', f'mz_{WHEEL}'),
    ),
    f'{WHEEL}_wheel',
)
TYRE_SLIP = Layout(
    topics.tyre_slip(WHEEL),
    'geometry_msgs/msg/Vector3Stamped',
    'wheel frame, from the tyre node',
    (
        *_stamp(),
        Field('vector.x', 'kappa', 'longitudinal slip', '-', f'kappa_{WHEEL}'),
        Field('vector.y', 'alpha', 'slip angle atan2(-Vsy, Vx)', 'rad', f'alpha_{WHEEL}'),
        Field('vector.z', 'unused', '0'),
    ),
    f'{WHEEL}_wheel',
)
WHEEL_JOINT = Layout(
    topics.wheel_joint_state(WHEEL),
    'sensor_msgs/msg/JointState',
    f'joint `{WHEEL}_wheel_joint`, from the tyre node',
    (
        *_stamp(),
        Field('position[0]', 'angle', 'wheel angle', 'rad'),
        Field('velocity[0]', 'omega', 'wheel speed', 'rad/s', f'omega_{WHEEL}'),
        Field('effort[0]', 'torque', 'net torque I_p omega_dot', 'N m'),
    ),
    f'{WHEEL}_wheel_joint',
)
AXLE_INPUT = (  # the order of vehicle_sim.physics.wheel.AxleInput
    Field('', 'vx', 'wheel-centre velocity along the wheel', 'm/s'),
    Field('', 'vsy', 'wheel-centre velocity across the wheel', 'm/s'),
    Field('', 'fz', 'axle load', 'N'),
    Field('', 'dfz', 'lateral load transfer (left tyre fz/2 + dfz)', 'N', f'dfz_{WHEEL}'),
    Field('', 'drive', 'drive torque', 'N m'),
    Field('', 'brake', 'brake torque', 'N m'),
)
TYRE_INPUTS = ArrayLayout(
    topics.TYRE_INPUTS,
    'lockstep exchange from the chassis, one per step (log time t_k)',
    (Field('', 'k', 'step index'), Field('', 'dt', 'step', 's')),
    tuple(Group(f'{w}:', AXLE_INPUT) for w in topics.WHEELS),
)
PLAYER_REQUEST = Layout(
    topics.PLAYER_REQUEST,
    'rosgraph_msgs/msg/Clock',
    'chassis -> player: first step whose commands it needs next',
    _stamp('clock'),
)
PLAYER_COMMAND = ArrayLayout(
    topics.PLAYER_COMMAND,
    f'player -> chassis: commands of n <= {COMMAND_BATCH} steps from step k0 (unused tail zero)',
    (Field('', 'k0', 'first step'), Field('', 'n', 'steps in the batch')),
    (
        Group(
            'per step: ',
            (
                Field('', 'steering_angle', 'steer', 'rad'),
                Field('', 'drive_torque', 'drive torque', 'N m'),
                Field('', 'brake_torque', 'brake torque', 'N m'),
            ),
            COMMAND_BATCH,
        ),
    ),
)
RECORDER_PROGRESS = ArrayLayout(
    topics.RECORDER_PROGRESS,
    'recorder -> chassis: -1 = ready (every per-step topic matched), -2 = bag finalized after '
    "the run's end",
    (Field('', 'written_until_ns', 'sim time up to which every per-step topic is written', 'ns'),),
)
RUN_END = ArrayLayout(
    topics.RUN_END,
    'chassis -> all, once: the run is over',
    (Field('', 'last_step', 'last step'), Field('', 'dt_ns', 'step', 'ns')),
)
RECEIVED_COMMAND = Layout(
    topics.received_command('/vehicle/cmd/<command>'),
    'std_msgs/msg/Float64',
    'chassis -> recorder: every message the chassis received on `/vehicle/cmd/<command>`, '
    'valid or not; the recorder writes it under that name',
    _float('the command', ''),
)
RUN_DESCRIPTION = Layout(
    topics.RUN_DESCRIPTION,
    'std_msgs/msg/String',
    "with `--nodes` only: the chassis' side -> the other side, one message per run, reliable "
    'and transient local, so a side started later still gets it; not recorded',
    (
        Field(
            'data',
            'description',
            "the run's description in YAML: `run_id`, `scenario`, `scenario_keys` (a digest of "
            "each top-level key of the scenario's file), `vehicle` (every parameter), `graph` "
            '(the node names), which the other side compares with its own',
        ),
    ),
)
CMD_VEL = Layout(
    topics.CMD_VEL,
    'geometry_msgs/msg/Twist',
    'a teleop or Nav2 -> the `cmd_vel` node (`live --cmd-vel`), which steers, drives and brakes '
    'to follow it; none for `timeout` [s]: a stop; not recorded',
    (
        Field('linear.x', 'speed', 'target speed', 'm/s'),
        Field('angular.z', 'yaw_rate', 'target yaw rate', 'rad/s'),
    ),
)
JOY = Layout(
    topics.JOY,
    'sensor_msgs/msg/Joy',
    "the joy package's `joy_node` -> `joy_teleop`: a gamepad's axes and buttons, mapped to "
    'the three command topics behind a dead-man button; not recorded',
    (Field('axes', 'axes', 'axis positions'), Field('buttons', 'buttons', 'button states')),
)

LAYOUTS: tuple[Layout | ArrayLayout, ...] = (
    CLOCK, CMD_STEERING, CMD_DRIVE, CMD_BRAKE, CMD_APPLIED, CMD_SYNC, ODOMETRY, CONTROL_TICK,
    ACCELERATION, MARKERS, TYRE_FORCE, TYRE_SLIP, WHEEL_JOINT, TYRE_INPUTS, PLAYER_REQUEST,
    PLAYER_COMMAND, RECORDER_PROGRESS, RUN_END, RECEIVED_COMMAND, RUN_DESCRIPTION, CMD_VEL, JOY,
)  # fmt: skip
PER_WHEEL = (TYRE_FORCE, TYRE_SLIP, WHEEL_JOINT)


def axle_inputs(wheel: str) -> slice:
    """Where ``wheel``'s :class:`~vehicle_sim.physics.wheel.AxleInput` lies in tyre_inputs."""
    return TYRE_INPUTS.group_slice(f'{wheel}:')


def column_layouts() -> tuple[Layout, ...]:
    """Every stamped per-step layout that carries CSV columns, one per wheel where per wheel."""
    found: list[Layout] = []
    for layout in (ODOMETRY, ACCELERATION, CMD_APPLIED, *PER_WHEEL):
        wheels = topics.WHEELS if layout in PER_WHEEL else ('',)
        found += [layout.for_wheel(w) if w else layout for w in wheels]
    return tuple(found)


def units() -> dict[str, str]:
    """CSV column -> unit, for every column a bag carries."""
    found = dict([TIME, YAW])
    for layout in column_layouts():
        found.update((f.column, f.unit) for f in layout.fields if f.column)
    found.update((f.column, f.unit) for _, f in TYRE_INPUTS.columns())
    return found


def quaternion_yaw(z: float, w: float) -> float:
    """Rotation about z [rad] of the unit quaternion (0, 0, z, w) (z-y-x convention)."""
    x = y = 0.0
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def graph_topics() -> list[topics.TopicSpec]:
    """Every topic the graph publishes and the recorder takes by default, in recording order."""
    layouts: list[Layout | ArrayLayout] = [
        CLOCK, CMD_STEERING, CMD_DRIVE, CMD_BRAKE, ODOMETRY, ACCELERATION, CMD_APPLIED,
        TYRE_INPUTS, PLAYER_REQUEST, PLAYER_COMMAND,
    ]  # fmt: skip
    layouts += [layout.for_wheel(w) for w in topics.WHEELS for layout in PER_WHEEL] + [MARKERS]
    return [topics.TopicSpec(layout.topic, layout.type_name) for layout in layouts]


# ------------------------------------------------------------ the documented tables


def _names(layout: Layout | ArrayLayout) -> str:
    if isinstance(layout, Layout) and layout in PER_WHEEL:
        return ', '.join(f'`{layout.for_wheel(w).topic}`' for w in topics.WHEELS)
    return f'`{layout.topic}`'


def _cell(field: Field) -> str:
    return f'{field.text} [{field.unit}]' if field.unit else field.text


def _content(layout: Layout | ArrayLayout) -> str:
    if isinstance(layout, ArrayLayout):
        return f'{layout.about}: `{layout.label}`, then `;run=<run_id>` in the layout label'
    if layout.fields[0].path == 'data':
        return f'{_cell(layout.fields[0])} ({layout.about})'
    return layout.about


def topic_rows() -> list[tuple[str, str, str]]:
    """(topic, type, content) of the interface reference's topic table."""
    return [(_names(t), t.type_name.replace('/msg/', '/'), _content(t)) for t in LAYOUTS]


def field_rows() -> list[tuple[str, str, str, str]]:
    """(topic, field, CSV column, meaning [unit]) of the interface reference's field table."""
    rows = []
    for layout in (CMD_APPLIED, ODOMETRY, ACCELERATION, *PER_WHEEL):
        for f in layout.fields[2:]:
            column = f'`{f.column}`' if f.column else ''
            rows.append((f'`{layout.topic}`', f'`{f.path}`', column, _cell(f)))
    inputs = f'`{TYRE_INPUTS.topic}`'
    rows += [(inputs, f'`data[{i}]`', '', _cell(f)) for i, f in enumerate(TYRE_INPUTS.head)]
    start, size = len(TYRE_INPUTS.head), len(AXLE_INPUT)
    for j, f in enumerate(AXLE_INPUT):
        column = f'`{f.column}`' if f.column else ''
        rows.append((inputs, f'`data[{start + j} + {size} i]`', column, _cell(f)))
    return rows


def _table(header: tuple[str, ...], rows: Sequence[tuple[str, ...]]) -> str:
    lines = ['| ' + ' | '.join(row) + ' |' for row in (header, *rows)]
    return '\n'.join([lines[0], '|' + '---|' * len(header), *lines[1:]])


def markdown() -> str:
    """The two topic tables as Markdown, as this table defines them."""
    return (
        _table(('topic', 'type', 'content'), topic_rows())
        + '\n\n'
        + _table(('topic', 'field', 'CSV column', 'meaning [unit]'), field_rows())
    )


if __name__ == '__main__':
    print(markdown())
