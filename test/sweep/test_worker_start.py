"""The embedded cluster's fork server (vehicle_sim/sweep/worker_start.py): started before
this process imports the preloaded modules, it imports them in its own process, and its
forked children have them and ignore SIGINT; stopping it leaves no process."""

from __future__ import annotations

import multiprocessing
import os
import signal
import subprocess
import sys
from multiprocessing import forkserver

import pytest

from sweep.test_ordered_map import _children
from vehicle_sim.sweep import worker_start

PRELOADED = 'vehicle_sim.report.drag'  # imported by no module of this test


def _exit_imported(name: str) -> None:
    """Exit 0 if ``name`` was imported before this (forked) process began, else 3."""
    sys.exit(0 if name in sys.modules else 3)


def _interrupted_then_exec() -> None:
    """SIGINT to this (forked) process, then exit with the code of a program it runs (0 if that
    program has Python's own SIGINT handler); a KeyboardInterrupt fails the process."""
    os.kill(os.getpid(), signal.SIGINT)
    check = (
        'import signal, sys; '
        'sys.exit(signal.getsignal(signal.SIGINT) is not signal.default_int_handler)'
    )
    sys.exit(subprocess.run([sys.executable, '-c', check], check=False).returncode)


def _exitcode(target: object, *args: object) -> int | None:
    child = multiprocessing.get_context('forkserver').Process(target=target, args=args)
    child.start()
    child.join(timeout=60)
    return child.exitcode


def test_the_fork_server_imports_the_preload_and_ends_with_the_context() -> None:
    if PRELOADED in sys.modules:
        pytest.skip(f'{PRELOADED} was imported by an earlier test of this process')
    before = _children()
    with worker_start.fork_server([PRELOADED]):
        server = forkserver._forkserver._forkserver_pid
        assert server in _children() - before
        assert _exitcode(_exit_imported, PRELOADED) == 0  # the fork had it before its target
        assert PRELOADED not in sys.modules  # imported there, not here
    assert forkserver._forkserver._forkserver_pid is None
    assert _children() - before == set()


def test_stopping_no_fork_server_does_nothing() -> None:
    worker_start.stop_fork_server()
    worker_start.stop_fork_server()
    assert forkserver._forkserver._forkserver_pid is None


def test_a_forked_worker_takes_ctrl_c_without_acting_and_what_it_runs_keeps_it() -> None:
    # Ctrl-C reaches the terminal's whole process group: the sweep stops its cluster itself,
    # and a worker's KeyboardInterrupt printed Dask's tracebacks over the terminal. What a
    # worker runs (the graph engine's ``vehicle-sim run``) still stops on SIGINT.
    with worker_start.fork_server([]):
        assert _exitcode(_interrupted_then_exec) == 0
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # this process's
