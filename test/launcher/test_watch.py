"""The launcher's watch: a stopped chassis (or node) and a chassis whose sim time stands still
fail the run with an error naming it; a slow chassis never does."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from nodes.graph_helpers import (
    DEADLINE_S,
    launched_past_one_second,
    still_running,
)

from vehicle_sim.bag.reader import BagReader
from vehicle_sim.graph import topics
from vehicle_sim.launcher import LaunchError
from vehicle_sim.launcher import watch as watch_module
from vehicle_sim.launcher.watch import Watch, last_progress, process_state

NS = 1_000_000_000


class Clock:
    """A wall clock the test advances (the watch's time.monotonic)."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture
def clock(monkeypatch: pytest.MonkeyPatch) -> Clock:
    fake = Clock()
    monkeypatch.setattr(watch_module.time, 'monotonic', fake)
    return fake


@pytest.fixture
def stopped() -> Iterator[subprocess.Popen[bytes]]:
    """A sleeping child under SIGSTOP (continued and killed after the test)."""
    proc = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(300)'])
    os.kill(proc.pid, signal.SIGSTOP)
    os.waitpid(proc.pid, os.WUNTRACED)  # returns once it is stopped
    try:
        yield proc
    finally:
        os.kill(proc.pid, signal.SIGCONT)
        proc.kill()
        proc.wait()


def test_process_state_reads_a_stopped_process(stopped: subprocess.Popen[bytes]) -> None:
    assert process_state(stopped.pid) == 'T'
    assert process_state(os.getpid()) in {'R', 'S'}


def test_a_stopped_chassis_fails_after_the_step_timeout(
    clock: Clock, stopped: subprocess.Popen[bytes]
) -> None:
    watch = Watch(5.0)
    procs = {'chassis': stopped}
    watch.check(procs, None)
    clock.now += 4.9
    watch.check(procs, None)
    clock.now += 0.1
    with pytest.raises(LaunchError) as failed:
        watch.check(procs, None)
    assert str(failed.value).startswith(
        f"node 'chassis' (pid {stopped.pid}) stopped (SIGSTOP) for 5.0 s; "
        'a node may be stopped at most 5 s (the step timeout, --timeout 5 s)'
    )


def test_another_stopped_node_is_left_to_the_chassis_first(
    clock: Clock, stopped: subprocess.Popen[bytes]
) -> None:
    watch = Watch(5.0)
    procs = {'rear_tyre': stopped}
    watch.check(procs, 1.0)
    clock.now += 9.9
    watch.check(procs, 1.0)
    clock.now += 0.1
    with pytest.raises(LaunchError, match=r"node 'rear_tyre' .* stopped \(SIGSTOP\) for 10.0 s"):
        watch.check(procs, 1.0)


def test_a_chassis_whose_sim_time_stands_still_fails(clock: Clock) -> None:
    chassis = subprocess.Popen([sys.executable, '-c', 'pass'])
    chassis.wait()
    procs = {'chassis': chassis}
    watch = Watch(5.0, step_wall_s=0.5)
    watch.check(procs, 2.5)
    clock.now += 10.4
    watch.check(procs, 2.5)
    clock.now += 0.1
    with pytest.raises(LaunchError) as failed:
        watch.check(procs, 2.5)
    assert str(failed.value).startswith(
        f"node 'chassis' (pid {chassis.pid}) made no progress for 10.5 s (sim time 2.500 s); "
        'at most 10.5 s of wall time allowed'
    )


def test_a_slow_chassis_or_one_still_starting_never_fails(clock: Clock) -> None:
    chassis = subprocess.Popen([sys.executable, '-c', 'pass'])
    chassis.wait()
    procs = {'chassis': chassis}
    watch = Watch(5.0)
    for _ in range(100):  # start-up: no progress line yet, the chassis times its own waits
        clock.now += 9.0
        watch.check(procs, None)
    for k in range(100):  # a step of 1e-5 s sim every 9 s of wall time
        clock.now += 9.0
        watch.check(procs, k * 1e-5)


def test_last_progress_is_the_latest_line(tmp_path: Path) -> None:
    log = tmp_path / 'chassis.stdout'
    assert last_progress(log) is None
    log.write_text('')
    assert last_progress(log) is None
    log.write_text('progress 0.000000\nprogress 0.250000\n')
    assert last_progress(log) == 0.25


# -- the graph -----------------------------------------------------------------------------------

# A 10 s scenario in real time; live mode until stopped.
LAUNCHERS = {
    'run': ['run', 'ex4_step_steer_small', '--rate', '1', '--quiet'],
    'live': ['live'],
}


@pytest.mark.graph
@pytest.mark.slow
@pytest.mark.parametrize('command', list(LAUNCHERS))
def test_a_stopped_chassis_fails_the_run_naming_it(tmp_path: Path, command: str) -> None:
    bag = tmp_path / 'bag'
    argv = [*LAUNCHERS[command], '--bag', str(bag)]
    with launched_past_one_second(tmp_path, argv, 'test_watch_probe') as launched:
        (chassis,) = [
            pid
            for pid in launched.nodes
            if b'__node:=chassis\x00' in Path(f'/proc/{pid}/cmdline').read_bytes()
        ]
        os.kill(chassis, signal.SIGSTOP)
        try:
            code = launched.run.wait(DEADLINE_S)
            left = still_running(launched.nodes)
        finally:
            if chassis in still_running(launched.nodes):
                os.kill(chassis, signal.SIGCONT)
    stderr = (tmp_path / 'run.stderr').read_text()
    print(f'\n{command} stderr:\n{stderr}')
    assert code == 1, stderr
    assert f"error: node 'chassis' (pid {chassis}) stopped (SIGSTOP) for " in stderr, stderr
    assert 'Traceback' not in stderr, stderr
    assert left == [], f'still running after the launcher exited: {left}'
    reader = BagReader(bag)  # kept, finalized, as for any node failure
    assert reader.truncated == [] and all(scan.finalized for scan in reader.scans)
    assert reader.scan()[topics.ODOMETRY].message_count >= 1001
