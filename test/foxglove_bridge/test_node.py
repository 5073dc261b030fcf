"""The Foxglove bridge in a live run, seen from a WebSocket client as Foxglove sees it: the
server info, the advertised channels with the bag's schemas, and odometry messages that are the
bag's own, a throttled subset of them. A port it cannot bind fails the node, and ``live``."""

from __future__ import annotations

import asyncio
import json
import struct
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from nodes.graph_helpers import (
    DEADLINE_S,
    Probe,
    children_of,
    file_contains,
    fresh_domain_id,
    reap_launcher,
    ros_env,
)
from ports import free_port
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from websockets.asyncio.client import connect
from websockets.exceptions import ConnectionClosed

from vehicle_sim.bag import schema
from vehicle_sim.bag.reader import read_messages
from vehicle_sim.cli.main import main
from vehicle_sim.foxglove_bridge.channels import forwarded_topics
from vehicle_sim.graph import messages, topics
from vehicle_sim.launcher import sessions

pytestmark = [pytest.mark.graph, pytest.mark.slow]

# foxglove-sdk's server speaks protocol v1 under the name 'foxglove.sdk.v1' and refuses a client
# that offers only the older name 'foxglove.websocket.v1'; Foxglove offers both.
SUBPROTOCOLS = ['foxglove.sdk.v1', 'foxglove.websocket.v1']
MESSAGE_DATA = 0x01  # the binary opcode of a message: u8 op, u32 subscription, u64 log time
TIME = 0x02  # the binary opcode of the server's time: u8 op, u64 time [ns]
DURATION_S = 6.0  # sim time of the run, at rate 1
RATE_HZ = 20.0  # the bridge's throttle in the test (default 50)


def bridge_readers(probe: Probe, topic: str) -> list[Any]:
    """The bridge's ROS subscriptions on ``topic`` (DDS discovery's view: rmw's graph)."""
    infos = probe.node.get_subscriptions_info_by_topic(topic)
    return [info for info in infos if info.node_name == 'foxglove_bridge']


async def watch_odometry(
    port: int, probe: Probe
) -> tuple[dict[str, Any], list[dict[str, Any]], list[bytes], list[Any]]:
    """Connect, read the server info and the advertisement, subscribe to the odometry and
    collect its messages until the server closes the connection (the run ended); with the
    first message, the bridge's readers of the odometry and of the acceleration."""
    async with connect(f'ws://127.0.0.1:{port}', subprotocols=SUBPROTOCOLS) as ws:  # type: ignore[arg-type]
        assert ws.subprotocol == 'foxglove.sdk.v1'
        info = json.loads(await ws.recv())
        advertised = json.loads(await ws.recv())
        assert advertised['op'] == 'advertise', advertised
        channels = advertised['channels']
        odometry = next(c for c in channels if c['topic'] == topics.ODOMETRY)
        subscribe = {'op': 'subscribe', 'subscriptions': [{'id': 7, 'channelId': odometry['id']}]}
        await ws.send(json.dumps(subscribe))
        received: list[bytes] = []
        readers: list[Any] = []
        try:
            async for frame in ws:
                if isinstance(frame, bytes):
                    received.append(frame)  # messages and the server's time
                # (again until the probe's discovery has seen the odometry reader: the data can
                # come before the probe learns of the reader, CI once saw none)
                if (
                    not (readers and readers[0])
                    and isinstance(frame, bytes)
                    and frame[0] == MESSAGE_DATA
                ):
                    readers = [bridge_readers(probe, t) for t in (topics.ODOMETRY,
                               topics.ACCELERATION)]  # fmt: skip
        except ConnectionClosed:
            pass  # the bridge exits at the end of the run
    return info, channels, received, readers


def test_odometry_reaches_a_websocket_client_as_recorded(tmp_path: Path) -> None:
    domain, port = fresh_domain_id(), free_port()
    env = {**ros_env(domain), 'ROS_LOG_DIR': str(tmp_path / 'ros_log')}
    bag = tmp_path / 'bag'
    err_path = tmp_path / 'live.stderr'
    start = time.monotonic()
    with err_path.open('wb') as err:
        live = subprocess.Popen(
            [sys.executable, '-m', 'vehicle_sim.cli.main', 'live', '--duration', str(DURATION_S),
             '--bag', str(bag), '--foxglove', str(port), '--foxglove-rate', str(RATE_HZ)],
            env=env, stdout=subprocess.DEVNULL, stderr=err, stdin=subprocess.DEVNULL,
        )  # fmt: skip
    probe = Probe('test_foxglove_probe', domain)
    nodes: dict[int, int] = {}
    try:
        probe.spin_until(
            lambda: file_contains(bag / 'log' / 'foxglove_bridge.stderr', f'127.0.0.1:{port}'),
            'the bridge serving',
            alive={'vehicle-sim live': live},
        )
        nodes = children_of(live.pid)
        info, channels, received, readers = asyncio.run(
            asyncio.wait_for(watch_odometry(port, probe), DEADLINE_S)
        )
        code = live.wait(DEADLINE_S)
        wall_s = time.monotonic() - start
    finally:
        reap_launcher(live, nodes)
        probe.close()
        print(f'\nvehicle-sim live stderr:\n{err_path.read_text()}')
    assert code == 0
    assert info['op'] == 'serverInfo' and info['name'] == 'vehicle_sim'
    assert {c['topic'] for c in channels} == {spec.name for spec in forwarded_topics()}
    for channel in channels:
        assert channel['encoding'] == 'cdr' and channel['schemaEncoding'] == 'ros2msg'
        assert channel['schema'] == schema.message_definition(channel['schemaName'])
    (odometry,) = (c for c in channels if c['topic'] == topics.ODOMETRY)
    assert odometry['schemaName'] == 'nav_msgs/msg/Odometry'

    recorded = {t: data for _, _, t, data in read_messages(bag, [topics.ODOMETRY])}
    assert len(recorded) == round(DURATION_S / 0.001) + 1  # every step, 0 to the end
    codec = messages.odometry_codec()
    times = [struct.unpack_from('<Q', f, 1)[0] for f in received if f[0] == TIME]
    assert times == sorted(times) and times[-1] <= max(recorded)  # sim time, never back
    assert 'time' in info['capabilities']
    # Only the subscribed topic has a ROS reader, one that can never hold the graph back (its
    # history depth is not announced in discovery).
    (odometry_reader,), acceleration_readers = readers
    assert acceleration_readers == []
    assert odometry_reader.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
    assert odometry_reader.qos_profile.durability == DurabilityPolicy.VOLATILE
    stamps = []
    for frame in (f for f in received if f[0] != TIME):
        op, subscription, log_time = struct.unpack_from('<BIQ', frame)
        payload = frame[struct.calcsize('<BIQ') :]
        assert (op, subscription) == (MESSAGE_DATA, 7)
        assert log_time in recorded, f'{log_time} ns: no such odometry in the bag'
        assert payload == recorded[log_time]  # the graph's bytes, not re-encoded
        values = codec.decode(payload)
        assert values == codec.decode(recorded[log_time])
        assert values[0] * 1_000_000_000 + values[1] == log_time  # header stamp = log time
        stamps.append(log_time)
    # A throttled subset: never more than RATE_HZ per wall second, newest first, no repeats.
    assert len(stamps) >= 3, f'{len(stamps)} odometry messages forwarded'
    assert len(stamps) <= RATE_HZ * wall_s + 1, (len(stamps), wall_s)
    assert stamps == sorted(set(stamps))


def test_a_port_it_cannot_bind_fails_the_node_naming_it(tmp_path: Path, held_port: int) -> None:
    env = ros_env(fresh_domain_id())
    bridge = subprocess.run(
        [sys.executable, '-m', 'vehicle_sim.foxglove_bridge.node', '--ros-args',
         '-p', f'port:={held_port}'],
        env=env, capture_output=True, text=True, timeout=DEADLINE_S, check=False,
    )  # fmt: skip
    assert bridge.returncode == 2, bridge.stderr
    assert (
        f'error: foxglove_bridge: parameter port = {held_port}: cannot serve on '
        f'127.0.0.1:{held_port}'
    ) in bridge.stderr
    assert 'Traceback' not in bridge.stderr


def test_a_port_taken_after_the_check_fails_live_naming_it(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    tmp_path: Path,
    held_port: int,
) -> None:
    """Taken between the check and the server's start: the bridge fails, ``live`` exits 1."""
    monkeypatch.setenv('ROS_DOMAIN_ID', str(fresh_domain_id()))
    monkeypatch.setattr(sessions, 'check_options', lambda _options: None)
    code = main(['live', '--duration', '30', '--bag', str(tmp_path / 'bag'),
                 '--foxglove', str(held_port)])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 1, err
    assert "error: node 'foxglove_bridge' exited with code 2" in err
    assert f'cannot serve on 127.0.0.1:{held_port}' in err
