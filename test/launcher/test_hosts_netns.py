"""The graph across hosts (``run --nodes``, ``vehicle_sim/launcher/hosts.py``): two network
namespaces made here (test/netns.py: a veth pair, 192.0.2.0/24, nothing else routed, Fast DDS
on UDPv4 only) with the tyres in one and the chassis, player and recorder in the other: the bag
equals the in-process run bit for bit, with multicast discovery (``--network``) and with
``ROS_STATIC_PEERS``. Where namespaces cannot be made (not root) those tests are skipped with
the reason. The refusals of a side whose run differs from the chassis' run on loopback."""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import yaml
from netns import Pair, Unavailable, namespace_pair, stop_session
from nodes.graph_helpers import differences_to_runner, fresh_domain_id, ros_env

from vehicle_sim.analysis import bag_io
from vehicle_sim.analysis.timeseries import COLUMNS
from vehicle_sim.errors import LaunchError
from vehicle_sim.launcher.hosts import fetch_description
from vehicle_sim.runner import simulate
from vehicle_sim.scenario import resolve_scenario

pytestmark = pytest.mark.graph

STEP = 'ex4_step_steer_small'
TYRES, REST = 'front_tyre,rear_tyre', 'chassis,player,recorder'
WAIT_S = 400.0  # a 10 s run took 77 s wall on this 2-core machine at load 14


@pytest.fixture
def pair() -> Iterator[Pair]:
    """Two namespaces joined by a veth pair, deleted afterwards (skipped where they can't be
    made: the reason is the skip's)."""
    stack = contextlib.ExitStack()
    try:
        made = stack.enter_context(namespace_pair())
    except Unavailable as err:
        pytest.skip(f'network namespaces cannot be made here: {err}')
    with stack:
        yield made


def _run(
    argv: list[str], env: dict[str, str], log: Path, inside: list[str] | None = None
) -> subprocess.Popen[bytes]:
    """``vehicle-sim ARGV`` (after ``inside``: a namespace's ``ip netns exec``) in a session of
    its own, its output into ``log``.out and .err."""
    return subprocess.Popen(
        [*(inside or []), sys.executable, '-m', 'vehicle_sim.cli.main', *argv], env=env,
        stdout=log.with_suffix('.out').open('wb'), stderr=log.with_suffix('.err').open('wb'),
        start_new_session=True,
    )  # fmt: skip


def _finish(procs: list[subprocess.Popen[bytes]]) -> list[int]:
    """The exit codes of ``procs``; any still running after WAIT_S is stopped, so that
    nothing outlives the test."""
    try:
        return [proc.wait(timeout=WAIT_S) for proc in procs]
    finally:
        for proc in procs:
            stop_session(proc)


def _text(log: Path, suffix: str) -> str:
    return log.with_suffix(suffix).read_text(errors='replace')


@pytest.mark.slow
@pytest.mark.timeout(2 * WAIT_S)
@pytest.mark.parametrize('discovery', ['network', 'static_peers'])
def test_the_graph_across_two_namespaces_equals_the_in_process_run(
    pair: Pair, tmp_path: Path, discovery: str
) -> None:
    domain = fresh_domain_id()
    bag = tmp_path / 'bag'
    run = ['run', STEP, '--quiet', '--run-id', f'netns-{discovery}']
    procs = []
    for side, nodes in enumerate((TYRES, REST)):
        env = pair.env(os.environ, domain)
        flags = ['--network']
        if discovery == 'static_peers':  # no multicast: the other namespace's address
            env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
            env['ROS_STATIC_PEERS'] = pair.addresses[1 - side]
            flags = []
        where = ['--bag', str(bag)] if 'recorder' in nodes else []
        argv = [*run, '--nodes', nodes, *flags, *where]
        procs.append(_run(argv, env, tmp_path / f'side{side}', pair.inside(side, [])))
    codes = _finish(procs)
    logs = {side: _text(tmp_path / f'side{side}', '.err') for side in (0, 1)}
    assert codes == [0, 0], logs
    assert f'nodes here: front_tyre, rear_tyre; run_id netns-{discovery}' in logs[0]
    summary = _text(tmp_path / 'side1', '.out')
    assert f'{STEP}: 10 s sim in ' in summary and f'bag {bag}' in summary
    assert ', logs ' in _text(tmp_path / 'side0', '.out')  # no bag on the tyres' side
    diffs = differences_to_runner(bag, simulate(STEP))
    assert diffs == dict.fromkeys(diffs, 0.0)


@pytest.fixture
def chassis_side(tmp_path: Path) -> Iterator[dict[str, str]]:
    """The chassis' side of run ``refusal`` on loopback, waiting for its tyres (stopped after
    the test); yields the environment the other side must use."""
    env = ros_env(fresh_domain_id())
    proc = _run(['run', STEP, '--quiet', '--nodes', REST, '--run-id', 'refusal', '--bag',
                 str(tmp_path / 'bag')], env, tmp_path / 'chassis')  # fmt: skip
    try:
        yield env
    finally:
        stop_session(proc)


def _other_side(env: dict[str, str], tmp_path: Path, *extra: str) -> tuple[int, str]:
    done = subprocess.run(
        [sys.executable, '-m', 'vehicle_sim.cli.main', 'run', *extra, '--nodes', TYRES,
         '--run-id', 'refusal', '--quiet'],
        env=env, capture_output=True, text=True, timeout=WAIT_S, cwd=tmp_path, check=False,
    )  # fmt: skip
    return done.returncode, done.stderr


def test_a_side_with_another_vehicle_is_refused_naming_the_difference(
    chassis_side: dict[str, str], tmp_path: Path
) -> None:
    code, err = _other_side(chassis_side, tmp_path, STEP, '--vehicle', 'drag_race_car')
    assert code == 2, err
    (line,) = [line for line in err.splitlines() if line.startswith('error: ')]
    assert line.startswith('error: --nodes: vehicle ') and "on the chassis' side" in line
    assert 'Traceback' not in err


def test_a_side_with_another_scenario_is_refused_naming_both(
    chassis_side: dict[str, str], tmp_path: Path
) -> None:
    code, err = _other_side(chassis_side, tmp_path, 'ex4_braking')
    assert code == 2, err
    assert (
        "error: --nodes: this side runs scenario 'ex4_braking', the chassis' side "
        "'ex4_step_steer_small' (run 'refusal'"
    ) in err


def test_no_chassis_of_the_run_is_a_launch_error_naming_it(tmp_path: Path) -> None:
    env = ros_env(fresh_domain_id())
    with pytest.raises(LaunchError, match="no chassis of run 'nobody' announced itself"):
        fetch_description(env, 'nobody', wait_s=2.0)


EXAMPLE = Path(__file__).resolve().parents[2] / 'examples' / 'minimal_controller.py'


def _sync_scenario(tmp_path: Path) -> Path:
    """0.5 s of the step steer from 0.2 s, starting with a yaw rate (the controller steers
    back to y = 0): 50 control ticks at the default period."""
    data = yaml.safe_load(resolve_scenario(STEP).read_text())
    data['events'][0]['time'] = 0.2
    data.update(name='sync_hosts', duration=0.5, initial={'u': 20.0, 'v': 0.0, 'r': 0.2})
    path = tmp_path / 'sync_hosts.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def _controller(env: dict[str, str], log: Path, inside: list[str]) -> subprocess.Popen[bytes]:
    argv = [*inside, sys.executable, str(EXAMPLE), '--ros-args', '-r', '__node:=lateral']
    return subprocess.Popen(argv, env=env, stdout=log.open('wb'), stderr=subprocess.STDOUT,
                            start_new_session=True)  # fmt: skip


@pytest.mark.slow
@pytest.mark.timeout(2 * WAIT_S)
def test_a_sync_controller_on_the_tyres_host_keeps_the_loop_exact(
    pair: Pair, tmp_path: Path
) -> None:
    """The example controller and the tyres in one namespace, the rest in the other: the same
    bag, every series, as the whole closed loop on loopback."""
    scenario = str(_sync_scenario(tmp_path))
    run = ['run', scenario, '--quiet', '--sync-controller', 'lateral']
    env = ros_env(fresh_domain_id())
    local = [_controller(env, tmp_path / 'local-ctrl.log', []),
             _run([*run, '--bag', str(tmp_path / 'local')], env, tmp_path / 'local')]  # fmt: skip
    assert _finish(local) == [0, 0], _text(tmp_path / 'local', '.err')
    env_ns = pair.env(os.environ, fresh_domain_id())
    split = [*run, '--network', '--run-id', 'sync-hosts', '--nodes']
    procs = [
        _controller(env_ns, tmp_path / 'ns-ctrl.log', pair.inside(0, [])),
        _run([*split, TYRES], env_ns, tmp_path / 'side0', pair.inside(0, [])),
        _run([*split, REST, '--bag', str(tmp_path / 'split')], env_ns, tmp_path / 'side1',
             pair.inside(1, [])),
    ]  # fmt: skip
    assert _finish(procs) == [0, 0, 0], _text(tmp_path / 'side1', '.err')
    here, there = bag_io.read_bag(tmp_path / 'local'), bag_io.read_bag(tmp_path / 'split')
    for column in COLUMNS:
        np.testing.assert_array_equal(there[column], here[column], err_msg=column)
    assert there['steering_angle'][300] != 0.02  # the controller won over the step steer
