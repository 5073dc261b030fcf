"""``run --nodes LIST`` and ``live --nodes LIST`` (``vehicle_sim/cli/run.py``): the list's
checks, exit 2 with one error line naming the name and the allowed ones, and what a refused
split leaves (nothing); no DDS is started here."""

from __future__ import annotations

from pathlib import Path

import pytest

from vehicle_sim.cli.live import stopped_line
from vehicle_sim.cli.main import build_parser, main
from vehicle_sim.launcher.sessions import LiveRun
from vehicle_sim.ros_names import GRAPH_NODE_NAMES

STEP = 'ex4_step_steer_small'
LIVE_NODES = 'chassis, front_tyre, rear_tyre, recorder'


def _refused(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    """The error line of ``argv``, which must exit 2 (argparse's or the CLI's own)."""
    try:
        code = main(argv)
    except SystemExit as stop:
        code = stop.code
    assert code == 2
    err = capsys.readouterr().err
    assert 'Traceback' not in err
    (line,) = [line for line in err.splitlines() if 'error: ' in line]
    return line


@pytest.mark.parametrize(
    ('value', 'told'),
    [
        ('', "'': a comma-separated list of node names, none empty"),
        ('chassis,,player', 'none empty'),
        ('chassis, player,chassis', "'chassis' is named twice"),
        ('chassis,front-tyre', "'front-tyre' is no node of the graph; its nodes: "),
    ],
)
def test_a_bad_list_is_refused_naming_what_is_wrong(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, value: str, told: str
) -> None:
    line = _refused(capsys, ['run', STEP, '--bag', str(tmp_path / 'bag'), '--nodes', value])
    assert 'argument --nodes' in line and told in line
    assert ', '.join(GRAPH_NODE_NAMES) in line
    assert list(tmp_path.iterdir()) == []


def test_live_has_no_player_to_split(capsys: pytest.CaptureFixture[str]) -> None:
    line = _refused(capsys, ['live', '--nodes', 'chassis,player'])
    assert f"'player' is no node of the graph; its nodes: {LIVE_NODES}" in line
    assert 'controllers' not in line


def test_a_list_is_parsed_in_its_order_without_blanks() -> None:
    args = build_parser().parse_args(['run', STEP, '--nodes', ' rear_tyre , chassis,my_ctrl'])
    assert args.nodes == ('rear_tyre', 'chassis', 'my_ctrl')
    assert build_parser().parse_args(['run', STEP]).nodes is None


def test_a_run_id_without_nodes_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    assert '--run-id: only with --nodes' in _refused(capsys, ['run', STEP, '--run-id', 'r1'])


def test_a_bad_run_id_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    line = _refused(capsys, ['run', STEP, '--nodes', 'chassis', '--run-id', 'a b'])
    assert "error: --run-id 'a b': must be at most 64 letters" in line


def test_a_split_without_a_domain_is_refused(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv('ROS_DOMAIN_ID', raising=False)
    bag = tmp_path / 'bag'
    line = _refused(capsys, ['run', STEP, '--nodes', 'chassis', '--bag', str(bag)])
    assert 'error: --nodes: ROS_DOMAIN_ID is not set' in line
    assert not bag.exists()


def test_a_name_no_node_of_the_scenario_has_is_refused_leaving_no_bag(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A ROS node name passes the parser (it could be a controller); the scenario has none of
    that name, so the run refuses it before any node starts, and removes the bag it made."""
    monkeypatch.setenv('ROS_DOMAIN_ID', '190')
    bag = tmp_path / 'bag'
    line = _refused(capsys, ['run', STEP, '--nodes', 'chassis,lateral', '--bag', str(bag)])
    assert "error: --nodes: 'lateral' is not a node of this run's graph; its nodes: " in line
    assert not bag.exists()


def test_a_live_side_without_the_chassis_names_no_sim_time(tmp_path: Path) -> None:
    done = LiveRun(12.5, None, tmp_path)
    assert (
        stopped_line('live', done)
        == f'live: stopped after 12.5 s wall before step 0, logs {tmp_path}'
    )
    assert stopped_line('live', done, chassis_here=False) == (
        f'live: stopped after 12.5 s wall (the chassis on the other side), logs {tmp_path}'
    )
