"""Test tiers, checked: a test that starts DDS or a node process must be marked ``graph``.

A pytest plugin (registered by test/conftest.py). While a test not marked ``graph`` runs, an
rclpy ``Context.init`` (``rclpy.init`` included) or a ``subprocess.Popen`` of a node process
raises ``TierError`` naming the test, and the test fails even if its code caught the error.

It also backs pytest-timeout's signal method: a test that hangs in C code (an rclpy wait with
no timeout never returns to Python, so the SIGALRM handler never runs) is named on stderr once
its limit plus ``BACKSTOP_GRACE_S`` has passed, its stacks are dumped, every process it started
is killed and the pytest process exits with 1 (under pytest-xdist: the worker, which xdist
replaces, naming the test, and the run goes on). At the end of the session any process the
tests left running is killed too, and the tests not marked ``slow`` that took over
``SLOW_REPORT_S`` are named (a warning: timings vary with the machine's load).
"""

from __future__ import annotations

import faulthandler
import functools
import os
import shlex
import signal
import subprocess
import sys
import threading
from collections.abc import Callable, Generator, Sequence
from pathlib import Path
from typing import Any

import pytest
from rclpy.context import Context

# Seconds past a test's limit before the backstop ends the run: room for the signal method's
# failure to unwind and the test's teardown (a graph's close escalates over a few seconds).
# The tests of the backstop shorten it (environment variable).
BACKSTOP_GRACE_S = float(os.environ.get('VEHICLE_SIM_TEST_BACKSTOP_GRACE_S', '30'))

# A test not marked slow that takes this long [s] (setup, call and teardown) is named at the
# end: 3 times the ~10 s of the marker's definition, so a loaded machine alone does not do it.
SLOW_REPORT_S = float(os.environ.get('VEHICLE_SIM_TEST_SLOW_REPORT_S', '30'))

# What starts node processes: the package's node entry points (setup.py), their modules, and
# the `vehicle-sim` subcommands that start a graph (`report` runs the course study's graph).
NODE_EXECUTABLES = frozenset(
    {
        'chassis',
        'tyre',
        'player',
        'recorder',
        'path_follower',
        'preview_driver',
        'speed_controller',
        'joy_teleop',
        'cmd_vel',
        'foxglove_bridge',
        'ros2',
    }
)
NODE_MODULE_PREFIXES = (
    'vehicle_sim.nodes.',
    'vehicle_sim.recorder.node',
    'vehicle_sim.teleop.app',
    'vehicle_sim.foxglove_bridge.node',
    'scenario_player.',
)
CLI_MODULE = 'vehicle_sim.cli.main'
GRAPH_SUBCOMMANDS = frozenset({'run', 'live', 'drive', 'report'})


class TierError(Exception):
    """A test not marked ``graph`` started DDS or a node process."""


def _python_command(argv: Sequence[str]) -> tuple[str | None, str | None, list[str]]:
    """(``-m`` module, ``-c`` code, the arguments after them) of a Python command line."""
    for i, arg in enumerate(argv[1:], 1):
        if arg in ('-m', '-c') and i + 1 < len(argv):
            value, rest = argv[i + 1], list(argv[i + 2 :])
            return (value, None, rest) if arg == '-m' else (None, value, rest)
        if not arg.startswith('-'):
            break
    return None, None, []


def node_command(args: Any) -> str | None:
    """Why the command line ``args`` (as given to Popen) starts DDS or a node, or None."""
    argv = shlex.split(args) if isinstance(args, str) else [os.fspath(a) for a in args]
    if not argv:
        return None
    program = Path(str(argv[0])).name
    module, code, rest = _python_command([str(a) for a in argv])
    if program in NODE_EXECUTABLES:
        return f'it runs the node executable {program!r}'
    if module is not None and module.startswith(NODE_MODULE_PREFIXES):
        return f'it runs the node module {module!r}'
    if code is not None and ('rclpy.init' in code or 'create_node' in code):
        return 'it runs Python code that starts rclpy'
    if program == 'vehicle-sim':
        rest = [str(a) for a in argv[1:]]
    elif module != CLI_MODULE:
        return None
    positional = [a for a in rest if not a.startswith('-')]
    pairs = zip(rest, rest[1:], strict=False)
    inprocess = '--engine=inprocess' in rest or ('--engine', 'inprocess') in pairs
    if positional[:1] == ['report'] and inprocess:  # the in-process engine starts no graph
        return None
    if positional and positional[0] in GRAPH_SUBCOMMANDS and not {'-h', '--help'} & set(rest):
        return f'it runs `vehicle-sim {positional[0]}`, which starts a graph'
    return None


class TierCheck:
    """The plugin: the running test, and the rclpy and Popen entries it guards."""

    def __init__(self) -> None:
        self.item: pytest.Item | None = None
        self.violations: dict[str, list[str]] = {}
        self.durations: dict[str, float] = {}
        self.unmarked_slow: set[str] = set()
        self._undo: list[Callable[[], None]] = []

    def install(self) -> None:
        """Wrap ``Context.init`` and ``Popen.__init__`` (undone by ``uninstall``)."""
        self._wrap(Context, 'init', lambda *a, **k: 'it initialises an rclpy Context (DDS)')
        self._wrap(subprocess.Popen, '__init__', lambda _self, args, *a, **k: node_command(args))

    def uninstall(self) -> None:
        """Restore what ``install`` wrapped."""
        while self._undo:
            self._undo.pop()()

    def _wrap(self, owner: Any, name: str, reason: Callable[..., str | None]) -> None:
        original = getattr(owner, name)

        @functools.wraps(original)
        def guarded(*args: Any, **kwargs: Any) -> Any:
            item = self.item
            if item is not None and item.get_closest_marker('graph') is None:
                why = reason(*args, **kwargs)
                if why is not None:
                    message = (
                        f'{item.nodeid} is not marked graph but {why}: mark it '
                        '@pytest.mark.graph (or its module: pytestmark = pytest.mark.graph)'
                    )
                    self.violations.setdefault(item.nodeid, []).append(message)
                    raise TierError(message)
            return original(*args, **kwargs)

        setattr(owner, name, guarded)
        self._undo.append(lambda: setattr(owner, name, original))

    @pytest.hookimpl(wrapper=True)
    def pytest_runtest_protocol(self, item: pytest.Item) -> Generator[None, object, object]:
        self.item = item
        backstop = _start_backstop(item)
        try:
            return (yield)
        finally:
            if backstop is not None:
                backstop.cancel()
            self.item = None

    @pytest.hookimpl(wrapper=True)
    def pytest_runtest_makereport(
        self, item: pytest.Item, call: pytest.CallInfo[None]
    ) -> Generator[None, pytest.TestReport, pytest.TestReport]:
        report = yield
        self.durations[item.nodeid] = self.durations.get(item.nodeid, 0.0) + report.duration
        if call.when == 'teardown' and item.get_closest_marker('slow') is None:
            if self.durations[item.nodeid] > SLOW_REPORT_S:
                self.unmarked_slow.add(item.nodeid)
        # A TierError the test's own code caught still fails it.
        if call.when == 'call' and item.nodeid in self.violations and report.passed:
            report.outcome = 'failed'
            report.longrepr = '\n'.join(self.violations[item.nodeid])
        return report

    def pytest_terminal_summary(self, terminalreporter: Any) -> None:
        for nodeid in sorted(self.unmarked_slow):
            terminalreporter.write_line(
                f'tiers: {nodeid} took {self.durations[nodeid]:.0f} s, over '
                f'{SLOW_REPORT_S:g} s, and is not marked slow: mark it @pytest.mark.slow'
            )

    def pytest_sessionfinish(self, session: pytest.Session) -> None:
        if session.config.pluginmanager.has_plugin('dsession'):
            return  # pytest-xdist's controller: its children are the workers, each checks its own
        left = _kill_descendants()
        if left:
            print(f'\ntiers: killed {len(left)} process(es) the tests left running:', *left,
                  sep='\n  ', file=sys.stderr)  # fmt: skip


def _limit_s(item: pytest.Item) -> float:
    """The pytest-timeout limit of ``item`` [s] (0: none): its marker, --timeout, the ini."""
    marker = item.get_closest_marker('timeout')
    if marker is not None and (marker.args or 'timeout' in marker.kwargs):
        value = marker.args[0] if marker.args else marker.kwargs['timeout']
    else:
        value = item.config.getoption('timeout', None) or item.config.getini('timeout')
    return float(value or 0)


def _start_backstop(item: pytest.Item) -> threading.Timer | None:
    limit = _limit_s(item)
    if limit <= 0:
        return None
    timer = threading.Timer(limit + BACKSTOP_GRACE_S, _hung, (item, limit))
    timer.daemon = True
    timer.name = f'tiers backstop {item.nodeid}'
    timer.start()
    return timer


def _hung(item: pytest.Item, limit: float) -> None:
    """The test outlived its limit and the signal method's failure: name it, end it all."""
    capture = item.config.pluginmanager.getplugin('capturemanager')
    if capture is not None:
        capture.suspend_global_capture(in_=True)
    print(
        f'\n+++ TIMEOUT: {item.nodeid} still running {limit + BACKSTOP_GRACE_S:.0f} s after '
        f'it started (limit {limit:.0f} s; hung where SIGALRM cannot reach, e.g. a wait in C) '
        '+++\nstacks of every thread:',
        file=sys.stderr, flush=True,
    )  # fmt: skip
    faulthandler.dump_traceback(file=sys.stderr, all_threads=True)
    for line in _kill_descendants():
        print(f'killed {line}', file=sys.stderr)
    print(
        f'+++ TIMEOUT: {item.nodeid}: this pytest process ends here (exit 1) +++', file=sys.stderr
    )
    sys.stderr.flush()
    os._exit(1)


def _descendants(root: int) -> list[int]:
    """The pids of every live descendant of ``root`` (from /proc)."""
    parents: dict[int, list[int]] = {}
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / 'stat').read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(')') + 2 :].split()
        if fields[0] != 'Z':
            parents.setdefault(int(fields[1]), []).append(int(entry.name))
    found, todo = [], [root]
    while todo:
        kids = parents.get(todo.pop(), [])
        found += kids
        todo += kids
    return found


def _kill_descendants() -> list[str]:
    """SIGKILL every descendant of this process; their pids and command lines."""
    killed = []
    for pid in _descendants(os.getpid()):
        try:
            argv = Path(f'/proc/{pid}/cmdline').read_bytes().replace(b'\0', b' ').decode()
            os.kill(pid, signal.SIGKILL)
        except OSError:
            continue
        killed.append(f'{pid} {argv.strip()}')
    return killed


def register(config: pytest.Config) -> None:
    """Install the tier check and register it as the plugin ``tiers`` (once per session)."""
    if config.pluginmanager.has_plugin('tiers'):
        return
    check = TierCheck()
    check.install()
    config.pluginmanager.register(check, 'tiers')
    config.add_cleanup(check.uninstall)
