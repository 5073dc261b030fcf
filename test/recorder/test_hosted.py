"""The recorder hosted in the chassis' process against the recorder process: the same bag.

One short scenario is run through the graph twice, once per place of the recorder; the two bags
must hold the same topics (types, QoS, type hashes) and, per topic, the same messages (log
time and CDR bytes) in the same order, every per-step topic one message per step from step 0.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from vehicle_sim.bag.reader import BagReader
from vehicle_sim.graph import topics
from vehicle_sim.launcher.run import RECORDERS, run_graph

from ..nodes.graph_helpers import fresh_domain_id

pytestmark = [pytest.mark.graph, pytest.mark.slow]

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
  - {{channel: drive_torque, type: ramp, time: 0.5, duration: 0.5, value: 300.0}}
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
            run = run_graph(str(scenario), bag=root / mode, recorder=mode)
        assert run.teardown == ()
        made[mode] = root / mode
    return made


def test_both_places_record_the_same_topics(bags: dict[str, Path]) -> None:
    hosted, process = (BagReader(bags[m]).scan() for m in ('hosted', 'process'))
    assert hosted == process


def test_both_places_record_the_same_messages_in_the_same_order(bags: dict[str, Path]) -> None:
    hosted = messages_by_topic(bags['hosted'])
    process = messages_by_topic(bags['process'])
    assert sorted(hosted) == sorted(process)
    for topic, written in process.items():
        assert hosted[topic] == written, topic


@pytest.mark.parametrize('mode', RECORDERS)
def test_every_per_step_topic_has_every_step(bags: dict[str, Path], mode: str) -> None:
    recorded = messages_by_topic(bags[mode])
    steps = round(DURATION_S * 1e9 / DT_NS) + 1
    for topic in topics.PER_STEP_TOPICS:
        assert [t for t, _ in recorded[topic]] == [k * DT_NS for k in range(steps)], topic
