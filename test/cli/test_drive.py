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
import shlex
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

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
