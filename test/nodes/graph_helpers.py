"""Helpers of the node-graph tests: private DDS domains, a probe node, process checks.

Every process that touches DDS here runs with loopback discovery and a domain id private to
one test (see :func:`fresh_domain_id`).
"""

from __future__ import annotations

import contextlib
import itertools
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from rosbags.highlevel import AnyReader
from std_msgs.msg import Float64MultiArray

from vehicle_sim.analysis import bag_io
from vehicle_sim.analysis.timeseries import COLUMNS
from vehicle_sim.bag.reader import read_messages
from vehicle_sim.graph import messages, topics
from vehicle_sim.graph.codec import FixedCodec
from vehicle_sim.graph.domain import TEST_DOMAINS
from vehicle_sim.graph.qos import GRAPH_QOS
from vehicle_sim.launcher import ros_environment
from vehicle_sim.runner import SimResult

DEADLINE_S = 60.0  # generous: a loaded machine may take seconds to discover or start a node
_DOMAINS = itertools.count()


_DEFAULT_RANGE = f'{TEST_DOMAINS.start}:{len(TEST_DOMAINS)}'


def domain_range() -> tuple[int, int]:
    """(first, count) of the domain ids tests may use: ``VEHICLE_SIM_TEST_DOMAINS=FIRST:COUNT``
    (so that test sessions running side by side never share a domain), else
    :data:`vehicle_sim.graph.domain.TEST_DOMAINS`."""
    first, _, count = os.environ.get('VEHICLE_SIM_TEST_DOMAINS', _DEFAULT_RANGE).partition(':')
    return int(first), int(count)


def fresh_domain_id() -> int:
    """A domain id of :func:`domain_range` that differs for each call of this process (37 is
    prime to 101 and to every count it is given here)."""
    first, count = domain_range()
    return first + (os.getpid() * 13 + next(_DOMAINS) * 37) % count


def ros_env(domain: int, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """Environment for child processes: loopback discovery, ``domain``, the venv's ament prefix."""
    env = dict(os.environ if base is None else base)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(domain)
    return ros_environment(base=env)


class Probe:
    """A test node in a private rclpy Context; raw subscriptions decoded by the graph's codecs."""

    def __init__(self, name: str, domain: int) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def subscribe(
        self, msg_type: type, topic: str, codec: FixedCodec, qos: QoSProfile = GRAPH_QOS
    ) -> list[tuple[Any, ...]]:
        """Decoded field tuples of every message on ``topic``, appended as they arrive."""
        received: list[tuple[Any, ...]] = []
        self.node.create_subscription(
            msg_type, topic, lambda data: received.append(codec.decode(data)), qos, raw=True
        )
        return received

    def spin_until(
        self,
        done: Callable[[], bool],
        what: str,
        alive: Mapping[str, subprocess.Popen[Any]] | None = None,
        timeout_s: float = DEADLINE_S,
    ) -> None:
        """Handle messages until ``done()``; fail if a process of ``alive`` exits or on timeout."""
        deadline = time.monotonic() + timeout_s
        while not done():
            for name, proc in (alive or {}).items():
                code = proc.poll()
                assert code is None, f'{name} exited with code {code} while waiting for {what}'
            assert time.monotonic() < deadline, f'no {what} within {timeout_s:g} s'
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def rosbags_counts(path: Path) -> dict[str, int]:
    """Messages per topic of a bag as the rosbags library reads and deserializes them."""
    counts: dict[str, int] = {}
    with AnyReader([path]) as reader:
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    return counts


def file_contains(path: Path, *texts: str) -> bool:
    try:
        content = path.read_text(errors='replace')
    except OSError:
        return False
    return all(text in content for text in texts)


# -- processes --------------------------------------------------------------------------------


def _stat(pid: int) -> tuple[str, int, int] | None:
    """(state, ppid, start time in clock ticks) of a process, None if it is gone."""
    try:
        text = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return None
    fields = text.rpartition(')')[2].split()
    return fields[0], int(fields[1]), int(fields[19])


def children_of(pid: int) -> dict[int, int]:
    """pid -> start time of the live direct children of ``pid`` (from /proc)."""
    found = {}
    for entry in Path('/proc').iterdir():
        if entry.name.isdigit():
            st = _stat(int(entry.name))
            if st is not None and st[1] == pid and st[0] != 'Z':
                found[int(entry.name)] = st[2]
    return found


def still_running(processes: Mapping[int, int]) -> list[int]:
    """Those of ``processes`` (pid -> start time) that still run (same pid and start time)."""
    alive = []
    for pid, start in processes.items():
        st = _stat(pid)
        if st is not None and st[2] == start and st[0] != 'Z':
            alive.append(pid)
    return alive


def reap(proc: subprocess.Popen[Any]) -> None:
    """Make sure a started node is gone: SIGKILL if it still runs, wait, close its stderr."""
    if proc.poll() is None:
        proc.kill()
        proc.wait()
    if proc.stderr:
        proc.stderr.close()


def kill_leftovers(pids: Iterable[int]) -> None:
    """SIGKILL the given pids (children this test started) if they still exist."""
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def reap_launcher(launcher: subprocess.Popen[Any], nodes: dict[int, int]) -> None:
    """After a test of ``vehicle-sim run/live``: kill the launcher if it still runs, then every
    node of ``nodes`` (pid -> start time, updated with its children) that is still alive."""
    if launcher.poll() is None:
        nodes.update(children_of(launcher.pid))  # a failed wait: stop them too
        launcher.kill()
        launcher.wait()
    kill_leftovers(still_running(nodes))


@dataclass
class Launched:
    """A ``vehicle-sim run/live`` started by :func:`launched_past_one_second`: the process, its
    nodes (pid -> start time) and where its stdout and stderr go."""

    run: subprocess.Popen[bytes]
    nodes: dict[int, int]
    stdout: Path
    stderr: Path


@contextlib.contextmanager
def launched_past_one_second(
    tmp_path: Path, argv: Sequence[str], probe_name: str
) -> Iterator[Launched]:
    """``vehicle-sim ARGV`` in a fresh domain (output in ``tmp_path/run.stdout``, ``.stderr``),
    yielded once the recorder reports 1 s of sim time recorded, with its nodes; on the way out
    the launcher and every node still running are killed."""
    domain = fresh_domain_id()
    stdout, stderr = tmp_path / 'run.stdout', tmp_path / 'run.stderr'
    with stdout.open('wb') as out, stderr.open('wb') as err:
        run = subprocess.Popen(
            [sys.executable, '-m', 'vehicle_sim.cli.main', *argv],
            env=ros_env(domain), stdout=out, stderr=err, stdin=subprocess.DEVNULL,
        )  # fmt: skip
        launched = Launched(run, {}, stdout, stderr)
        probe = Probe(probe_name, domain)
        try:
            progress = probe.subscribe(
                Float64MultiArray, topics.RECORDER_PROGRESS, messages.progress_codec()
            )
            probe.spin_until(
                lambda: bool(progress) and max(progress)[0] >= 1_000_000_000,
                'the recorder past 1 s of sim time',
                alive={'vehicle-sim': run},
            )
            launched.nodes.update(children_of(run.pid))
            yield launched
        finally:
            reap_launcher(run, launched.nodes)
            probe.close()


# A separate process that publishes one steering command like `ros2 topic pub --once`:
# reliable + volatile, after a subscription matched, and waits until it was acknowledged.
PUBLISH_ONCE = """
import sys, time
import rclpy
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

topic, value = sys.argv[1], float(sys.argv[2])
rclpy.init()
node = rclpy.create_node('test_command_publisher')
qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.VOLATILE)
pub = node.create_publisher(Float64, topic, qos)
deadline = time.monotonic() + float(sys.argv[3])
while pub.get_subscription_count() == 0:
    if time.monotonic() > deadline:
        print(f'no subscription on {topic}', file=sys.stderr)
        sys.exit(3)
    rclpy.spin_once(node, timeout_sec=0.05)
pub.publish(Float64(data=value))
acked = pub.wait_for_all_acked(Duration(seconds=float(sys.argv[3])))
node.destroy_node()
rclpy.shutdown()
sys.exit(0 if acked else 4)
"""


def publish_once(env: Mapping[str, str], topic: str, value: str) -> None:
    """Publish one Float64 like `ros2 topic pub --once` from a separate process (PUBLISH_ONCE);
    fail unless a reader matched and acknowledged it."""
    pub = subprocess.run(
        [sys.executable, '-c', PUBLISH_ONCE, topic, value, str(DEADLINE_S)],
        env=env, capture_output=True, text=True, timeout=3 * DEADLINE_S,
    )  # fmt: skip
    assert pub.returncode == 0, pub.stderr


def differences_to_runner(bag: Path, expected: SimResult) -> dict[str, float]:
    """max |bag - in-process run| per column of a recorded run: every CSV column but ``t`` and
    ``yaw`` from the bag's series, ``t`` on the odometry's integer stamps (k dt_ns), ``yaw`` on
    its quaternion (sin and cos of the runner's half yaw), as the chassis publishes them."""
    series = bag_io.read_bag(bag)
    diffs = {
        c: float(np.max(np.abs(series[c] - expected.column(c))))
        for c in COLUMNS
        if c not in ('t', 'yaw')
    }
    codec = messages.odometry_codec()
    odometry = sorted(
        codec.decode(data) for _, _, _, data in read_messages(bag, {topics.ODOMETRY})
    )
    dt_ns = round(expected.scenario.dt * 1e9)
    stamps = np.array([sec * 1_000_000_000 + nsec for sec, nsec, *_ in odometry])
    diffs['t'] = float(np.max(np.abs(stamps - np.arange(len(expected.data)) * dt_ns)))
    half = [0.5 * yaw for yaw in expected.column('yaw').tolist()]
    quaternion = np.array([(math.sin(h), math.cos(h)) for h in half])
    diffs['yaw'] = float(np.max(np.abs(np.array([o[4:6] for o in odometry]) - quaternion)))
    return diffs
