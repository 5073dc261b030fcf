"""The graph runs of the CLI (vehicle_sim/sessions.py) without starting a graph: the
recorder parameters, the bag chosen, and an interrupted run's message. Graph runs themselves:
test/cli/test_run.py, test/cli/test_live.py."""

from __future__ import annotations

import signal
from pathlib import Path
from typing import Any

import pytest

from vehicle_sim.errors import BagError, LaunchError
from vehicle_sim.launcher import Interrupted, environment, sessions
from vehicle_sim.launcher.run import GraphRun


def test_recording_parameters(tmp_path: Path) -> None:
    rec = sessions.Recording(
        overwrite=True,
        compression='lz4',
        topic_regex='odom',
        exclude_regex='cmd',
        max_bag_size=2**20,
        max_bag_duration=1.5,
    )
    assert rec.parameters(tmp_path / 'b') == {
        'output': str((tmp_path / 'b').resolve()), 'overwrite': True, 'compression': 'lz4',
        'topic_regex': 'odom', 'exclude_regex': 'cmd', 'max_bag_size': 2**20,
        'max_bag_duration': 1.5,
    }  # fmt: skip


@pytest.fixture
def graph_calls(monkeypatch: pytest.MonkeyPatch) -> list[dict[str, Any]]:
    """run_graph replaced: records its arguments, returns at once."""
    calls: list[dict[str, Any]] = []

    def fake(*args: Any, **kwargs: Any) -> GraphRun:
        calls.append({'args': args, **kwargs})
        return GraphRun(1.0, 2.0, 1.5, 1000)

    monkeypatch.setattr(sessions, 'run_graph', fake)
    return calls


def test_run_records_into_bags_by_default(graph_calls: list[dict[str, Any]]) -> None:
    done = sessions.run_scenario('ex4_braking')
    assert done.name == 'ex4_braking'
    assert done.bag is not None and done.bag.parent == Path('bags')
    assert done.bag.name.startswith('ex4_braking-')
    assert graph_calls[0]['bag'] == done.bag
    assert graph_calls[0]['recording']['output'] == str(done.bag.resolve())


@pytest.mark.parametrize('place', ['piped', 'hosted', 'process'])
def test_run_records_where_asked(graph_calls: list[dict[str, Any]], place: str) -> None:
    sessions.run_scenario('ex4_braking', recording=sessions.Recording(place=place))
    assert graph_calls[0]['recorder'] == place


def test_run_pipes_to_its_recorder_by_default(graph_calls: list[dict[str, Any]]) -> None:
    sessions.run_scenario('ex4_braking')
    assert graph_calls[0]['recorder'] == 'piped'


def test_run_without_recording(graph_calls: list[dict[str, Any]], tmp_path: Path) -> None:
    done = sessions.run_scenario('ex4_braking', bag=tmp_path / 'b', record=False)
    assert done.bag is None
    assert graph_calls[0]['bag'] is None and graph_calls[0]['recording'] is None


def test_an_interrupted_run_names_scenario_and_bag(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    def stopped(*args: Any, **kwargs: Any) -> GraphRun:
        raise Interrupted(signal.SIGTERM, tmp_path / 'logs')

    monkeypatch.setattr(sessions, 'run_graph', stopped)
    with pytest.raises(sessions.RunInterrupted) as info:
        sessions.run_scenario('ex4_braking', bag=tmp_path / 'b')
    assert str(info.value) == f'ex4_braking: interrupted by SIGTERM; bag {tmp_path / "b"} kept'
    assert info.value.exit_code == 128 + signal.SIGTERM
    with pytest.raises(sessions.RunInterrupted) as info:
        sessions.run_scenario('ex4_braking', record=False)
    assert str(info.value).endswith(f'; logs {tmp_path / "logs"} kept')


def test_live_refuses_an_existing_bag(tmp_path: Path) -> None:
    with pytest.raises(BagError, match='bag directory exists; choose another --bag'):
        sessions.run_live(bag=tmp_path)


@pytest.mark.usefixtures('picks_domain')
@pytest.mark.parametrize('fails', [False, True])
def test_live_gives_back_the_domain_it_reserved(
    monkeypatch: pytest.MonkeyPatch, fails: bool
) -> None:
    before, during = dict(environment._held), []

    def until_stopped(nodes: Any, env: dict[str, str], *args: Any, **kwargs: Any) -> None:
        during.append(int(env['ROS_DOMAIN_ID']) in environment._held)
        if fails:
            raise LaunchError("node 'chassis' exited with code 1")

    monkeypatch.setattr(sessions, '_run_until_stopped', until_stopped)
    if fails:
        with pytest.raises(LaunchError):
            sessions.run_live()
    else:
        assert sessions.run_live().bag is None
    assert during == [True] and environment._held == before
