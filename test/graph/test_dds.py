"""The graph's Fast DDS profile: where it comes from, and that rmw_fastrtps reads it cleanly."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from nodes.graph_helpers import fresh_domain_id, ros_env

from vehicle_sim.graph import dds
from vehicle_sim.launcher import ros_environment

NS = {'p': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
NODE = 'import rclpy; rclpy.init(); rclpy.create_node("profile_probe"); print("node up")'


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


def test_profile_sets_a_nack_suppression_under_the_heartbeat() -> None:
    """10 ms: samples sent to a remote reader are handled in batches, not one event each; a
    lost one is still repaired at the next heartbeat (50 ms: longer than the suppression)."""
    writer = ET.parse(dds.PROFILE).getroot().find('p:data_writer', NS)
    assert writer is not None

    def seconds(name: str) -> float:
        found = writer.find(f'p:times/p:{name}', NS)
        assert found is not None, name
        sec, nanosec = (found.findtext(f'p:{f}', namespaces=NS) for f in ('sec', 'nanosec'))
        return int(sec or 'x') + 1e-9 * int(nanosec or 'x')

    assert seconds('nackSupressionDuration') == pytest.approx(0.01)
    assert seconds('nackSupressionDuration') < seconds('heartbeatPeriod')


def test_profile_disables_heartbeat_piggyback() -> None:
    root = ET.parse(dds.PROFILE).getroot()
    flag = root.findtext('p:data_writer/p:qos/p:disable_heartbeat_piggyback', namespaces=NS)
    assert flag == 'true'


def test_use_profile_names_ours_when_none_is_named() -> None:
    env: dict[str, str] = {}
    dds.use_profile(env)
    assert env == {'FASTRTPS_DEFAULT_PROFILES_FILE': str(dds.PROFILE)}
    assert dds.PROFILE.is_file()


@pytest.mark.parametrize('name', dds.PROFILE_VARIABLES)
def test_use_profile_keeps_the_users_file(name: str) -> None:
    env = {name: '/etc/my_profiles.xml'}
    dds.use_profile(env)
    assert env == {name: '/etc/my_profiles.xml'}


def test_launcher_passes_the_profile_to_the_nodes() -> None:
    env = ros_environment(base={})
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(dds.PROFILE)


def _start_node(profile: Path) -> subprocess.CompletedProcess[str]:
    base = {**os.environ, 'FASTRTPS_DEFAULT_PROFILES_FILE': str(profile)}
    env = ros_env(fresh_domain_id(), base=base)
    return subprocess.run(
        [sys.executable, '-c', NODE], env=env, capture_output=True, text=True, timeout=60
    )


@pytest.mark.graph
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


@pytest.mark.graph
def test_rmw_reads_the_profile_without_errors() -> None:
    run = _start_node(dds.PROFILE)
    output = run.stdout + run.stderr
    assert run.returncode == 0 and 'node up' in run.stdout, output
    assert 'XMLPARSER' not in output and 'Error' not in output, output
