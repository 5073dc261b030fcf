"""Graph.stop's escalation and the teardown report of a finished run."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest

from vehicle_sim.cli.run import teardown_problems
from vehicle_sim.errors import VehicleSimError
from vehicle_sim.launcher import Graph

# A node stuck somewhere that swallows SIGINT and SIGTERM, with the nodes' SIGUSR1 stack dump.
STUCK = """
import faulthandler, signal, time
faulthandler.register(signal.SIGUSR1, all_threads=True)
signal.signal(signal.SIGINT, signal.SIG_IGN)
signal.signal(signal.SIGTERM, signal.SIG_IGN)

def stuck_in_teardown():
    print('ready', flush=True)
    time.sleep(120)

stuck_in_teardown()
"""


def test_stop_dumps_the_stacks_of_a_node_that_ignores_sigint_then_kills_it(
    tmp_path: Path,
) -> None:
    graph = Graph([], {}, tmp_path)
    with (tmp_path / 'stuck.stderr').open('wb') as err:
        proc = subprocess.Popen(
            [sys.executable, '-c', STUCK], stdout=subprocess.PIPE, stderr=err,
            start_new_session=True,
        )  # fmt: skip
    graph.procs['stuck'] = proc
    try:
        assert proc.stdout is not None and proc.stdout.readline() == b'ready\n'
        codes = graph.stop(grace_s=0.5)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        proc.stdout.close()
    assert codes == {'stuck': -signal.SIGKILL}
    assert graph.escalated == {'stuck'}
    message = str(graph.failure('stuck', codes['stuck']))
    assert "node 'stuck' exited with code -9 after ignoring SIGINT" in message
    assert 'most recent call first' in message and 'stuck_in_teardown' in message


def test_stop_leaves_a_node_that_exits_on_sigint_unescalated(tmp_path: Path) -> None:
    graph = Graph([], {}, tmp_path)
    proc = subprocess.Popen(
        [sys.executable, '-c', "print('ready', flush=True); input()"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, start_new_session=True,
    )  # fmt: skip
    graph.procs['quick'] = proc
    try:
        assert proc.stdout is not None and proc.stdout.readline() == b'ready\n'
        codes = graph.stop()
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        proc.stdout.close()
        proc.stdin.close()
    assert codes == {'quick': -signal.SIGINT}  # Python re-raises an unhandled SIGINT
    assert graph.escalated == set()


def test_a_tyre_failing_after_the_run_is_reported_not_raised(tmp_path: Path) -> None:
    (tmp_path / 'player.stderr').write_text('Traceback: something at exit\n')
    problems = teardown_problems(
        Graph([], {}, tmp_path), {'chassis': 0, 'front_tyre': 0, 'player': 1}
    )
    assert len(problems) == 1
    assert "node 'player' exited with code 1" in problems[0]
    assert 'something at exit' in problems[0] and 'after the run was complete' in problems[0]


def test_the_recorder_failing_after_the_run_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(VehicleSimError, match="node 'recorder' exited with code 1"):
        teardown_problems(Graph([], {}, tmp_path), {'chassis': 0, 'recorder': 1})


def test_clean_exits_report_nothing(tmp_path: Path) -> None:
    codes = {'chassis': 0, 'front_tyre': 0, 'rear_tyre': 0, 'player': 0, 'recorder': 0}
    assert teardown_problems(Graph([], {}, tmp_path), codes) == ()
