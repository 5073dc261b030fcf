"""Faults from outside: the launcher killed mid-run (SIGTERM, SIGHUP, SIGKILL), a disk that fills.

Every process that touches DDS runs on loopback with a domain id of its own test. The full disk
is a small tmpfs that the test mounts (it needs root, as CI has) and unmounts in its finalizer.
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from nav_msgs.msg import Odometry
from nodes.graph_helpers import (
    DEADLINE_S,
    Probe,
    fresh_domain_id,
    launched_past_one_second,
    ros_env,
    still_running,
)
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from vehicle_sim.bag.reader import BagReader
from vehicle_sim.bag.recover import recover
from vehicle_sim.graph import messages, topics
from vehicle_sim.graph.qos import GRAPH_QOS

pytestmark = pytest.mark.graph

NS = 1_000_000_000
# The bound: no child of a dead launcher may be alive this long after its death.
ORPHAN_DEADLINE_S = 3.0


def wait_gone(pids: dict[int, int], timeout_s: float) -> list[int]:
    """Wait until none of ``pids`` (pid -> start time, any parent) runs; returns the rest."""
    fds = {}
    for pid in still_running(pids):
        try:
            fds[pid] = os.pidfd_open(pid)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + timeout_s
    try:
        while fds:
            ready, _, _ = select.select(list(fds.values()), [], [], deadline - time.monotonic())
            if not ready:
                break
            for pid in [p for p, fd in fds.items() if fd in ready]:
                os.close(fds.pop(pid))
    finally:
        for fd in fds.values():
            os.close(fd)
    return still_running(pids)


# -- the launcher killed mid-run ---------------------------------------------------------------


# The launcher's command lines: a 10 s scenario in real time, live mode until stopped.
LAUNCHERS = {
    'run': ['run', 'ex4_step_steer_small', '--rate', '1', '--quiet'],
    'live': ['live'],
}


@pytest.mark.slow
@pytest.mark.parametrize(
    'sig', [signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGKILL], ids=lambda s: s.name
)
@pytest.mark.parametrize('command', list(LAUNCHERS))
def test_killed_launcher_leaves_no_node_and_a_finalized_bag(
    tmp_path: Path, command: str, sig: signal.Signals
) -> None:
    bag = tmp_path / 'bag'
    argv = [*LAUNCHERS[command], '--bag', str(bag)]
    with launched_past_one_second(tmp_path, argv, 'test_kill_probe') as launched:
        nodes = launched.nodes
        # run: tyres, player, chassis hosting the recorder; live: tyres, chassis, recorder
        assert len(nodes) == 4, nodes
        launched.run.send_signal(sig)
        code = launched.run.wait(DEADLINE_S)
        left = wait_gone(nodes, ORPHAN_DEADLINE_S)
    stderr = (tmp_path / 'run.stderr').read_text()
    assert left == [], f'still running {ORPHAN_DEADLINE_S:g} s after {sig.name}: {left}'
    if sig == signal.SIGKILL:
        assert code == -signal.SIGKILL
    else:
        # run: the shell's code of a signal; live runs until stopped, so that is success
        assert code == (128 + sig if command == 'run' else 0), stderr
        assert 'Traceback' not in stderr, stderr
        if command == 'run':
            assert f'interrupted by {sig.name}; bag {bag} kept' in stderr, stderr
        else:
            assert 'live: stopped after' in (tmp_path / 'run.stdout').read_text()
    # The recorder finalized the bag on the way out, even after SIGKILL (PR_SET_PDEATHSIG).
    reader = BagReader(bag)
    counts = {name: s.message_count for name, s in reader.scan().items()}
    assert reader.truncated == [] and all(scan.finalized for scan in reader.scans)
    assert reader.metadata is not None
    assert {t.name: t.message_count for t in reader.metadata.topics} == counts
    assert counts[topics.ODOMETRY] >= 1001, counts
    assert (bag / 'log' / 'chassis.stderr').is_file()


# -- a disk that fills while recording ------------------------------------------------------------

DT_NS = 10_000_000  # 100 steps per second of sim time: the recorder flushes every 100 steps
WINDOW_STEPS = 20  # like the chassis: never more than this ahead of the recorder's progress


def test_full_disk_reports_the_first_failure_and_keeps_the_flushed_part(
    small_disk: Path, tmp_path: Path
) -> None:
    domain = fresh_domain_id()
    bag = small_disk / 'bag'
    err_path = tmp_path / 'recorder.stderr'
    with err_path.open('wb') as err:
        recorder = subprocess.Popen(
            [sys.executable, '-m', 'vehicle_sim.recorder.node', '--ros-args',
             '-p', f'output:={bag}', '-p', 'compression:=none',
             '-p', f"topics:=['{topics.CLOCK}','{topics.ODOMETRY}']"],
            env=ros_env(domain), stdout=subprocess.DEVNULL, stderr=err,
        )  # fmt: skip
    probe = Probe('test_disk_probe', domain)
    try:
        progress = probe.subscribe(
            Float64MultiArray, topics.RECORDER_PROGRESS, messages.progress_codec()
        )
        clock_pub = probe.node.create_publisher(Clock, topics.CLOCK, GRAPH_QOS)
        odom_pub = probe.node.create_publisher(Odometry, topics.ODOMETRY, GRAPH_QOS)
        probe.spin_until(
            lambda: (
                clock_pub.get_subscription_count() > 0 and odom_pub.get_subscription_count() > 0
            ),
            'the recorder subscribed',
            alive={'recorder': recorder},
        )
        step = 0
        while recorder.poll() is None:
            assert step < 100_000, 'the 256 KiB disk never filled'
            clock, odom = Clock(), Odometry()
            clock.clock.sec, clock.clock.nanosec = divmod(step * DT_NS, NS)
            odom.header.stamp = clock.clock
            clock_pub.publish(clock)
            odom_pub.publish(odom)
            lag_ns = (step - WINDOW_STEPS) * DT_NS
            # Flow control as the chassis does it, until the recorder gives up.
            while recorder.poll() is None and not (progress and progress[-1][0] >= lag_ns):
                probe.executor.spin_once(timeout_sec=0.05)
            step += 1
        code = recorder.wait(DEADLINE_S)
    finally:
        if recorder.poll() is None:
            recorder.kill()
            recorder.wait()
        probe.close()
    stderr = err_path.read_text()
    print(f'\nrecorder stderr after {step} steps:\n{stderr}')
    assert code == 1, stderr
    errors = [line for line in stderr.splitlines() if line.startswith('error:')]
    assert len(errors) == 1 and 'No space left on device' in errors[0], stderr
    assert 'Traceback' not in stderr
    assert [p.name for p in bag.iterdir() if p.stat().st_size == 0 or 'tmp' in p.name] == []
    # Room again (as after deleting something): the flushed part is recoverable.
    subprocess.run(['mount', '-o', 'remount,size=4m', str(small_disk)], check=True)
    report = recover(bag)
    assert report.message_count >= 100, report
