"""The topic table: the documented topic tables, CSV columns and lockstep layouts follow it."""

from __future__ import annotations

import re
import subprocess
import sys

import docs_site
import pytest

from vehicle_sim.graph import fields, messages, topics
from vehicle_sim.launcher import run_topic
from vehicle_sim.physics.step import COLUMNS
from vehicle_sim.physics.wheel import AxleInput


def test_the_interface_reference_renders_the_topic_tables() -> None:
    assert {'topics', 'fields'} <= set(docs_site.tables_on())


def test_the_topic_table_shows_the_table() -> None:
    assert docs_site.rendered('topics') == docs_site.shown(fields.topic_rows())


def _tabled() -> list[str]:
    """The topic table's topic names, a placeholder such as ``<command>`` as a pattern."""
    cells = [name.strip('` ') for row in fields.topic_rows() for name in row[0].split(',')]
    return [re.escape(name).replace(re.escape('<command>'), '[a-z_]+') for name in cells]


def _named() -> set[str]:
    """Every topic the code names: the constants and topic functions of graph/topics.py (each
    wheel, each command's echo) and the run description of a split graph (launcher)."""
    named = {v for k, v in vars(topics).items() if k.isupper() and str(v).startswith('/')}
    named |= {
        f(w) for f in (topics.tyre_force, topics.tyre_slip, topics.wheel_joint_state)
        for w in topics.WHEELS
    }  # fmt: skip
    named |= {topics.received_command(t) for t in topics.COMMAND_TOPICS}
    return named | {run_topic.RUN_TOPIC}


def test_every_topic_the_code_names_has_a_row_of_the_topic_table() -> None:
    assert {'/vehicle_sim/run', '/vehicle/run_end', '/vehicle/rear_tyre/slip'} <= _named()
    unlisted = [t for t in _named() if not any(re.fullmatch(p, t) for p in _tabled())]
    assert unlisted == []


def test_the_teleop_nodes_topics_are_named_in_the_topic_table() -> None:
    """/cmd_vel and /joy were missing from it: the nodes named them themselves."""
    from vehicle_sim.nodes import cmd_vel, joy_teleop

    subscribed = {f'/{cmd_vel.CMD_VEL}', f'/{joy_teleop.JOY_TOPIC}'}
    assert subscribed == {'/cmd_vel', '/joy'}
    assert subscribed <= _named()
    assert [t for t in subscribed if not any(re.fullmatch(p, t) for p in _tabled())] == []


def test_the_field_table_shows_the_table() -> None:
    assert docs_site.rendered('fields') == docs_site.shown(fields.field_rows())


def test_every_csv_column_has_one_field_and_a_unit() -> None:
    carried = [f.column for layout in fields.column_layouts() for f in layout.fields if f.column]
    carried += [f.column for _, f in fields.TYRE_INPUTS.columns()]
    assert sorted(carried) == sorted(set(carried))  # one field per column
    # t is the stamp, yaw the odometry's quaternion
    assert sorted([*carried, fields.TIME[0], fields.YAW[0]]) == sorted(COLUMNS)
    assert set(fields.units()) == set(COLUMNS)


def test_axle_inputs_follow_the_physics_order() -> None:
    names = [f.name for f in fields.AXLE_INPUT]
    assert [n if n in AxleInput._fields else f'{n}_torque' for n in names] == list(
        AxleInput._fields
    )


def test_tyre_inputs_offsets() -> None:
    assert fields.axle_inputs('front') == slice(2, 8)
    assert fields.axle_inputs('rear') == slice(8, 14)
    assert messages.TYRE_INPUT_SIZE == 14


@pytest.mark.parametrize(
    ('layout', 'label'),
    [  # the labels on the wire (and in every recorded bag) stay as they were
        (
            fields.TYRE_INPUTS,
            'k,dt,front:vx,vsy,fz,dfz,drive,brake,rear:vx,vsy,fz,dfz,drive,brake',
        ),
        (fields.PLAYER_COMMAND, 'k0,n,per step: steering_angle,drive_torque,brake_torque'),
        (fields.RECORDER_PROGRESS, 'written_until_ns'),
        (fields.RUN_END, 'last_step,dt_ns'),
    ],
)
def test_layout_labels(layout: fields.ArrayLayout, label: str) -> None:
    assert layout.label == label


def test_slip_and_applied_commands_share_the_vector3_codec() -> None:
    assert fields.TYRE_SLIP.paths == fields.CMD_APPLIED.paths


@pytest.mark.parametrize('layout', fields.column_layouts(), ids=lambda layout: layout.topic)
def test_codecs_carry_the_table_fields(layout: fields.Layout) -> None:
    codec = messages.codec_of(layout)
    assert codec.fields == layout.paths
    assert codec.msg_type.__name__ == layout.type_name.rsplit('/', 1)[1]


def test_the_table_imports_no_ros() -> None:
    code = (
        'import sys, vehicle_sim.graph.fields, vehicle_sim.physics.step; '
        'print(sorted(m for m in sys.modules if re.match("rclpy|rosidl|std_msgs", m)))'
    )
    out = subprocess.run(
        [sys.executable, '-c', f'import re; {code}'], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == '[]'


def test_readme_table_is_printed_by_the_module() -> None:
    out = subprocess.run(
        [sys.executable, '-m', 'vehicle_sim.graph.fields'], capture_output=True, text=True
    )
    assert out.returncode == 0
    assert out.stdout == fields.markdown() + '\n'
    assert re.search(
        r'\| `/vehicle/tyre_inputs` \| `data\[5 \+ 6 i\]` \| `dfz_<wheel>` \|', out.stdout
    )
