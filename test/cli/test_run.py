"""``vehicle-sim run``: a scenario through the node graph, its summary line and its errors."""

from __future__ import annotations

import contextlib
import io
import os
import re
import signal
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from nodes.graph_helpers import (
    Probe,
    children_of,
    differences_to_runner,
    fresh_domain_id,
    ros_env,
)
from replay.conftest import record
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock

from vehicle_sim import run_info
from vehicle_sim.analysis import bag_io
from vehicle_sim.analysis.timeseries import COLUMNS
from vehicle_sim.bag.reader import BagReader
from vehicle_sim.cli import live as cli_live
from vehicle_sim.cli import run as cli_run
from vehicle_sim.cli.main import build_parser, main
from vehicle_sim.cli.run import graph_options, recording
from vehicle_sim.graph import messages, topics
from vehicle_sim.launcher import Graph, graph_nodes, sessions, write_params_file
from vehicle_sim.launcher.run import SyncControl
from vehicle_sim.params import load_vehicle, param_specs
from vehicle_sim.runner import simulate

from .conftest import WHEELBASE_M, RecordedRun


@dataclass(frozen=True)
class Run:
    code: int
    out: str
    err: str
    bag: Path
    domain: str


def _private_dds(mp: pytest.MonkeyPatch) -> None:
    """Loopback discovery and a domain id of this test's own for the graph."""
    mp.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    mp.setenv('ROS_DOMAIN_ID', str(fresh_domain_id()))


@pytest.fixture(scope='module')
def first_run(tmp_path_factory: pytest.TempPathFactory) -> Run:
    """One graph run of ex4_step_steer_small into a fresh bag directory."""
    bag = tmp_path_factory.mktemp('run') / 'b'
    # capsys is function-scoped: capture the module-scoped run by hand
    out, err = io.StringIO(), io.StringIO()
    with pytest.MonkeyPatch.context() as mp:
        _private_dds(mp)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(['run', 'ex4_step_steer_small', '--bag', str(bag), '--quiet'])
        domain = os.environ['ROS_DOMAIN_ID']
    return Run(code, out.getvalue(), err.getvalue(), bag, domain)


@pytest.mark.slow
@pytest.mark.graph
def test_run_succeeds_with_a_one_line_summary(first_run: Run) -> None:
    assert first_run.code == 0, first_run.err
    lines = first_run.out.strip().splitlines()
    assert len(lines) == 1, first_run.out
    match = re.fullmatch(
        r'ex4_step_steer_small: (?P<sim>[\d.]+) s sim in (?P<wall>[\d.]+) s wall '
        r'\((?P<loop>[\d.]+) s stepping\), real-time factor (?P<rtf>[\d.]+), bag (?P<bag>.+)',
        lines[0],
    )
    assert match, lines[0]
    assert float(match['sim']) == 10.0
    wall, rtf = float(match['wall']), float(match['rtf'])
    assert wall > 0.0 and rtf == pytest.approx(10.0 / wall, rel=0.01, abs=0.01)
    assert 0.0 < float(match['loop']) <= wall
    assert Path(match['bag']) == first_run.bag
    assert (first_run.bag / 'metadata.yaml').is_file()
    assert list(first_run.bag.glob('*.mcap'))


@pytest.mark.slow
@pytest.mark.graph
def test_run_prints_its_domain_as_live_does(first_run: Run) -> None:
    """So that another shell can join it (``ros2 topic echo``): before, only ``live`` and the
    launch file said it."""
    assert first_run.err.splitlines()[0] == (
        f'run: ROS_DOMAIN_ID={first_run.domain} ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST '
        f'(pid {os.getpid()}); Ctrl-C to stop'
    )


def test_run_and_live_name_the_domain_alike() -> None:
    env = {'ROS_DOMAIN_ID': '42', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    args = build_parser().parse_args(['live'])
    assert cli_live.start_lines('live', args, env)[0] == cli_run.start_line('live', env)
    assert cli_run.start_line('run', env) == (
        f'run: ROS_DOMAIN_ID=42 ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (pid {os.getpid()}); '
        'Ctrl-C to stop'
    )


@pytest.mark.parametrize('value', ['234', 'abc', '-1'])
@pytest.mark.parametrize('command', ['run', 'live', 'replay'])
def test_an_invalid_domain_is_refused_before_anything_starts(
    command: str,
    value: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Unmarked: a node started here would fail the test (test/tiers.py). Before, Fast DDS
    refused the domain in a tyre, which said so on its stdout, and the run said only
    ``rear_tyre exited with code 1 (no stderr output)``."""
    monkeypatch.setenv('ROS_DOMAIN_ID', value)
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'ros'))
    bag = tmp_path / 'out' / 'bag'
    argv = {
        'run': ['run', 'ex4_braking', '--bag', str(bag), '--quiet'],
        'live': ['live', '--duration', '1', '--bag', str(bag)],
        'replay': [
            'replay', str(record(tmp_path / 'recorded').bag), '--engine', 'graph',
            '--bag', str(bag),
        ],
    }[command]  # fmt: skip
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == ''
    assert err.splitlines() == [
        f'error: ROS_DOMAIN_ID = {value!r}: must be an integer 0..232 in decimal, or unset '
        '(Fast DDS gives domain d the UDP ports 7400 + 250 d + 0..11, at most 65535)'
    ]
    assert not (tmp_path / 'out').exists() and not (tmp_path / 'ros').exists()


@pytest.mark.slow
@pytest.mark.graph
def test_run_into_an_existing_bag_fails(
    first_run: Run, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    _private_dds(monkeypatch)
    before = sorted((p.name, p.stat().st_mtime_ns) for p in first_run.bag.iterdir())
    code = main(['run', 'ex4_step_steer_small', '--bag', str(first_run.bag), '--quiet'])
    out, err = capsys.readouterr()
    assert code == 2
    assert re.search(r'^error: .*bag directory exists.*--overwrite', err, re.M), err
    assert out == ''
    assert sorted((p.name, p.stat().st_mtime_ns) for p in first_run.bag.iterdir()) == before


def test_unknown_scenario_fails(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    _private_dds(monkeypatch)
    code = main(['run', 'no_such_scenario', '--bag', str(tmp_path / 'b'), '--quiet'])
    out, err = capsys.readouterr()
    assert code == 2
    assert re.search(r"^error: scenario 'no_such_scenario' not found", err, re.M), err
    assert out == '' and not (tmp_path / 'b').exists()


@pytest.mark.slow
@pytest.mark.graph
def test_a_scenario_with_controllers_runs_them_as_nodes_bit_for_bit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The README's command: the graph starts the scenario's controllers, and the closed loop
    equals `simulate`'s exactly, every column (yaw through the odometry quaternion)."""
    _private_dds(monkeypatch)
    bag = tmp_path / 'b'
    code = main(['run', 'iso3888_double_lane_change', '--bag', str(bag), '--quiet'])
    out, err = capsys.readouterr()
    assert code == 0, err
    in_process = simulate('iso3888_double_lane_change')
    assert out.startswith(
        f'iso3888_double_lane_change: {in_process.scenario.duration:g} s sim in '
    ), out
    diffs = differences_to_runner(bag, in_process)
    assert diffs == dict.fromkeys(diffs, 0.0)
    assert len(diffs) == len(COLUMNS)
    assert np.max(np.abs(bag_io.read_bag(bag)['y'])) > 3.0  # it did change lanes


def test_a_control_period_contradicting_the_scenario_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    _private_dds(monkeypatch)
    bag = tmp_path / 'b'
    argv = ['run', 'iso3888_double_lane_change', '--control-period', '5', '--bag', str(bag)]
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2
    assert re.search(
        r'^error: .*iso3888_double_lane_change.yaml: control_period = 10 \(the scenario starts '
        r'controllers\), but the run asks for a control period of 5 steps; leave '
        r'--control-period out$',
        err,
        re.M,
    ), err
    assert out == '' and not bag.exists()


@pytest.mark.graph
def test_the_bag_records_scenario_and_vehicle(handling_v2_run: RecordedRun) -> None:
    """In metadata.yaml's custom_data (as rosbags reads it) and in the MCAP metadata record of
    its file (as the mcap library reads it): the scenario file and every vehicle parameter."""
    assert handling_v2_run.code == 0, handling_v2_run.err
    vehicle = {s.name: s.default for s in param_specs(load_vehicle('handling_vehicle2'))}
    expected = {
        run_info.SCENARIO_KEY: 'v2_step',
        run_info.SCENARIO_FILE_KEY: handling_v2_run.scenario.read_text(),
    }
    with Reader(handling_v2_run.bag) as reader:
        custom = reader.storage.metadata.custom  # what rosbags parsed from metadata.yaml
    (mcap_file,) = handling_v2_run.bag.glob('*.mcap')
    with mcap_file.open('rb') as stream:
        records = {m.name: m.metadata for m in make_reader(stream).iter_metadata()}
    for stored in (custom, records[run_info.RECORD]):
        assert {k: stored[k] for k in expected} == expected
        assert yaml.safe_load(stored[run_info.VEHICLE_KEY]) == vehicle
    assert vehicle['chassis.a'] + vehicle['chassis.b'] == pytest.approx(WHEELBASE_M)


@pytest.mark.parametrize(
    ('argv', 'sync'),
    [
        ([], SyncControl((), None, None)),
        (['--sync-controller', 'a', '--sync-controller', 'b', '--control-period', '5',
          '--control-delay', '1'], SyncControl(('a', 'b'), 5, 1)),
    ],
)  # fmt: skip
def test_sync_controller_options(argv: list[str], sync: SyncControl) -> None:
    args = build_parser().parse_args(['run', 'ex4_braking', *argv])
    assert graph_options(args).sync == sync
    chassis = sync.parameters()
    assert chassis == ({} if not sync.names else {
        'sync_controllers': ['a', 'b'], 'control_period': 5, 'control_delay': 1,
    })  # fmt: skip


@pytest.mark.parametrize(
    ('argv', 'place'),
    [([], 'piped'), (['--recorder', 'hosted'], 'hosted'), (['--recorder', 'process'], 'process')],
)
def test_the_recorder_is_piped_unless_asked_for_another_place(argv: list[str], place: str) -> None:
    args = build_parser().parse_args(['run', 'ex4_braking', *argv])
    assert recording(args).place == place


def test_an_unknown_recorder_place_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main(['run', 'ex4_braking', '--recorder', 'remote'])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert (
        "--recorder: invalid choice: 'remote' (choose from 'hosted', 'piped', 'process')" in err
    ), err
    assert 'Traceback' not in err


@pytest.mark.parametrize(('argv', 'processes'), [([], False), (['--controller-processes'], True)])
def test_the_scenario_s_controllers_are_hosted_unless_asked_for_processes(
    argv: list[str], processes: bool
) -> None:
    args = build_parser().parse_args(['run', 'iso3888_double_lane_change', *argv])
    assert graph_options(args).controller_processes is processes


@pytest.mark.slow
@pytest.mark.graph
def test_a_run_refused_by_another_graph_in_its_domain_leaves_no_bag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A live graph runs in the domain; `run` there is refused by its chassis (exit 1) and its
    recorder, which saw only the other graph's messages, leaves no bag: the same --bag can be
    used again, and the refused run's logs are named."""
    domain = fresh_domain_id()
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'ros'))
    params = write_params_file(load_vehicle('ex4_car'), tmp_path / 'vehicle.yaml')
    chassis = {'duration': 0.0, 'rate': 1.0, 'use_player': False, 'initial_u': 20.0}
    (tmp_path / 'first').mkdir()
    first = Graph(
        graph_nodes(params, chassis, None, run_id='first'), ros_env(domain), tmp_path / 'first'
    )
    probe = Probe('test_run_probe', domain)
    clock = probe.subscribe(Clock, topics.CLOCK, messages.clock_codec())
    bag = tmp_path / 'bag'
    try:
        with first:
            first.start()
            probe.spin_until(lambda: bool(clock), 'the first graph stepping', alive=first.procs)
            code = main(['run', 'ex4_braking', '--bag', str(bag), '--quiet'])
            assert all(p.poll() is None for p in first.procs.values()), first.procs
    finally:
        probe.close()
    err = capsys.readouterr().err
    assert code == 1, err
    assert f'ROS_DOMAIN_ID={domain} already holds a running graph' in err, err
    # Found before its first step: nothing of this run was recorded; found only when the other
    # graph's tyres answered after some steps (slow discovery, about 1 run in 26 here): the bag
    # held the other graph's messages too. Removed either way.
    said = (
        f'nothing of this run was recorded, so no bag is left at {bag}; the logs are in ',
        f"its bag held the other graph's messages too, so it was removed at {bag}; the logs "
        'are in ',
    )
    assert any(text in err for text in said), err
    assert not bag.exists(), err
    logs = Path(err.rpartition('the logs are in ')[2].split(')')[0])
    assert (logs / 'chassis.stderr').exists(), err
    assert logs.parent.parent == tmp_path / 'ros'


@pytest.mark.parametrize('command', [['run', 'ex4_braking'], ['live']])
@pytest.mark.parametrize(
    'filters',
    [
        ['--topic-regex', '^nothing$'],
        ['--exclude-regex', '.'],
        ['--topic-regex', 'x', '--exclude-regex', 'x'],
    ],
)
def test_topic_filters_that_select_nothing_are_refused_before_anything_starts(
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    command: list[str],
    filters: list[str],
) -> None:
    """The recorder refused them once the graph was up: exit 1 and a chassis traceback."""

    def started(*_args: object, **_kwargs: object) -> None:
        pytest.fail('the graph started')

    monkeypatch.setattr(sessions, 'run_scenario', started)  # what run and live call
    monkeypatch.setattr(sessions, 'run_live', started)
    bag = tmp_path / 'bag'
    assert main([*command, '--bag', str(bag), *filters]) == 2
    err = capsys.readouterr().err
    assert err.startswith(
        f'error: --topic-regex {filters[1] if filters[0] == "--topic-regex" else ""!r}'
    )
    assert 'select no topic to record' in err, err
    assert not bag.exists()


def test_topic_filters_that_select_a_topic_pass() -> None:
    args = build_parser().parse_args(['run', 'ex4_braking', '--topic-regex', 'odometry$'])
    assert recording(args).topic_regex == 'odometry$'


def _child_running(node: str) -> int | None:
    """The pid of this process' child that runs node ``node`` (None: none yet)."""
    for pid in children_of(os.getpid()):
        try:
            argv = Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')
        except OSError:
            continue
        if f'__node:={node}'.encode() in argv:
            return pid
    return None


@pytest.mark.slow
@pytest.mark.graph
def test_a_controller_killed_mid_run_fails_it_in_one_line_and_keeps_the_bag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """``kill PID`` of a controller process once the run steps: the chassis' error once (it
    was four times: logged and printed, echoed, then both again in the failure's stderr tail)
    and, as after an interrupt, the bag it kept."""
    domain = fresh_domain_id()
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    probe = Probe('test_kill_probe', domain)
    clock = probe.subscribe(Clock, topics.CLOCK, messages.clock_codec())
    killed: list[int] = []

    def kill_when_stepping() -> None:
        """SIGTERM the path follower once /clock passed 0.1 s (the run needs the main thread)."""
        try:
            probe.spin_until(lambda: bool(clock) and clock[-1] >= (0, 100_000_000), '/clock 0.1 s')
            pid = _child_running('path_follower')
            assert pid is not None, 'no path_follower process'
            os.kill(pid, signal.SIGTERM)
            killed.append(pid)
        finally:
            probe.close()

    killer = threading.Thread(target=kill_when_stepping)
    killer.start()
    bag = tmp_path / 'bag'
    try:
        code = main([
            'run', 'iso3888_double_lane_change', '--controller-processes', '--rate', '1',
            '--timeout', '2', '--bag', str(bag), '--quiet',
        ])  # fmt: skip
    finally:
        killer.join()
    out, err = capsys.readouterr()
    assert killed, 'killed before the run was under way'
    assert (code, out) == (1, ''), err
    lines = err.splitlines()
    assert lines[0].startswith(f'run: ROS_DOMAIN_ID={domain} '), err
    assert len(lines) == 3, err
    assert re.fullmatch(
        r"error: node 'chassis' exited with code 1: chassis: no answer to tick \d+ "
        rf"\(t = [\d.]+ s\) from node 'path_follower' on {topics.CMD_SYNC} within 2 s.*",
        lines[1],
    ), err
    assert lines[2] == f'iso3888_double_lane_change: bag {bag} kept'
    BagReader(bag).scan()  # finalized: readable without recovery
