"""Graph.stop's escalation, the teardown report of a finished run, stop signals, node logs."""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from vehicle_sim.bag import NODE_LOG_DIR
from vehicle_sim.bag.writer import BagWriter
from vehicle_sim.errors import VehicleSimError
from vehicle_sim.graph_run import teardown_problems
from vehicle_sim.launcher import Graph, Interrupted, StopSignals, log_dir_for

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
# A node that stops on SIGINT (Python's default KeyboardInterrupt).
QUICK = "import time; print('ready', flush=True); time.sleep(120)"


@pytest.fixture
def graph(tmp_path: Path) -> Iterator[Graph]:
    """A Graph without nodes; ``start_child(graph, name, code)`` adds Python processes."""
    g = Graph([], {}, tmp_path)
    yield g
    for proc in g.procs.values():
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        proc.stdout.close()


def start_child(graph: Graph, name: str, code: str) -> None:
    """Start ``code`` in its own session, stderr in ``name``'s log; return once it is ready."""
    with (graph.log_dir / f'{name}.stderr').open('wb') as err:
        proc = subprocess.Popen(
            [sys.executable, '-c', code], stdout=subprocess.PIPE, stderr=err,
            start_new_session=True,
        )  # fmt: skip
    graph.procs[name] = proc
    assert proc.stdout.readline() == b'ready\n'


def test_stop_dumps_the_stacks_of_a_node_that_ignores_sigint_then_kills_it(graph: Graph) -> None:
    start_child(graph, 'stuck', STUCK)
    codes = graph.stop(grace_s=0.5)
    assert codes == {'stuck': -signal.SIGKILL}
    assert graph.escalated == {'stuck'}
    message = str(graph.failure('stuck', codes['stuck']))
    assert "node 'stuck' exited with code -9 after ignoring SIGINT" in message
    assert 'most recent call first' in message and 'stuck_in_teardown' in message


def test_stop_leaves_a_node_that_exits_on_sigint_unescalated(graph: Graph) -> None:
    start_child(graph, 'quick', QUICK)
    codes = graph.stop()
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


def test_stop_signals_note_the_first_of_any_number(tmp_path: Path) -> None:
    before = signal.getsignal(signal.SIGINT)
    with StopSignals() as signals:
        assert not signals()
        for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP, signal.SIGINT):
            os.kill(os.getpid(), sig)  # handled before kill returns (main thread)
        assert signals() and signals.signum == signal.SIGTERM
    assert signal.getsignal(signal.SIGINT) is before
    error = Interrupted(signal.SIGHUP, tmp_path)
    assert (str(error), error.exit_code, error.log_dir) == ('interrupted by SIGHUP', 129, tmp_path)


def test_echo_logs_prefixes_warnings_errors_and_tracebacks_with_the_node(tmp_path: Path) -> None:
    echo = io.StringIO()
    graph = Graph([], {}, tmp_path, echo=echo)
    graph.procs['chassis'] = None  # type: ignore[assignment]  # only its name is used here
    log = tmp_path / 'chassis.stderr'
    log.write_text(
        '[INFO] [1.0] [chassis]: quiet\n'
        '[WARN] [2.0] [chassis]: /vehicle/cmd/steering_angle: rejected nan\n'
        'Traceback (most recent call last):\n  File "x.py", line 1, in <module>\n'
        'RuntimeError: boom\nafter the traceback\nerror: chassis: half a li'
    )
    graph.echo_logs()
    assert echo.getvalue().splitlines() == [
        'chassis: [WARN] [2.0] [chassis]: /vehicle/cmd/steering_angle: rejected nan',
        'chassis: Traceback (most recent call last):',
        'chassis:   File "x.py", line 1, in <module>',
        'chassis: RuntimeError: boom',
    ]
    with log.open('a') as fh:
        fh.write('ne\n')
    graph.echo_logs()
    assert echo.getvalue().splitlines()[-1] == 'chassis: error: chassis: half a line'


def test_log_dir_is_in_the_bag_or_under_ros_log_dir(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'ros'))
    first, second = log_dir_for('ex4_braking', None), log_dir_for('ex4_braking', None)
    assert first != second and first.parent == second.parent == tmp_path / 'ros' / 'vehicle_sim'
    assert first.name.startswith('ex4_braking-')
    bag = tmp_path / 'bag'
    assert log_dir_for('x', bag) == bag / NODE_LOG_DIR
    (bag / NODE_LOG_DIR / 'chassis.stderr').write_text('old run')
    assert list(log_dir_for('x', bag).iterdir()) == []  # --overwrite: the old logs go
    BagWriter(bag).close()  # the recorder takes a bag directory holding only the logs
