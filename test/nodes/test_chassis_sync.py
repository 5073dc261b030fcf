"""Synchronous controllers through the graph: the plain-rclpy example controller closes the loop
deterministically (the same numbers twice, once under CPU load, and when it takes 50 ms per
tick), its answers apply exactly from tick + control_delay on; a controller killed mid-run or
answering out of range stops the run with an error naming it, the tick and the topic, the bag
finalized; a controller answering a tick twice with different values (at once or a tick
late) or two of one name give the same error in two runs, an identical repeat the same
numbers. Then the chassis' bookkeeping of answers without a graph."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import yaml
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message

from vehicle_sim.analysis import bag_io
from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries
from vehicle_sim.bag.reader import BagReader, read_messages
from vehicle_sim.command_limits import CommandLimits
from vehicle_sim.graph import messages, topics
from vehicle_sim.graph.domain import DISCOVERY_SETTLE_S
from vehicle_sim.launcher import LaunchError
from vehicle_sim.launcher.run import SyncControl, run_graph
from vehicle_sim.nodes.chassis_sync import ControllerError, SyncControllers
from vehicle_sim.physics.chassis import Commands
from vehicle_sim.scenario import resolve_scenario

from .graph_helpers import Probe, children_of, ros_env

EXAMPLE = Path(__file__).resolve().parents[2] / 'examples' / 'minimal_controller.py'
NAME = 'lateral'
DURATION = 0.5  # [s] sim: 50 ticks at the default period
K_Y, K_YAW, MAX_STEER, DRIVE = 0.05, 0.5, 0.5, 200.0  # the example's defaults


@pytest.fixture
def scenario(tmp_path: Path) -> Path:
    """A short step steer from 0.2 s, starting with a yaw rate (the controller steers back to
    y = 0 and wins over the step)."""
    data = yaml.safe_load(resolve_scenario('ex4_step_steer_small').read_text())
    data['events'][0]['time'] = 0.2
    data.update(name='sync_loop', duration=DURATION, initial={'u': 20.0, 'v': 0.0, 'r': 0.2})
    path = tmp_path / 'sync_loop.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def start_controller(domain: int, log: Path, **params: object) -> subprocess.Popen[bytes]:
    argv = [sys.executable, str(EXAMPLE), '--ros-args', '-r', f'__node:={NAME}']
    for key, value in params.items():
        argv += ['-p', f'{key}:={value}']
    with log.open('wb') as out:
        return subprocess.Popen(argv, env=ros_env(domain), stdout=out, stderr=subprocess.STDOUT)


@pytest.fixture
def controllers() -> Iterator[list[subprocess.Popen[bytes]]]:
    """Controller processes a test started; killed if still running at its end."""
    started: list[subprocess.Popen[bytes]] = []
    yield started
    for proc in started:
        if proc.poll() is None:
            proc.kill()
        proc.wait()


@dataclass(frozen=True)
class Loop:
    bag: Path
    series: TimeSeries


def closed_loop(
    scenario: Path,
    tmp: Path,
    domain: int,
    controllers: list[subprocess.Popen[bytes]],
    sync: SyncControl | None = None,
    **params: object,
) -> Loop:
    """One graph run with the example controller (``params``) in the loop, recorded."""
    tmp.mkdir()
    sync = sync or SyncControl((NAME,))
    period = {'control_period': sync.period or 10}
    proc = start_controller(domain, tmp / 'controller.log', **period, **params)
    controllers.append(proc)
    run_graph(str(scenario), bag=tmp / 'bag', sync=sync)
    assert proc.wait(timeout=60) == 0  # it exits on the end of the run
    return Loop(tmp / 'bag', bag_io.read_bag(tmp / 'bag'))


def odometry(bag: Path) -> dict[int, tuple[float, float, float]]:
    """Step -> (y, qz, qw) of every odometry message of the bag."""
    found = {}
    for _, _, _, data in read_messages(bag, {topics.ODOMETRY}):
        msg = deserialize_message(data, Odometry)
        ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        pose = msg.pose.pose
        found[round(ns / 1e6)] = (pose.position.y, pose.orientation.z, pose.orientation.w)
    return found


def expected_steer(bag: Path, series: TimeSeries, period: int, delay: int) -> np.ndarray:
    """The steer of every step by the protocol: the scenario's before the first answer
    applies, then the example's law on the odometry of the last tick k with k + delay <= step."""
    odom = odometry(bag)
    steer = series['steering_angle'].copy()
    for step in range(delay, len(steer)):
        tick = (step - delay) // period * period
        y, qz, qw = odom[tick]
        law = -(K_Y * y + K_YAW * 2.0 * math.atan2(qz, qw))
        steer[step] = max(-MAX_STEER, min(MAX_STEER, law))
    return steer


@pytest.mark.graph
@pytest.mark.parametrize(('period', 'delay'), [(10, 0), (7, 1), (4, 10)])
def test_answers_apply_from_tick_plus_delay(
    scenario: Path,
    tmp_path: Path,
    domain: int,
    controllers: list[subprocess.Popen[bytes]],
    period: int,
    delay: int,
) -> None:
    """Delay 1 cannot deadlock (odometry t_k is out before step k+1 waits for the answer);
    a delay beyond the period keeps several ticks in flight."""
    sync = SyncControl((NAME,), period, delay)
    loop = closed_loop(scenario, tmp_path / 'run', domain, controllers, sync)
    in_force = delay or period
    steer = loop.series['steering_angle']
    np.testing.assert_array_equal(steer, expected_steer(loop.bag, loop.series, period, in_force))
    drive = loop.series['drive_torque']
    assert np.all(drive[:in_force] == 0.0) and np.all(drive[in_force:] == DRIVE)
    assert np.all(loop.series['brake_torque'] == 0.0)  # NaN: the scenario's
    assert steer[300] != 0.02  # the controller wins over the step steer from 0.2 s


@pytest.mark.slow
@pytest.mark.graph
def test_the_same_closed_loop_twice_under_load_and_slow_gives_the_same_numbers(
    scenario: Path, tmp_path: Path, domain: int, controllers: list[subprocess.Popen[bytes]]
) -> None:
    first = closed_loop(scenario, tmp_path / 'a', domain, controllers)
    hogs = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(2)]
    try:
        again = closed_loop(scenario, tmp_path / 'b', domain, controllers)  # under CPU load
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()
    slow = closed_loop(scenario, tmp_path / 'c', domain, controllers, sleep=0.05)
    assert first.series.n_samples == round(DURATION * 1000) + 1
    assert abs(first.series['y'][-1]) > 0.0  # the loop did steer
    for name in COLUMNS:
        np.testing.assert_array_equal(again.series[name], first.series[name], err_msg=name)
        np.testing.assert_array_equal(slow.series[name], first.series[name], err_msg=name)


@pytest.mark.graph
def test_an_answer_out_of_range_stops_the_run(
    scenario: Path, tmp_path: Path, domain: int, controllers: list[subprocess.Popen[bytes]]
) -> None:
    with pytest.raises(LaunchError) as failed:
        closed_loop(scenario, tmp_path / 'run', domain, controllers, drive_torque=30000.0)
    report = str(failed.value)
    print(f'\nreport: {report}')
    assert report.startswith("node 'chassis' exited with code 1")
    assert (
        f"node 'chassis' exited with code 1: chassis: controller {NAME!r} answered tick 0 "
        f'(t = 0 s) on {topics.CMD_SYNC} '
        'with drive_torque = 30000.0: |drive torque| must be <= max_drive_torque = 20000.0 N m'
    ) in report
    BagReader(tmp_path / 'run' / 'bag').scan()  # finalized: readable without recovery


@pytest.mark.graph
def test_a_controller_killed_mid_run_is_named(
    scenario: Path, tmp_path: Path, domain: int, controllers: list[subprocess.Popen[bytes]]
) -> None:
    # Long enough (30 s sim, at least 30 s wall at 10 ms per tick) that the probe, which the
    # chassis does not wait for, is matched long before the end on a loaded machine.
    data = yaml.safe_load(scenario.read_text())
    scenario.write_text(yaml.safe_dump({**data, 'duration': 30.0}))
    proc = start_controller(domain, tmp_path / 'controller.log', sleep=0.01)
    controllers.append(proc)
    probe = Probe('probe', domain)
    seen = probe.subscribe(Odometry, topics.ODOMETRY, messages.odometry_codec())
    killed: list[str] = []

    def kill_when_running() -> None:
        """Kill the controller once the odometry of 0.1 s is out (the launcher needs the
        main thread)."""
        try:
            probe.spin_until(lambda: any(s[1] >= 100_000_000 for s in seen), 'odometry 0.1 s')
            killed.append('killed')
        finally:
            proc.kill()
            probe.close()

    before = set(children_of(os.getpid()))
    killer = threading.Thread(target=kill_when_running)
    killer.start()
    try:
        with pytest.raises(LaunchError) as failed:
            run_graph(str(scenario), bag=tmp_path / 'bag', timeout=2.0, sync=SyncControl((NAME,)))
    finally:
        killer.join()
    assert killed, 'killed before the run was under way'
    assert set(children_of(os.getpid())) <= before | {proc.pid}
    report = str(failed.value)
    print(f'\nreport: {report}')
    pattern = (
        r"^node 'chassis' exited with code 1: chassis: no answer to tick (\d+)0 "
        rf"\(t = [0-9.]+ s\) from node '{NAME}' on {topics.CMD_SYNC} within 2 s"
    )
    assert re.search(pattern, report), report
    BagReader(tmp_path / 'bag').scan()  # finalized: readable without recovery


@pytest.mark.graph
def test_the_example_exits_1_when_the_chassis_leaves_without_the_end(
    tmp_path: Path, domain: int, controllers: list[subprocess.Popen[bytes]]
) -> None:
    """A chassis gone without its /vehicle/run_end (stopped on another host, or the message
    lost) ends the example too, with code 1 and a line saying why, instead of a spin for
    ever."""
    probe = Probe('chassis', domain)  # what the example looks for: a reader of its answers
    probe.node.create_subscription(Vector3Stamped, topics.CMD_SYNC, lambda _: None, 10)
    probe.node.create_publisher(Odometry, topics.ODOMETRY, 10)
    proc = start_controller(domain, tmp_path / 'controller.log')
    controllers.append(proc)
    try:
        probe.spin_until(
            lambda: probe.node.count_subscribers(topics.ODOMETRY) > 0,
            "the example's odometry subscription",
            alive={'controller': proc},
        )
    finally:
        probe.close()  # the chassis leaves without announcing the end
    assert proc.wait(timeout=60.0) == 1
    log = (tmp_path / 'controller.log').read_text()
    assert 'the chassis left the graph 2 s ago without announcing the end of the run' in log


TICKS_ONLY = 'ticks_only'


def serve_ticks(probe: Probe, ticks: list[bytes], done: threading.Event) -> None:
    """A controller in plain rclpy (its defaults: reliable, volatile, depth 10) that reads only
    the tick topic: each tick's bytes into ``ticks``, answered with NaN, until ``done``."""
    answers = probe.node.create_publisher(Vector3Stamped, topics.CMD_SYNC, 10)

    def on_tick(data: bytes) -> None:
        ticks.append(data)
        answer = Vector3Stamped()
        answer.header.stamp = deserialize_message(data, Odometry).header.stamp
        answer.header.frame_id = TICKS_ONLY
        answer.vector.x = answer.vector.y = answer.vector.z = math.nan
        answers.publish(answer)

    try:
        probe.spin_until(lambda: answers.get_subscription_count() > 0, 'the chassis')
        probe.node.create_subscription(Odometry, topics.CONTROL_TICK, on_tick, 10, raw=True)
        probe.spin_until(done.is_set, 'the end of the run', timeout_s=600.0)
    finally:
        probe.close()


@pytest.mark.graph
def test_a_controller_on_the_tick_topic_gets_each_ticks_odometry_there(
    scenario: Path, tmp_path: Path, domain: int
) -> None:
    """The chassis starts for a controller subscribed to the tick topic alone; there it gets
    exactly the ticks' /vehicle/odometry messages, the same bytes; the bag has no tick topic."""
    period = 7
    ticks: list[bytes] = []
    done = threading.Event()
    controller = threading.Thread(
        target=serve_ticks, args=(Probe(TICKS_ONLY, domain), ticks, done)
    )
    controller.start()
    try:
        run_graph(str(scenario), bag=tmp_path / 'bag', sync=SyncControl((TICKS_ONLY,), period, 1))
    finally:
        done.set()
        controller.join()
    bag = list(read_messages(tmp_path / 'bag', {topics.ODOMETRY, topics.CONTROL_TICK}))
    assert {topic for topic, *_ in bag} == {topics.ODOMETRY}  # the tick topic: not recorded
    odometry = {log_time: data for _, _, log_time, data in bag}  # log time: the stamp
    assert len(odometry) == round(DURATION * 1000) + 1
    assert ticks == [odometry[k * 1_000_000] for k in range(0, len(odometry), period)]


# A controller that answers a tick twice, or two of one name: the same error in two runs --------

STEER, SECOND = 0.1, 0.3  # [rad] the first answer's steer, a different second one's


def answer_message(name: str, tick: int, steer: float) -> Vector3Stamped:
    msg = Vector3Stamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(tick * 1_000_000, 1_000_000_000)
    msg.header.frame_id = name
    msg.vector.x, msg.vector.y, msg.vector.z = steer, DRIVE, math.nan
    return msg


def serve_answers(
    probe: Probe,
    answers: Callable[[int], list[tuple[int, float]]],
    done: threading.Event,
    qos: QoSProfile | int = 10,
) -> None:
    """A plain-rclpy controller on the tick topic: tick k answered with ``answers(k)``, each
    (tick, steer) one message (drive DRIVE, brake NaN), until ``done``. Driven by the ticks
    alone: a late answer is one sent on a later tick, never after a sleep."""
    pub = probe.node.create_publisher(Vector3Stamped, topics.CMD_SYNC, qos)
    name = probe.node.get_name()

    def on_tick(data: bytes) -> None:
        stamp = deserialize_message(data, Odometry).header.stamp
        k = round((stamp.sec * 1_000_000_000 + stamp.nanosec) / 1e6)
        for tick, steer in answers(k):
            pub.publish(answer_message(name, tick, steer))

    try:  # (a publisher the chassis cannot match never sees it: then only ``done`` ends this)
        probe.spin_until(lambda: done.is_set() or pub.get_subscription_count() > 0, 'the chassis')
        probe.node.create_subscription(Odometry, topics.CONTROL_TICK, on_tick, 10, raw=True)
        probe.spin_until(done.is_set, 'the end of the run', timeout_s=600.0)
    finally:
        probe.close()


def twice(k: int) -> list[tuple[int, float]]:
    return [(k, STEER), (k, SECOND)]  # the second right after the first


def twice_identical(k: int) -> list[tuple[int, float]]:
    return [(k, STEER), (k, STEER)]


def second_one_tick_late(k: int) -> list[tuple[int, float]]:
    """Tick 0's second answer goes out with tick 10's: after tick 0 was applied (at step 10,
    before the odometry of step 10 is out)."""
    return [(k, STEER)] + ([(0, SECOND)] if k == 10 else [])


def once(k: int) -> list[tuple[int, float]]:
    return [(k, STEER)]


def once_second(k: int) -> list[tuple[int, float]]:
    return [(k, SECOND)]


def run_with_answerers(
    scenario: Path,
    tmp: Path,
    domain: int,
    answerers: list[Callable[[int], list[Any]]],
    qos: QoSProfile | int = 10,
) -> str | TimeSeries:
    """One graph run with a controller NAME per answerer (its answer publisher's ``qos``); the
    series, or the chassis' error line if the run failed."""
    done = threading.Event()
    probes = [Probe(NAME, domain) for _ in answerers]
    threads = [
        threading.Thread(target=serve_answers, args=(probe, how, done, qos))
        for probe, how in zip(probes, answerers, strict=True)
    ]
    for thread in threads:
        thread.start()
    observer = Probe('observer', domain)
    try:
        # Every writer of the name discovered before the chassis starts.
        observer.spin_until(
            lambda: (
                len(observer.node.get_publishers_info_by_topic(topics.CMD_SYNC)) == len(answerers)
            ),
            'the answer publishers',
        )
        run_graph(str(scenario), bag=tmp / 'bag', sync=SyncControl((NAME,)))
        return bag_io.read_bag(tmp / 'bag')
    except LaunchError as err:
        # the chassis' own error line, which the launcher's one-line failure quotes
        head = "node 'chassis' exited with code 1: chassis: "
        lines = [f'error: chassis: {line[len(head) :]}' for line in str(err).splitlines()[:1]]
        assert lines[0] != 'error: chassis: ' and str(err).startswith(head), str(err)
        if f'so no bag is left at {tmp / "bag"}' in str(err):
            assert not (tmp / 'bag').exists()  # refused before its first step: nothing kept
        else:
            BagReader(tmp / 'bag').scan()  # finalized: readable without recovery
        return lines[0].strip()
    finally:
        observer.close()
        done.set()
        for thread in threads:
            thread.join()


TWICE = (
    f"error: chassis: controller '{NAME}' answered tick 0 (t = 0 s) on /vehicle/cmd/sync twice "
    f'with different values, ({STEER}, {DRIVE}, nan) then ({SECOND}, {DRIVE}, nan) '
    '(steering_angle, drive_torque, brake_torque): the first answer to a tick is the answer; '
    'a second one with other values is refused'
)
SAME_NAME = (
    f"error: chassis: controller '{NAME}': 2 publishers on /vehicle/cmd/sync answer as node "
    f"'{NAME}' (two processes of that name?): two live writers of one controller name are "
    'refused, their answers would mix by timing; one publisher per controller'
)


@pytest.mark.slow
@pytest.mark.graph
@pytest.mark.parametrize(
    ('answerers', 'expected'),
    [
        ([twice], TWICE),  # the second answer won, on 1991 of 2001 steps
        ([second_one_tick_late], TWICE),  # ignored, "warned once": or won, 12 ms late
        ([once, once_second], SAME_NAME),  # two processes of one name: a mix by timing
    ],
    ids=['twice', 'late', 'two_writers'],
)
def test_a_second_answer_or_writer_is_the_same_error_in_two_runs(
    scenario: Path,
    tmp_path: Path,
    domain: int,
    answerers: list[Callable[[int], list[Any]]],
    expected: str,
) -> None:
    if len(answerers) > 1:  # discovery of the second writer took up to 3 s here: a short run
        # ended before it (CI once saw one of two runs refused, the other exit 0)
        data = yaml.safe_load(scenario.read_text())
        scenario = tmp_path / 'short.yaml'
        scenario.write_text(yaml.safe_dump({**data, 'duration': 0.1}))
    runs = [run_with_answerers(scenario, tmp_path / f'run{i}', domain, answerers) for i in (0, 1)]
    print(f'\nerrors: {runs}')
    assert runs == [expected, expected]


@pytest.mark.slow
@pytest.mark.graph
def test_an_identical_second_answer_is_ignored_the_same_in_two_runs(
    scenario: Path, tmp_path: Path, domain: int
) -> None:
    runs = [
        run_with_answerers(scenario, tmp_path / f'run{i}', domain, [twice_identical])
        for i in (0, 1)
    ]
    first, again = runs
    assert isinstance(first, TimeSeries) and isinstance(again, TimeSeries), runs
    assert np.all(first['steering_angle'][10:] == STEER)  # the first answer (both the same)
    for name in COLUMNS:
        np.testing.assert_array_equal(again[name], first[name], err_msg=name)


@pytest.mark.graph
def test_a_best_effort_controller_is_refused_at_once_naming_node_topic_and_policy(
    scenario: Path, tmp_path: Path, domain: int
) -> None:
    """Its answers can never reach the chassis' reliable subscription: it was diagnosed, after
    the 60 s start-up timeout, as "hung, or died before DDS noticed"."""
    best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    error = run_with_answerers(scenario, tmp_path / 'run', domain, [once], best_effort)
    assert error == (
        f"error: chassis: controller '{NAME}' publishes on /vehicle/cmd/sync with incompatible "
        'QoS, policy reliability (Best effort publisher and reliable subscription): the '
        "chassis' subscription is reliable, volatile (rclpy's default), so none of its answers "
        'can arrive'
    )


# -- the chassis' bookkeeping, without a graph ---------------------------------------------------


class FakeInputs:
    """What SyncControllers uses of ChassisInputs: the answer subscription (answers queue until
    drained, as in a reader's history), waiting, a logger."""

    def __init__(self) -> None:
        self.handler: Callable[[bytes], None] | None = None
        self.queued: list[bytes] = []
        self.wakes = True
        self.warnings: list[str] = []
        self.inbox = self
        self.node = self
        self.publishers = ['steer', 'speed']  # node names of the answer topic's publishers
        self.polled: list[float] = []  # the waits [s] of poll_until
        self.discover: Callable[[], None] = lambda: None

    def subscribe(
        self, msg_type: type, topic: str, qos: object, handler: Any, *, wakes: bool = True
    ) -> FakeInputs:
        assert (msg_type, topic) == (Vector3Stamped, topics.CMD_SYNC)
        self.handler, self.wakes = handler, wakes
        return self

    def drain(self, sub: FakeInputs) -> int:
        assert sub is self and self.handler is not None
        queued, self.queued = self.queued, []
        for data in queued:
            self.handler(data)
        return len(queued)

    def wait(
        self,
        done: Callable[[], bool],
        what: str,
        topic: str,
        node: str,
        *,
        first: bool,
        quiet: bool = False,
    ) -> None:
        if quiet or self.wakes:
            self.drain(self)
        if not done():
            raise TimeoutError(f'no {what} from node {node!r} on {topic}')

    def poll_until(self, done: Callable[[], bool], timeout_s: float, *, quiet: bool) -> bool:
        self.polled.append(timeout_s)
        self.discover()  # what DDS discovers while the chassis waits
        return done()

    def get_logger(self) -> FakeInputs:
        return self

    def get_publisher_count(self) -> int:
        return len(self.publishers)

    def get_publishers_info_by_topic(self, topic: str) -> list[SimpleNamespace]:
        assert topic == topics.CMD_SYNC
        return [SimpleNamespace(node_name=name) for name in self.publishers]

    def warning(self, text: str) -> None:
        self.warnings.append(text)


def answer(inputs: FakeInputs, name: str, step: int, values: tuple[float, float, float]) -> None:
    msg = Vector3Stamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(step * 1_000_000, 1_000_000_000)
    msg.header.frame_id = name
    msg.vector.x, msg.vector.y, msg.vector.z = values
    inputs.queued.append(serialize_message(msg))


@pytest.fixture
def sync() -> tuple[SyncControllers, FakeInputs]:
    config = SimpleNamespace(
        sync_controllers=('steer', 'speed'), control_period=10, control_delay=5,
        dt_ns=1_000_000, limits=CommandLimits(0.6),
    )  # fmt: skip
    inputs = FakeInputs()
    return SyncControllers(inputs, config), inputs  # type: ignore[arg-type]


EVENTS = Commands(0.01, 100.0, 0.0)
NAN = math.nan


def test_answers_merge_in_listed_order_and_nan_keeps_the_events(
    sync: tuple[SyncControllers, FakeInputs],
) -> None:
    control, inputs = sync
    answer(inputs, 'speed', 0, (0.2, 500.0, NAN))
    answer(inputs, 'steer', 0, (0.1, 300.0, NAN))
    assert [control.commands(k, EVENTS) for k in range(5)] == [EVENTS] * 5
    assert control.commands(5, EVENTS) == Commands(0.2, 500.0, 0.0)  # 'speed' listed later
    assert control.commands(14, EVENTS) == Commands(0.2, 500.0, 0.0)
    with pytest.raises(TimeoutError, match="answer to tick 10 .* from node 'steer'"):
        control.commands(15, EVENTS)


def test_answers_wait_in_the_reader_until_a_step_needs_them(
    sync: tuple[SyncControllers, FakeInputs],
) -> None:
    """The answer subscription does not wake the chassis' waits for the tyres' forces."""
    control, inputs = sync
    assert inputs.wakes is False
    answer(inputs, 'steer', 0, (0.1, NAN, NAN))
    assert control.commands(4, EVENTS) == EVENTS and len(inputs.queued) == 1
    answer(inputs, 'speed', 0, (NAN, 1.0, NAN))
    assert control.commands(5, EVENTS) == Commands(0.1, 1.0, 0.0) and not inputs.queued


def test_unlisted_and_off_tick_answers_are_ignored_with_one_warning(
    sync: tuple[SyncControllers, FakeInputs],
) -> None:
    control, inputs = sync
    for name in ('steer', 'speed'):
        answer(inputs, name, 0, (NAN, NAN, 50.0))
    control.commands(5, EVENTS)
    for _ in range(2):
        answer(inputs, 'other', 10, (0.5, 0.0, 0.0))
        answer(inputs, 'steer', 3, (0.5, 0.0, 0.0))  # step 3 is no tick
    assert control.commands(6, EVENTS) == Commands(0.01, 100.0, 50.0)
    for name in ('steer', 'speed'):
        answer(inputs, name, 10, (NAN, NAN, 60.0))
    # Read when step 15 needs tick 10's answers: the others are ignored then.
    assert control.commands(15, EVENTS) == Commands(0.01, 100.0, 60.0)
    assert len(inputs.warnings) == 2
    assert "from 'other', not in sync_controllers" in inputs.warnings[0]
    assert "from 'steer' for step 3 (not a tick)" in inputs.warnings[1]


# A controller answering a tick twice: when the second answer comes (the same drain as the
# first, or once the tick was applied) decided which won; now the first is the answer, and a
# different second one an error naming the controller, whenever it comes. Each case runs twice
# (a fresh chassis bookkeeping each time): the same commands, or the same error.
DIFFERENT = (
    "controller 'steer' answered tick 10 (t = 0.01 s) on /vehicle/cmd/sync twice with "
    'different values, (0.1, nan, nan) then (0.3, nan, nan) (steering_angle, drive_torque, '
    'brake_torque): the first answer to a tick is the answer; a second one with other values '
    'is refused'
)
TWO_WRITERS = (
    "controller 'steer': 2 publishers on /vehicle/cmd/sync answer as node 'steer' (two "
    'processes of that name?): two live writers of one controller name are refused, their '
    'answers would mix by timing; one publisher per controller'
)


def replay(script: list[tuple[str, int, float] | int], publishers: list[str]) -> list[Any]:
    """Run a script through a fresh SyncControllers: ``(name, tick, steer)`` queues an answer
    (speed answers NaN steer alongside 'steer'), an int k takes step k's commands. Returns the
    steer of each step taken, ending with the error's text if one stopped it."""
    config = SimpleNamespace(
        sync_controllers=('steer', 'speed'), control_period=10, control_delay=5,
        dt_ns=1_000_000, limits=CommandLimits(0.6),
    )  # fmt: skip
    inputs = FakeInputs()
    inputs.publishers = publishers
    control = SyncControllers(inputs, config)  # type: ignore[arg-type]
    seen: list[Any] = []
    try:
        for entry in script:
            if isinstance(entry, int):
                seen.append(control.commands(entry, EVENTS).steering_angle)
            else:
                name, tick, steer = entry
                answer(inputs, name, tick, (steer, NAN, NAN))
        control.finish()
    except ControllerError as err:
        seen.append(str(err))
    return seen


BOTH_0 = [('steer', 0, 0.1), ('speed', 0, NAN)]
BOTH_10 = [('steer', 10, 0.1), ('speed', 10, NAN)]


@pytest.mark.parametrize(
    ('script', 'expected'),
    [
        # the second answer in the same drain as the first: it won (steer 0.3 from step 15)
        ([*BOTH_0, 5, *BOTH_10, ('steer', 10, 0.3), 15], [0.1, DIFFERENT]),
        # the second answer after the tick was applied: it was ignored (warned once)
        ([*BOTH_0, 5, *BOTH_10, 15, ('steer', 10, 0.3), 16, 25], [0.1, 0.1, 0.1, DIFFERENT]),
        # ... after the last step: still refused, by finish()
        ([*BOTH_0, 5, *BOTH_10, 15, ('steer', 10, 0.3)], [0.1, 0.1, DIFFERENT]),
        # an identical repeat, before or after the tick was applied: ignored
        ([*BOTH_0, ('steer', 0, 0.1), 5, ('steer', 0, 0.1), *BOTH_10, 15], [0.1, 0.1]),
    ],
)
def test_the_first_answer_to_a_tick_is_the_answer_and_a_different_second_one_an_error(
    script: list[tuple[str, int, float] | int], expected: list[Any]
) -> None:
    runs = [replay(script, ['steer', 'speed']) for _ in range(2)]
    assert runs == [expected, expected]


def test_a_second_answer_older_than_the_kept_ticks_is_an_error() -> None:
    script: list[tuple[str, int, float] | int] = []
    for tick in range(0, 10_020, 10):
        script += [('steer', tick, 0.1), ('speed', tick, NAN), tick + 5]
    script += [('steer', 0, 0.1), 10_025]
    (error,) = replay(script, ['steer', 'speed'])[-1:]
    assert error == (
        "controller 'steer' answered tick 0 (t = 0 s) on /vehicle/cmd/sync again, 1001 ticks "
        'after it was applied (the answers of the last 1000 ticks are kept to compare): the '
        'first answer to a tick is the answer; a second one with other values is refused'
    )


@pytest.mark.parametrize(
    'publishers',
    [
        ['steer', 'speed', 'steer'],
        ['steer', 'speed', '_NODE_NAME_UNKNOWN_', 'steer'],
    ],
)
def test_two_writers_of_one_controller_name_are_refused(publishers: list[str]) -> None:
    """Two processes named 'steer', answering different values: their answers mixed by
    arrival; now refused at the first step that applies answers, in both runs."""
    script: list[tuple[str, int, float] | int] = [*BOTH_0, ('steer', 0, 0.2), 5]
    runs = [replay(script, publishers) for _ in range(2)]
    assert runs == [[TWO_WRITERS], [TWO_WRITERS]]


def test_a_second_writer_is_refused_once_the_graph_names_it(
    sync: tuple[SyncControllers, FakeInputs],
) -> None:
    control, inputs = sync
    control.check_writers()  # (the chassis' start)
    for tick in (0, 10):
        for name in ('steer', 'speed'):
            answer(inputs, name, tick, (NAN, NAN, 1.0))
    control.commands(5, EVENTS)
    inputs.publishers = ['steer', 'speed', '_NODE_NAME_UNKNOWN_']  # matched, not yet named
    control.commands(6, EVENTS)
    control.commands(15, EVENTS)
    inputs.publishers = ['steer', 'speed', 'steer']
    with pytest.raises(ControllerError, match=r"^controller 'steer': 2 publishers"):
        control.commands(25, EVENTS)


def test_a_second_answer_from_a_writer_not_yet_named_waits_for_its_name(
    sync: tuple[SyncControllers, FakeInputs], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A second writer's different answer can come before DDS names its node (CI: one of two
    runs said 'twice with different values', the other 'two publishers'): the refusal waits
    for the name, so both runs give the two-writers error."""
    control, inputs = sync
    control.check_writers()  # (the chassis' start)
    for name in ('steer', 'speed'):
        answer(inputs, name, 0, (0.1, NAN, NAN))
    control.commands(5, EVENTS)
    inputs.publishers = ['steer', 'speed', '_NODE_NAME_UNKNOWN_']  # matched, not yet named
    queries = [0]
    listed = inputs.get_publishers_info_by_topic

    def graph(topic: str) -> list[SimpleNamespace]:
        queries[0] += 1
        if queries[0] > 2:  # DDS names it after two looks at the graph
            inputs.publishers = ['steer', 'speed', 'steer']
        return listed(topic)

    monkeypatch.setattr(inputs, 'get_publishers_info_by_topic', graph)
    for name, steer in (('steer', 0.1), ('speed', NAN), ('steer', 0.3)):
        answer(inputs, name, 10, (steer, NAN, NAN))
    with pytest.raises(ControllerError) as refused:
        control.commands(15, EVENTS)
    assert str(refused.value) == TWO_WRITERS


def test_step_0_waits_until_the_writers_there_at_the_start_are_discovered(
    sync: tuple[SyncControllers, FakeInputs],
) -> None:
    """Discovery of a second writer of one name took up to 3 s here: a 0.5 s run could end
    before it, applying the answers of whichever writer matched first (one of two CI runs was
    refused, the other not). The chassis' start now waits for discovery to settle."""
    control, inputs = sync

    def second_writer() -> None:
        inputs.publishers = ['steer', 'speed', 'steer']

    inputs.discover = second_writer
    with pytest.raises(ControllerError) as refused:
        control.settle(wait=True)
    assert str(refused.value) == TWO_WRITERS
    (waited,) = inputs.polled
    assert DISCOVERY_SETTLE_S - 1.0 < waited <= DISCOVERY_SETTLE_S  # from its creation


def test_step_0_does_not_wait_again_once_discovery_has_settled(
    sync: tuple[SyncControllers, FakeInputs],
) -> None:
    control, inputs = sync
    control.created -= DISCOVERY_SETTLE_S  # the chassis has existed that long
    control.settle(wait=True)
    assert inputs.polled == []
    assert control.writers == 2  # (looked at the graph)


def test_step_0_does_not_wait_when_the_chassis_hosts_every_controller(
    sync: tuple[SyncControllers, FakeInputs],
) -> None:
    control, inputs = sync
    control.settle(wait=False)
    assert inputs.polled == []


def test_an_answer_out_of_range_is_refused_when_due(
    sync: tuple[SyncControllers, FakeInputs],
) -> None:
    control, inputs = sync
    answer(inputs, 'steer', 10, (0.7, NAN, NAN))
    with pytest.raises(ControllerError, match=r"'steer' answered tick 10 \(t = 0.01 s\)"):
        control.commands(5, EVENTS)


def test_the_guide_states_the_settle_time_the_chassis_waits() -> None:
    guide = Path(__file__).parents[2] / 'docs' / 'guide' / 'controllers.md'
    text = ' '.join(guide.read_text().split())
    assert f'no sooner than {DISCOVERY_SETTLE_S:g} s (`DISCOVERY_SETTLE_S`)' in text
