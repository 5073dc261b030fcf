"""Recorder node: end to end in a subprocess.

Every process that touches DDS here runs on loopback only with a test-private domain id.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import rclpy
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from nodes.graph_helpers import fresh_domain_id, rosbags_counts
from rclpy.executors import SingleThreadedExecutor
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, Float64MultiArray

from vehicle_sim import run_info
from vehicle_sim.bag import metadata
from vehicle_sim.bag.reader import read_messages
from vehicle_sim.bag.recover import recover
from vehicle_sim.graph import messages, topics
from vehicle_sim.graph.qos import GRAPH_QOS
from vehicle_sim.params import load_vehicle
from vehicle_sim.run_info import RunInfo
from vehicle_sim.scenario import load_scenario

pytestmark = pytest.mark.graph

DT_NS = 10_000_000
WINDOW_STEPS = 20  # like the chassis: never more than this ahead of the recorder
DEADLINE_S = 60.0
RECORDED = {
    topics.CLOCK: Clock,
    topics.CMD_STEERING: Float64,
    topics.ODOMETRY: Odometry,
    topics.tyre_force('front'): WrenchStamped,
}


@pytest.fixture
def ros_env(monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    """Loopback-only discovery and a domain id private to this test process."""
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_DOMAIN_ID', str(fresh_domain_id()))
    return dict(os.environ)


# -- end to end ------------------------------------------------------------------------------


def _start_recorder(env: dict[str, str], output: Path, *extra: str) -> subprocess.Popen:
    names = ','.join(f"'{n}'" for n in RECORDED)
    return subprocess.Popen(
        [
            sys.executable,
            '-m',
            'vehicle_sim.recorder.node',
            '--ros-args',
            '-p',
            f'output:={output}',
            '-p',
            f'topics:=[{names}]',
            *extra,
        ],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


class _Driver:
    """Publishes lockstep-like steps with the chassis' flow control on recorder progress."""

    def __init__(self) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('test_driver', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.pubs = {n: self.node.create_publisher(c, n, GRAPH_QOS) for n, c in RECORDED.items()}
        self.progress_ns = -1
        self.reports: list[float] = []
        self.progress_codec = messages.progress_codec()
        self.node.create_subscription(
            Float64MultiArray, topics.RECORDER_PROGRESS, self._on_progress, GRAPH_QOS, raw=True
        )
        self.published = dict.fromkeys(RECORDED, 0)

    def _on_progress(self, data: bytes) -> None:
        (value,) = self.progress_codec.decode(data)
        self.reports.append(value)
        self.progress_ns = max(self.progress_ns, int(value))

    def spin_until(self, condition: Callable[[], bool], proc: subprocess.Popen[str]) -> None:
        deadline = time.monotonic() + DEADLINE_S
        while not condition():
            assert proc.poll() is None, f'recorder exited: {proc.communicate()[0]}'
            assert time.monotonic() < deadline, 'timed out waiting for the recorder'
            self.executor.spin_once(timeout_sec=0.05)

    def wait_matched(self, proc: subprocess.Popen) -> None:
        self.spin_until(
            lambda: (
                all(p.get_subscription_count() > 0 for p in self.pubs.values())
                and self.node.count_publishers(topics.RECORDER_PROGRESS) > 0
            ),
            proc,
        )

    def publish_steps(
        self,
        first: int,
        count: int,
        proc: subprocess.Popen,
        skip: frozenset[str] = frozenset(),
        start: int = 0,
    ) -> int:
        """Steps first.. first + count - 1 on every topic but those of ``skip``, of a run
        that started at step ``start``."""
        for step in range(first, first + count):
            if step - start >= WINDOW_STEPS:
                lag_ns = (step - WINDOW_STEPS) * DT_NS
                self.spin_until(lambda lag_ns=lag_ns: self.progress_ns >= lag_ns, proc)
            sec, nanosec = divmod(step * DT_NS, 1_000_000_000)
            clock = Clock()
            clock.clock.sec, clock.clock.nanosec = sec, nanosec
            self.pubs[topics.CLOCK].publish(clock)
            self.pubs[topics.CMD_STEERING].publish(Float64(data=0.001 * step))
            for name in (topics.ODOMETRY, topics.tyre_force('front')):
                if name in skip:
                    continue
                msg = RECORDED[name]()
                msg.header.stamp = clock.clock
                self.pubs[name].publish(msg)
            for name in RECORDED:
                self.published[name] += name not in skip
        return (first + count - 1) * DT_NS

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def driver(ros_env: dict[str, str]) -> Iterator[_Driver]:
    drv = _Driver()
    try:
        yield drv
    finally:
        drv.close()


def _stop(proc: subprocess.Popen, signum: int) -> tuple[int, str]:
    proc.send_signal(signum)
    try:
        out, _ = proc.communicate(timeout=DEADLINE_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return proc.returncode, out


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_signal_finalizes_bag_with_every_message(
    tmp_path: Path, ros_env: dict[str, str], driver: _Driver, signum: int
) -> None:
    output = tmp_path / 'bag'
    proc = _start_recorder(ros_env, output)
    try:
        driver.wait_matched(proc)
        last_ns = driver.publish_steps(0, 400, proc)
        driver.spin_until(lambda: driver.progress_ns >= last_ns, proc)
    finally:
        code, out = _stop(proc, signum)
    assert code == 0, out
    assert rosbags_counts(output) == driver.published
    with AnyReader([output]) as reader:
        assert reader.message_count == sum(driver.published.values())


def test_refuses_existing_bag(tmp_path: Path, ros_env: dict[str, str]) -> None:
    output = tmp_path / 'bag'
    output.mkdir()
    (output / 'metadata.yaml').write_text('x')
    proc = _start_recorder(ros_env, output)
    out, _ = proc.communicate(timeout=DEADLINE_S)
    assert proc.returncode != 0
    assert 'refusing to overwrite' in out


def test_sigkill_then_recover_keeps_all_but_the_last_second(
    tmp_path: Path, ros_env: dict[str, str], driver: _Driver
) -> None:
    output = tmp_path / 'bag'
    proc = _start_recorder(ros_env, output)
    try:
        driver.wait_matched(proc)
        last_ns = driver.publish_steps(0, 450, proc)  # 4.5 s of sim time
        driver.spin_until(lambda: driver.progress_ns >= last_ns, proc)
    finally:
        proc.kill()
        proc.communicate(timeout=DEADLINE_S)
    assert (output / 'metadata.yaml').exists()
    report = recover(output)
    counts = rosbags_counts(output)
    assert sum(counts.values()) == report.message_count
    one_second = round(1e9 / DT_NS) + WINDOW_STEPS
    for name, published in driver.published.items():
        assert counts.get(name, 0) >= published - one_second, (name, counts, published)


@pytest.mark.slow
def test_a_gap_in_a_per_step_topic_is_warned_written_and_shown(
    tmp_path: Path, ros_env: dict[str, str], driver: _Driver
) -> None:
    """Odometry misses steps 100..109 (fewer than the flow-control window): the recorder says
    so, metadata.yaml and bag info too."""
    output = tmp_path / 'bag'
    proc = _start_recorder(ros_env, output)
    try:
        driver.wait_matched(proc)
        driver.publish_steps(0, 100, proc)
        driver.publish_steps(100, 10, proc, skip=frozenset({topics.ODOMETRY}))
        last_ns = driver.publish_steps(110, 100, proc)
        driver.spin_until(lambda: driver.progress_ns >= last_ns, proc)
    finally:
        code, out = _stop(proc, signal.SIGINT)
    assert code == 0, out
    span = '1.000000-1.090000 s (10 steps)'
    assert f'{topics.ODOMETRY}: gap, missing {span}' in out
    assert f'INCOMPLETE recording: {topics.ODOMETRY} misses {span}' in out
    gap = (100 * DT_NS, 109 * DT_NS, 10)
    assert metadata.gaps_of(metadata.read(output)) == {topics.ODOMETRY: [gap]}
    info = subprocess.run(
        [sys.executable, '-m', 'vehicle_sim.cli.main', 'bag', 'info', str(output)],
        capture_output=True, text=True, timeout=DEADLINE_S,
    )  # fmt: skip
    assert info.returncode == 0, info.stderr
    assert f'gap:       {topics.ODOMETRY} misses {span}' in info.stdout


def test_a_recording_that_starts_late_has_a_gap_from_step_0(
    tmp_path: Path, ros_env: dict[str, str], driver: _Driver
) -> None:
    output = tmp_path / 'bag'
    proc = _start_recorder(ros_env, output)
    try:
        driver.wait_matched(proc)
        last_ns = driver.publish_steps(30, 100, proc, start=30)
        driver.spin_until(lambda: driver.progress_ns >= last_ns, proc)
    finally:
        code, out = _stop(proc, signal.SIGINT)
    assert code == 0, out
    gaps = metadata.gaps_of(metadata.read(output))
    assert gaps == dict.fromkeys(
        [topics.CLOCK, topics.ODOMETRY, topics.tyre_force('front')], [(0, 29 * DT_NS, 30)]
    )


def test_tyre_inputs_of_another_run_are_not_written_and_own_ones_log_at_their_step(
    tmp_path: Path, ros_env: dict[str, str], driver: _Driver
) -> None:
    output = tmp_path / 'bag'
    names = f"['{topics.CLOCK}','{topics.TYRE_INPUTS}']"
    proc = _start_recorder(ros_env, output, '-p', f'topics:={names}', '-p', 'run_id:=mine')
    pub = driver.node.create_publisher(Float64MultiArray, topics.TYRE_INPUTS, GRAPH_QOS)
    own, other = messages.tyre_inputs_codec('mine'), messages.tyre_inputs_codec('other')
    steps = 30
    try:
        driver.spin_until(
            lambda: (
                pub.get_subscription_count() > 0
                and driver.pubs[topics.CLOCK].get_subscription_count() > 0
                and driver.node.count_publishers(topics.RECORDER_PROGRESS) > 0
            ),
            proc,
        )
        for step in range(steps):
            values = (float(step), DT_NS / 1e9, *[0.0] * (messages.TYRE_INPUT_SIZE - 2))
            pub.publish(other.encode(values))
            pub.publish(own.encode(values))
        last_ns = driver.publish_steps(0, steps, proc)  # /clock after: log times need none
        driver.spin_until(lambda: driver.progress_ns >= last_ns, proc)
    finally:
        code, out = _stop(proc, signal.SIGINT)
    assert code == 0, out
    assert out.count("ignoring messages of run 'other'") == 1, out
    logged = [
        (log_ns, own.decode_exact(data))
        for _, _, log_ns, data in read_messages(output, {topics.TYRE_INPUTS})
    ]
    assert [log_ns for log_ns, _ in logged] == [k * DT_NS for k in range(steps)]
    assert all(values is not None for _, values in logged)


@pytest.mark.parametrize('given', [True, False], ids=['scenario-and-vehicle', 'neither'])
def test_a_hand_started_recorder_records_the_run_it_is_given(
    tmp_path: Path, ros_env: dict[str, str], driver: _Driver, given: bool
) -> None:
    """``-p scenario:=... -p vehicle:=...`` (README, ros2 run): both in metadata.yaml and in the
    file's MCAP record; without them the bag has neither and the log says so."""
    output = tmp_path / 'bag'
    extra = ['-p', 'scenario:=ex4_braking', '-p', 'vehicle:=ex4_car'] if given else []
    proc = _start_recorder(ros_env, output, *extra)
    try:
        driver.wait_matched(proc)
        last_ns = driver.publish_steps(0, 10, proc)
        driver.spin_until(lambda: driver.progress_ns >= last_ns, proc)
    finally:
        code, out = _stop(proc, signal.SIGINT)
    assert code == 0, out
    info = run_info.of_bag(output)
    (mcap_file,) = output.glob('*.mcap')
    if not given:
        assert info is None and run_info.of_bag(mcap_file) is None
        assert 'no vehicle parameter: the bag records no vehicle' in out
        return
    assert 'no vehicle parameter' not in out
    assert info == RunInfo.of(load_scenario('ex4_braking'), load_vehicle('ex4_car'))
    assert run_info.of_bag(mcap_file) == info  # the MCAP record alone
