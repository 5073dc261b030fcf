"""``vehicle-sim drive``: refused without a terminal; in a terminal (tmux), keys in and the
screen read back: a left-steer key shows as a positive steer in the bag's
``/vehicle/cmd_applied``, the panel shows the graph's values, and quitting leaves a finalized bag
and no process behind.

Every process that touches DDS runs on loopback with a domain id of its own test; tmux runs on
a server socket of this test's own.
"""

from __future__ import annotations

import contextlib
import os
import re
import select
import shlex
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from geometry_msgs.msg import Vector3Stamped
from nodes.graph_helpers import (
    Probe,
    children_of,
    fresh_domain_id,
    kill_leftovers,
    ros_env,
    still_running,
)
from rclpy.serialization import deserialize_message

from vehicle_sim.analysis.bag_io import read_bag
from vehicle_sim.bag.reader import read_messages
from vehicle_sim.cli.main import main
from vehicle_sim.graph import messages, topics

TMUX = shutil.which('tmux')


def test_drive_needs_a_terminal(capsys: pytest.CaptureFixture[str]) -> None:
    """Under pytest stdin is no tty: refused before anything starts, exit 2."""
    assert main(['drive']) == 2
    assert capsys.readouterr().err == (
        'error: drive needs a terminal: stdin and stdout must be a tty\n'
    )


LIVE_NODES = 'chassis, front_tyre, rear_tyre, recorder'  # what live's --nodes may name


@pytest.mark.parametrize(
    ('value', 'told'),
    [
        ('chassis,player', f"'player' is no node of the graph; its nodes: {LIVE_NODES}"),
        ('chassis,,rear_tyre', 'a comma-separated list of node names, none empty'),
        ('front_tyre,front_tyre', "'front_tyre' is named twice"),
    ],
)
def test_drive_refuses_a_bad_node_list_as_live_does(
    capsys: pytest.CaptureFixture[str], value: str, told: str
) -> None:
    """Refused by the parser, before the terminal is looked at: exit 2, one line."""
    with pytest.raises(SystemExit) as stop:
        main(['drive', '--nodes', value])
    assert stop.value.code == 2
    (line,) = [line for line in capsys.readouterr().err.splitlines() if 'error: ' in line]
    assert 'argument --nodes' in line and told in line


class Terminal:
    """A pseudo-terminal (drive runs only in one): :meth:`attach` puts this process's stdin
    and stdout on it (in the test's body: pytest's capture sets them at the call's start),
    :meth:`printed` reads what came out."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.monkeypatch = monkeypatch
        self.master, slave = os.openpty()
        self.stdin = os.fdopen(slave, 'r')
        self.stdout = os.fdopen(os.dup(slave), 'w')

    def attach(self) -> None:
        self.monkeypatch.setattr(sys, 'stdin', self.stdin)
        self.monkeypatch.setattr(sys, 'stdout', self.stdout)

    def printed(self) -> str:
        """What is waiting on the master end (without the terminal's carriage returns)."""
        text = b''
        while select.select([self.master], [], [], 0)[0]:
            text += os.read(self.master, 65536)
        return text.decode().replace('\r', '')

    def close(self) -> None:
        for end in (self.stdin, self.stdout):
            end.close()
        os.close(self.master)


@pytest.fixture
def terminal(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> Iterator[Terminal]:
    """A :class:`Terminal`, closed after; the run's logs in ``tmp_path``."""
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'log'))
    term = Terminal(monkeypatch)
    try:
        yield term
    finally:
        monkeypatch.undo()  # stdin and stdout back before their files close
        term.close()


@pytest.fixture
def started(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """What drive would start, recorded instead: the teleop's environment, the nodes the
    launcher runs, the chassis' side a side without it would wait for."""
    from vehicle_sim.launcher import drive, hosts, sessions

    seen: dict[str, Any] = {}
    monkeypatch.setattr(drive.TeleopProcess, 'start', lambda _, env: seen.update(teleop=env))

    def until_stopped(nodes: list[Any], env: Any, *args: Any, **kwargs: Any) -> None:
        seen['nodes'] = [n.name for n in nodes]

    monkeypatch.setattr(sessions, '_run_until_stopped', until_stopped)
    monkeypatch.setattr(hosts, 'check_against_chassis', lambda env, here: seen.update(here=here))
    return seen


def test_drive_on_a_split_graph_needs_a_domain(
    terminal: Terminal, started: dict[str, Any], capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:  # fmt: skip
    monkeypatch.delenv('ROS_DOMAIN_ID', raising=False)
    terminal.attach()
    assert main(['drive', '--nodes', 'chassis']) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [err[0]] and err[0].startswith('error: --nodes: ROS_DOMAIN_ID is not set')
    assert started == {}  # neither the teleop nor a node


@pytest.mark.parametrize(
    ('nodes', 'runs', 'stopped'),
    [
        ('chassis,front_tyre', ['chassis', 'front_tyre', 'run_description'], 'before step 0'),
        ('rear_tyre', ['rear_tyre'], '(the chassis on the other side)'),
    ],
)
def test_drive_starts_only_the_listed_nodes_and_names_the_run(
    terminal: Terminal, started: dict[str, Any], capsys: pytest.CaptureFixture[str],
    nodes: str, runs: list[str], stopped: str,
) -> None:  # fmt: skip
    """This side's nodes (the chassis' side also announces the run), the teleop in the same
    domain, the run id told at the start, and the sim time only where the chassis runs."""
    domain = os.environ['ROS_DOMAIN_ID']
    terminal.attach()
    assert main(['drive', '--nodes', nodes, '--run-id', 'try-1']) == 0
    assert sorted(started['nodes']) == runs
    assert started['teleop']['ROS_DOMAIN_ID'] == domain
    assert ('here' in started) == ('chassis' not in nodes)  # the other side's run compared
    err = capsys.readouterr().err
    assert f'drive: nodes here: {nodes.replace(",", ", ")}; run_id try-1 (the other side' in err
    # the greeting names the command run (it said live: before)
    assert f'drive: ROS_DOMAIN_ID={domain} ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST' in err
    assert 'live:' not in err
    (last,) = [line for line in terminal.printed().splitlines() if line.strip()]
    assert last.startswith('drive: stopped after ') and stopped in last


class Tmux:
    """A tmux server of this test's own (``-L``), one session of ``width`` x ``height``."""

    def __init__(self, name: str) -> None:
        self.base = [str(TMUX), '-L', name]

    def __call__(self, *args: str, env: dict[str, str] | None = None) -> str:
        done = subprocess.run(
            [*self.base, *args], env=env, capture_output=True, text=True, check=True
        )
        return done.stdout

    def screen(self) -> str:
        return self('capture-pane', '-p', '-S', '-', '-t', 'drive')

    def pane(self, what: str) -> str:
        return self('display-message', '-p', '-t', 'drive', f'#{{{what}}}').strip()


def descendants(pid: int) -> dict[int, int]:
    """pid -> start time of every live descendant of ``pid``."""
    found: dict[int, int] = {}
    todo = [pid]
    while todo:
        children = children_of(todo.pop())
        found.update(children)
        todo.extend(children)
    return found


@pytest.fixture
def tmux() -> Iterator[Tmux]:
    # Not a skip: a test not run is no coverage (`./vsim test` installs tmux as root).
    assert TMUX is not None, 'tmux is not installed: `apt-get install tmux`'
    server = Tmux(f'vsim-drive-test-{os.getpid()}')
    try:
        yield server
    finally:
        with contextlib.suppress(subprocess.CalledProcessError):
            server('kill-server')


@pytest.mark.graph
@pytest.mark.slow
@pytest.mark.parametrize('quit_key', ['q', 'C-c'])
def test_drive_in_a_terminal(tmp_path: Path, tmux: Tmux, quit_key: str) -> None:
    domain = fresh_domain_id()
    env = {**ros_env(domain), 'ROS_LOG_DIR': str(tmp_path / 'ros_log')}
    bag = tmp_path / 'bag'
    drive = [sys.executable, '-m', 'vehicle_sim.cli.main', 'drive', '--bag', str(bag)]
    command = f'{shlex.join(drive)}; echo "drive exit code $?"'
    tmux('new-session', '-d', '-s', 'drive', '-x', '250', '-y', '34', command,
         ';', 'set-option', '-t', 'drive', 'remain-on-exit', 'on', env=env)  # fmt: skip
    probe = Probe('test_drive_probe', domain)
    applied = probe.subscribe(
        Vector3Stamped, topics.CMD_APPLIED, messages.vector3_codec('base_link')
    )
    processes: dict[int, int] = {}
    try:
        # the panel shows the graph: its sim time, and the start speed of 20 m/s
        probe.spin_until(
            lambda: (
                re.search(r'sim time +\d+\.\d{3} s', tmux.screen()) is not None
                and '72.0 km/h' in tmux.screen()
            ),
            'the panel showing the running graph',
        )
        processes = descendants(int(tmux.pane('pane_pid')))
        assert len(processes) >= 5  # drive, the teleop, chassis, two tyres, recorder
        # the probe's reader matched first: a steer published before it would be lost to it
        # (CI once saw no positive steer in 60 s, the panel showing the run going on)
        probe.spin_until(lambda: bool(applied), 'the applied commands reaching the probe')
        tmux('send-keys', '-t', 'drive', 'Left')
        probe.spin_until(lambda: any(a[2] > 0.0 for a in applied), 'a positive steer applied')
        probe.spin_until(
            lambda: (
                re.search(r'teleop +steer +\+\d\.\d\d deg', tmux.screen()) is not None
                or re.search(r'applied +steer +\+[1-9]', tmux.screen()) is not None
            ),
            'the steer on the panel',
        )
        tmux('send-keys', '-t', 'drive', quit_key)
        probe.spin_until(lambda: tmux.pane('pane_dead') == '1', 'drive exiting')
        screen = tmux.screen()
    finally:
        probe.close()
        print(f'\nthe screen:\n{tmux.screen()}')
        kill_leftovers(still_running(processes))
    assert 'drive exit code 0' in screen, screen
    assert re.search(
        rf'drive: stopped after [\d.]+ s wall at sim time [\d.]+ s, bag {bag}', screen
    )
    assert still_running(processes) == []
    assert (bag / 'metadata.yaml').is_file()  # finalized
    steers = [
        deserialize_message(data, Vector3Stamped).vector.x
        for _, _, _, data in read_messages(bag, {topics.CMD_APPLIED})
    ]
    assert max(steers) > 0.0
    assert (bag / 'log' / 'teleop.log').is_file()
    # the drive replays bit for bit (issue 19: a drive session, as a live run steered by topics)
    replay = tmp_path / 'replay'
    assert main(['replay', str(bag), '--bag', str(replay)]) == 0
    driven, replayed = read_bag(bag), read_bag(replay)
    assert (driven.n_samples, list(driven)) == (replayed.n_samples, list(replayed))
    assert [c for c in driven if not np.array_equal(driven[c], replayed[c])] == []
