"""The tier check (test/tiers.py) and the time limit: a mis-tiered or hung test fails by name."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
import tiers

pytest_plugins = ('pytester',)

TEST_DIR = Path(__file__).resolve().parent

INNER_CONFTEST = """
import tiers

def pytest_configure(config):
    tiers.register(config)
"""

INNER_INI = """
[pytest]
markers =
    graph: starts DDS or node processes
"""

# A node command line that starts no node: `true` ignores its arguments.
FAKE_NODE = "['true', '-m', 'vehicle_sim.nodes.chassis']"

INNER_TESTS = f"""
import subprocess

import pytest
import rclpy


def test_unmarked_rclpy_init():
    rclpy.init()


def test_unmarked_node_process():
    subprocess.Popen({FAKE_NODE}).wait()


def test_unmarked_caught():
    try:
        subprocess.run({FAKE_NODE})
    except Exception:
        pass


@pytest.mark.graph
def test_marked_node_process():
    assert subprocess.Popen({FAKE_NODE}).wait() == 0


def test_unmarked_plain_process():
    assert subprocess.run(['true']).returncode == 0
"""


@pytest.fixture
def inner(pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch) -> pytest.Pytester:
    """A pytest project in a temporary folder with the tier check installed."""
    monkeypatch.setenv('PYTHONPATH', os.pathsep.join([str(TEST_DIR), *sys.path]))
    pytester.makeconftest(INNER_CONFTEST)
    pytester.makeini(INNER_INI)
    return pytester


@pytest.mark.parametrize(
    'argv',
    [
        [sys.executable, '-m', 'vehicle_sim.nodes.chassis', '--ros-args'],
        [sys.executable, '-m', 'scenario_player.player_node'],
        [sys.executable, '-m', 'vehicle_sim.recorder.node'],
        ['/ws/install/vehicle_sim/lib/vehicle_sim/chassis', '--ros-args'],
        ['ros2', 'run', 'vehicle_sim', 'tyre'],
        [sys.executable, '-c', 'import rclpy; rclpy.init()'],
        [sys.executable, '-m', 'vehicle_sim.cli.main', 'live'],
        ['vehicle-sim', 'run', 'ex4_braking', '--bag', 'b'],
        ['/venv/bin/vehicle-sim', '--verbose', 'report'],
        ['vehicle-sim', 'report', '--engine', 'graph'],
        'vehicle-sim run ex4_braking',
    ],
)
def test_node_commands_are_recognised(argv: list[str] | str) -> None:
    assert tiers.node_command(argv) is not None


@pytest.mark.parametrize(
    'argv',
    [
        ['ruff', 'check', '.'],
        [sys.executable, '-m', 'mypy'],
        [sys.executable, '-c', 'while True: pass'],
        [sys.executable, '-m', 'vehicle_sim.cli.main', 'simulate', 'ex4_braking'],
        ['vehicle-sim', 'run', '--help'],
        ['vehicle-sim', 'analyse', 'run.csv'],
        ['vehicle-sim', 'report', '--engine', 'inprocess', '--cases', 'ex4_braking'],
        ['vehicle-sim', 'report', '--engine=inprocess'],
        ['mount', '-t', 'tmpfs', 'tmpfs', '/mnt'],
        [],
    ],
)
def test_other_commands_are_not(argv: list[str]) -> None:
    assert tiers.node_command(argv) is None


def test_a_test_not_marked_graph_that_starts_dds_or_a_node_fails_by_name(
    inner: pytest.Pytester,
) -> None:
    inner.makepyfile(test_inner=INNER_TESTS)
    result = inner.runpytest_subprocess('-p', 'no:cacheprovider', '-rA')
    result.assert_outcomes(failed=3, passed=2)
    for name, why in [
        ('test_unmarked_rclpy_init', 'it initialises an rclpy Context'),
        ('test_unmarked_node_process', "it runs the node module 'vehicle_sim.nodes.chassis'"),
        ('test_unmarked_caught', 'it runs the node module'),
    ]:
        result.stdout.fnmatch_lines([f'FAILED test_inner.py::{name}*'])
        result.stdout.fnmatch_lines([f'*test_inner.py::{name} is not marked graph but {why}*'])
    result.stdout.fnmatch_lines(['PASSED test_inner.py::test_marked_node_process'])


def test_a_hung_test_fails_by_name_and_the_run_goes_on(inner: pytest.Pytester) -> None:
    inner.makepyfile(
        test_hang="""
        import threading

        def test_hangs():
            threading.Event().wait()

        def test_after():
            pass
        """
    )
    result = inner.runpytest_subprocess('-p', 'no:cacheprovider', '--timeout=1', '-rA')
    result.assert_outcomes(failed=1, passed=1)
    result.stdout.fnmatch_lines(['FAILED test_hang.py::test_hangs - Failed: Timeout (>1.0s)*'])


def test_a_long_test_not_marked_slow_is_named(
    inner: pytest.Pytester, monkeypatch: pytest.MonkeyPatch
) -> None:
    inner.makepyfile(
        test_long="""
        import threading

        import pytest

        def test_long():
            threading.Event().wait(0.5)

        @pytest.mark.slow
        def test_long_and_marked():
            threading.Event().wait(0.5)

        def test_short():
            pass
        """
    )
    inner.makeini(INNER_INI + '    slow: over about 10 s\n')
    monkeypatch.setenv('VEHICLE_SIM_TEST_SLOW_REPORT_S', '0.4')
    result = inner.runpytest_subprocess('-p', 'no:cacheprovider')
    result.assert_outcomes(passed=3)
    result.stdout.fnmatch_lines(['tiers: test_long.py::test_long took * s, over 0.4 s, and is *'])
    assert result.stdout.str().count('tiers: ') == 1


@pytest.mark.graph
def test_a_test_hung_in_c_is_named_and_its_processes_killed(
    inner: pytest.Pytester, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An rclpy wait without timeout never returns to Python, where SIGALRM would fail it: the
    backstop names the test, kills what it started and ends the run."""
    pid_file = inner.path / 'child.pid'
    inner.makepyfile(
        test_c_hang=f"""
        import subprocess
        from pathlib import Path

        import pytest
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        @pytest.mark.graph
        def test_hangs_in_c():
            child = subprocess.Popen(['sleep', '600'], start_new_session=True)
            Path({str(pid_file)!r}).write_text(str(child.pid))
            context = Context()
            rclpy.init(context=context)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(rclpy.create_node('hung', context=context))
            executor.spin_once()
        """
    )
    monkeypatch.setenv('VEHICLE_SIM_TEST_BACKSTOP_GRACE_S', '2')
    result = inner.runpytest_subprocess('-p', 'no:cacheprovider', '--timeout=1', timeout=60)
    assert result.ret == 1
    result.stderr.fnmatch_lines(
        [
            '+++ TIMEOUT: test_c_hang.py::test_hangs_in_c still running 3 s after it started*',
            'killed * sleep 600',
            '+++ TIMEOUT: test_c_hang.py::test_hangs_in_c: this pytest process ends here*',
        ]
    )
    stat = Path(f'/proc/{pid_file.read_text()}/stat')
    assert not stat.exists() or stat.read_text().split(') ')[1].startswith('Z')
