"""The recorder hosted in the chassis' process.

Unit tier: its thread (stopped twice, closes the bag on stop, a write failure said once as
the text of an ``error:`` line) and the publishers that hand on what they publish. Graph
tier: one short scenario run through the graph once per place of the recorder (hosted, piped:
the chassis' own recorder process fed through a pipe, process); the hosted and the piped bag
must each hold the topics of the process's (types, QoS, type hashes) and, per topic, its
messages (log time and CDR bytes) in its order, every per-step topic one message per step
from step 0.
"""

from __future__ import annotations

import itertools
import threading
from collections.abc import Callable
from pathlib import Path

import pytest
from nodes.graph_helpers import fresh_domain_id

from vehicle_sim.bag.reader import BagReader
from vehicle_sim.errors import BagError
from vehicle_sim.graph import topics
from vehicle_sim.launcher import nodes
from vehicle_sim.launcher.defaults import RECORDERS
from vehicle_sim.launcher.run import run_graph
from vehicle_sim.recorder.hosted import HostedRecorder, tee

# -- the thread ---------------------------------------------------------------------------------


class Context:
    def ok(self) -> bool:
        return True


class FakeRecorder:
    """Records until told to stop (or fails with ``fail``); counts closes and destroys."""

    def __init__(self, *, fail: Exception | None = None, end: bool = False) -> None:
        self.fail, self.ended = fail, end
        self.context = Context()
        self.running = threading.Event()
        self.closed = self.destroyed = 0
        self.main_thread: bool | None = None

    def run(self, should_stop: Callable[[], bool], *, main_thread: bool) -> None:
        self.main_thread = main_thread
        self.running.set()
        if self.fail is not None:
            raise self.fail
        while not self.ended and not should_stop():
            threading.Event().wait(0.001)  # a recorder's wait on its WaitSet

    def close(self) -> None:
        self.closed += 1

    def destroy_node(self) -> None:
        self.destroyed += 1


def test_stop_closes_the_bag_once_and_is_safe_twice() -> None:
    node = FakeRecorder()
    hosted = HostedRecorder(node)
    assert node.running.wait(10.0)
    assert hosted.stop() == ''
    assert hosted.stop() == ''
    assert (node.closed, node.main_thread) == (1, False)
    hosted.destroy()
    hosted.destroy()
    assert node.destroyed == 1


def test_a_recorder_whose_run_ended_is_destroyed_by_its_thread() -> None:
    node = FakeRecorder(end=True)
    hosted = HostedRecorder(node)
    assert hosted.stop() == ''
    assert (node.closed, node.destroyed) == (1, 1)
    hosted.destroy()
    assert node.destroyed == 1


def test_a_write_failure_is_said_once_and_the_bag_still_closed() -> None:
    node = FakeRecorder(fail=BagError('bags/x/x_0.mcap: cannot write: No space left on device'))
    hosted = HostedRecorder(node)
    assert hosted.stop() == 'recorder: bags/x/x_0.mcap: cannot write: No space left on device'
    assert hosted.stop() == ''
    assert (node.closed, node.destroyed) == (1, 0)


class Publisher:
    def __init__(self, topic: str) -> None:
        self.topic_name = topic
        self.sent: list[bytes] = []

    def publish(self, data: bytes) -> None:
        self.sent.append(data)

    def wait_for_all_acked(self) -> bool:
        return True


class Outputs:
    def __init__(self) -> None:
        self.pub_odom = Publisher(topics.ODOMETRY)
        self.pub_end = Publisher(topics.RUN_END)


class Feed:
    topics = frozenset({topics.ODOMETRY})

    def __init__(self) -> None:
        self.put_: list[tuple[str, bytes]] = []

    def put(self, topic: str, data: bytes) -> None:
        self.put_.append((topic, data))


def test_a_teed_publisher_publishes_and_hands_on_what_it_publishes() -> None:
    outputs, feed = Outputs(), Feed()
    odom, end = outputs.pub_odom, outputs.pub_end
    assert tee([outputs], feed) == [topics.ODOMETRY]  # type: ignore[arg-type]
    outputs.pub_odom.publish(b'o')
    outputs.pub_end.publish(b'e')
    assert (odom.sent, end.sent, feed.put_) == ([b'o'], [b'e'], [(topics.ODOMETRY, b'o')])
    assert outputs.pub_odom.wait_for_all_acked() is True  # the rest is the publisher's
    assert outputs.pub_end is end


# -- the bags, through the graph ----------------------------------------------------------------

DT_NS = 1_000_000
DURATION_S = 1.5
SCENARIO = f"""\
name: hosted_check
duration: {DURATION_S}
dt: 0.001
vehicle: ex4_car
initial: {{u: 20.0, v: 0.0, r: 0.0}}
events:
  - {{channel: steering_angle, type: step, time: 0.2, value: 0.02}}
  - {{channel: drive_torque, type: ramp, start: 0.5, end: 1.0, value: 300.0}}
"""


def messages_by_topic(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    found: dict[str, list[tuple[int, bytes]]] = {}
    for topic, _, log_ns, data in BagReader(bag).messages():
        found.setdefault(topic, []).append((log_ns, bytes(data)))
    return found


@pytest.fixture(scope='module')
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A bag of the scenario per place of the recorder."""
    root = tmp_path_factory.mktemp('hosted')
    scenario = root / 'hosted_check.yaml'
    scenario.write_text(SCENARIO)
    made = {}
    for mode in RECORDERS:
        with pytest.MonkeyPatch.context() as mp:
            mp.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
            mp.setenv('ROS_DOMAIN_ID', str(fresh_domain_id()))
            mp.setattr(nodes, '_RUNS', itertools.count())  # one run id: it is in messages
            run = run_graph(str(scenario), bag=root / mode, recorder=mode)
        assert run.teardown == ()
        made[mode] = root / mode
    return made


IN_THE_CHASSIS = [m for m in RECORDERS if m != 'process']  # hosted, piped


@pytest.mark.graph
@pytest.mark.slow
@pytest.mark.parametrize('mode', IN_THE_CHASSIS)
def test_every_place_records_the_topics_of_a_recorder_process(
    bags: dict[str, Path], mode: str
) -> None:
    assert BagReader(bags[mode]).scan() == BagReader(bags['process']).scan()


@pytest.mark.graph
@pytest.mark.slow
@pytest.mark.parametrize('mode', IN_THE_CHASSIS)
def test_every_place_records_the_messages_of_a_recorder_process_in_its_order(
    bags: dict[str, Path], mode: str
) -> None:
    recorded = messages_by_topic(bags[mode])
    process = messages_by_topic(bags['process'])
    assert sorted(recorded) == sorted(process)
    for topic, written in process.items():
        assert recorded[topic] == written, topic


@pytest.mark.graph
@pytest.mark.slow
@pytest.mark.parametrize('mode', RECORDERS)
def test_every_per_step_topic_has_every_step(bags: dict[str, Path], mode: str) -> None:
    recorded = messages_by_topic(bags[mode])
    steps = round(DURATION_S * 1e9 / DT_NS) + 1
    for topic in topics.PER_STEP_TOPICS:
        assert [t for t, _ in recorded[topic]] == [k * DT_NS for k in range(steps)], topic
