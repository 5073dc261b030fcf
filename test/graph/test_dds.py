"""The graph's Fast DDS profile: where it comes from, and that rmw_fastrtps reads it cleanly."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from nodes.graph_helpers import fresh_domain_id, ros_env

from vehicle_sim.graph import dds, topics
from vehicle_sim.launcher import ros_environment

NS = {'p': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
NODE = 'import rclpy; rclpy.init(); rclpy.create_node("profile_probe"); print("node up")'
# Fast DDS runs each asynchronous writer's sends in a thread of its own, named dds.asyn.*.
WRITER = """
import glob, sys
import rclpy
from nav_msgs.msg import Odometry
from vehicle_sim.graph.qos import GRAPH_QOS

def senders():
    return sum(open(p).read().startswith('dds.asyn') for p in glob.glob('/proc/self/task/*/comm'))

rclpy.init()
node = rclpy.create_node('writer_probe')
before = senders()
node.create_publisher(Odometry, sys.argv[1], GRAPH_QOS)
print('asynchronous writers', senders() - before)
"""


def test_profile_sets_a_50_ms_writer_heartbeat() -> None:
    root = ET.parse(dds.PROFILE).getroot()
    writer = root.find('p:data_writer', NS)
    assert writer is not None and writer.get('is_default_profile') == 'true'
    period = writer.find('p:times/p:heartbeatPeriod', NS)
    assert period is not None
    seconds = int(period.findtext('p:sec', namespaces=NS)) + 1e-9 * int(
        period.findtext('p:nanosec', namespaces=NS)
    )
    assert seconds == pytest.approx(0.05)


def test_profile_disables_heartbeat_piggyback() -> None:
    root = ET.parse(dds.PROFILE).getroot()
    flag = root.findtext('p:data_writer/p:qos/p:disable_heartbeat_piggyback', namespaces=NS)
    assert flag == 'true'


def _writers() -> dict[str, ET.Element]:
    root = ET.parse(dds.PROFILE).getroot()
    return {w.get('profile_name', ''): w for w in root.findall('p:data_writer', NS)}


def _publish_mode(writer: ET.Element) -> str | None:
    return writer.findtext('p:qos/p:publishMode/p:kind', namespaces=NS)


def test_profile_keeps_every_writer_synchronous_but_the_control_ticks() -> None:
    writers = _writers()
    assert set(writers) == {'vehicle_sim_writer', topics.CONTROL_TICK}
    assert _publish_mode(writers['vehicle_sim_writer']) == 'SYNCHRONOUS'
    assert _publish_mode(writers[topics.CONTROL_TICK]) == 'ASYNCHRONOUS'


def test_the_tick_writer_profile_repeats_the_default_but_for_its_mode() -> None:
    def settings(writer: ET.Element) -> list[tuple[str, str]]:
        return [
            (e.tag, (e.text or '').strip())
            for e in writer.iter()
            if e is not writer and 'publishMode' not in e.tag and e.tag.split('}')[1] != 'kind'
        ]

    writers = _writers()
    assert settings(writers[topics.CONTROL_TICK]) == settings(writers['vehicle_sim_writer'])


def test_use_profile_names_ours_when_none_is_named() -> None:
    env: dict[str, str] = {}
    dds.use_profile(env)
    assert env == {
        'FASTRTPS_DEFAULT_PROFILES_FILE': str(dds.PROFILE),
        'RMW_FASTRTPS_PUBLICATION_MODE': 'AUTO',
    }
    assert dds.PROFILE.is_file()


def test_use_profile_keeps_the_users_publication_mode() -> None:
    env = {'RMW_FASTRTPS_PUBLICATION_MODE': 'SYNCHRONOUS'}
    dds.use_profile(env)
    assert env['RMW_FASTRTPS_PUBLICATION_MODE'] == 'SYNCHRONOUS'


@pytest.mark.parametrize('name', dds.PROFILE_VARIABLES)
def test_use_profile_keeps_the_users_file(name: str) -> None:
    env = {name: '/etc/my_profiles.xml'}
    dds.use_profile(env)
    assert env == {name: '/etc/my_profiles.xml'}


def test_launcher_passes_the_profile_to_the_nodes() -> None:
    env = ros_environment(base={})
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(dds.PROFILE)
    assert env['RMW_FASTRTPS_PUBLICATION_MODE'] == 'AUTO'


@pytest.mark.parametrize(('topic', 'added'), [(topics.CONTROL_TICK, 1), (topics.ODOMETRY, 0)])
def test_only_the_tick_writer_publishes_asynchronously(topic: str, added: int) -> None:
    # What rmw_fastrtps makes of the profile: an asynchronous writer starts a sender thread.
    ours = (*dds.PROFILE_VARIABLES, dds.PUBLICATION_MODE[0])
    base = {k: v for k, v in os.environ.items() if k not in ours}
    env = ros_env(fresh_domain_id(), base=base)  # the launcher's environment
    run = subprocess.run(
        [sys.executable, '-c', WRITER, topic], env=env, capture_output=True, text=True, timeout=60
    )
    assert f'asynchronous writers {added}' in run.stdout, run.stdout + run.stderr


def _start_node(profile: Path) -> subprocess.CompletedProcess[str]:
    base = {**os.environ, 'FASTRTPS_DEFAULT_PROFILES_FILE': str(profile)}
    env = ros_env(fresh_domain_id(), base=base)
    return subprocess.run(
        [sys.executable, '-c', NODE], env=env, capture_output=True, text=True, timeout=60
    )


@pytest.mark.parametrize(
    ('good', 'bad'),
    [('<sec>0</sec>', '<sec>soon</sec>'), ('heartbeat_piggyback>', 'heartbeat_piggybak>')],
    ids=['bad value', 'unknown element'],
)
def test_rmw_reports_a_broken_profile(tmp_path: Path, good: str, bad: str) -> None:
    # The check of the clean run below must see a broken profile, or it would prove nothing.
    broken = tmp_path / 'broken.xml'
    text = dds.PROFILE.read_text()
    assert good in text
    broken.write_text(text.replace(good, bad))
    run = _start_node(broken)
    assert 'XMLPARSER' in run.stdout + run.stderr  # Fast DDS logs to stdout


def test_rmw_reads_the_profile_without_errors() -> None:
    run = _start_node(dds.PROFILE)
    output = run.stdout + run.stderr
    assert run.returncode == 0 and 'node up' in run.stdout, output
    assert 'XMLPARSER' not in output and 'Error' not in output, output
