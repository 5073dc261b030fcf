"""``vehicle-sim live`` in its own process: the nodes' warnings in its terminal, logs kept after,
commands from `ros2 topic pub --once` applied.

Every process that touches DDS runs on loopback with a domain id of its own test.
"""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest
from geometry_msgs.msg import Vector3Stamped
from nodes.graph_helpers import (
    DEADLINE_S,
    Probe,
    children_of,
    file_contains,
    fresh_domain_id,
    publish_once,
    reap_launcher,
    ros_env,
)
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64, Float64MultiArray

from vehicle_sim.bag.reader import read_messages
from vehicle_sim.graph import messages, topics

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def test_node_warnings_reach_the_terminal_and_the_logs_stay(tmp_path: Path) -> None:
    domain = fresh_domain_id()
    env = {**ros_env(domain), 'ROS_LOG_DIR': str(tmp_path / 'ros_log')}
    out_path, err_path = tmp_path / 'live.stdout', tmp_path / 'live.stderr'
    with out_path.open('wb') as out, err_path.open('wb') as err:
        live = subprocess.Popen(
            [sys.executable, '-m', 'vehicle_sim.cli.main', 'live'],
            env=env, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
        )  # fmt: skip
    probe = Probe('test_live_log_probe', domain)
    nodes: dict[int, int] = {}
    try:
        publish_once(env, topics.CMD_STEERING, 'nan')
        probe.spin_until(
            lambda: file_contains(
                err_path, 'chassis: [WARN]', topics.CMD_STEERING, 'rejected nan'
            ),
            "the chassis' warning on the terminal of vehicle-sim live",
            alive={'vehicle-sim live': live},
        )
        nodes = children_of(live.pid)
        live.send_signal(signal.SIGINT)
        code = live.wait(DEADLINE_S)
    finally:
        reap_launcher(live, nodes)
        probe.close()
        print(f'\nvehicle-sim live stderr:\n{err_path.read_text()}')
    assert code == 0
    last = out_path.read_text().strip().splitlines()[-1]
    assert last.startswith('live: stopped after') and ', logs ' in last, last
    log_dir = Path(last.split(', logs ', 1)[1])
    assert log_dir.parent == tmp_path / 'ros_log' / 'vehicle_sim'
    assert file_contains(log_dir / 'chassis.stderr', 'rejected nan')
    assert {p.name for p in log_dir.glob('*.stderr')} == {
        'chassis.stderr',
        'front_tyre.stderr',
        'rear_tyre.stderr',
    }


# Steering commands sent one after another, each by a new `ros2 topic pub --once`-like process.
STEERS = (0.05, -0.04, 0.03, -0.02)


@pytest.mark.parametrize('record', [False, True], ids=['no-bag', 'bag'])
def test_every_publish_once_command_is_applied(tmp_path: Path, record: bool) -> None:
    """`ros2 topic pub --once` publishes as soon as its first reader matched: that reader must
    be the chassis' (and with --bag, the bag still holds every command)."""
    domain = fresh_domain_id()
    env = {**ros_env(domain), 'ROS_LOG_DIR': str(tmp_path / 'ros_log')}
    bag = tmp_path / 'bag'
    err_path = tmp_path / 'live.stderr'
    with err_path.open('wb') as err:
        live = subprocess.Popen(
            [sys.executable, '-m', 'vehicle_sim.cli.main', 'live',
             *(['--bag', str(bag)] if record else [])],
            env=env, stdout=subprocess.DEVNULL, stderr=err, stdin=subprocess.DEVNULL,
        )  # fmt: skip
    probe = Probe('test_live_once_probe', domain)
    nodes: dict[int, int] = {}
    alive = {'vehicle-sim live': live}
    try:
        applied = probe.subscribe(
            Vector3Stamped, topics.CMD_APPLIED, messages.vector3_codec('base_link')
        )
        progress = probe.subscribe(
            Float64MultiArray, topics.RECORDER_PROGRESS, messages.progress_codec()
        )
        # Every node up: the chassis steps and, with --bag, the recorder reports progress.
        probe.spin_until(lambda: bool(applied) and (bool(progress) or not record),
                         'the live graph running', alive=alive)  # fmt: skip
        nodes = children_of(live.pid)
        for steer in STEERS:
            publish_once(env, topics.CMD_STEERING, str(steer))
            probe.spin_until(lambda s=steer: applied[-1][2] == s, f'steer {steer} applied',
                             alive=alive, timeout_s=10.0)  # fmt: skip
        live.send_signal(signal.SIGINT)
        code = live.wait(DEADLINE_S)
    finally:
        reap_launcher(live, nodes)
        probe.close()
        print(f'\nvehicle-sim live stderr:\n{err_path.read_text()}')
    assert code == 0
    if record:
        steers = [
            deserialize_message(data, Float64).data
            for _, _, _, data in read_messages(bag, {topics.CMD_STEERING})
        ]
        assert steers == list(STEERS)
