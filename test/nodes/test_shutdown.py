"""Nodes stop on SIGINT/SIGTERM even when started with SIGINT ignored (a script's background job),
and however many of them arrive while they stop.

A non-interactive shell starts background jobs with SIGINT ignored; rclpy's handler then wakes
the WaitSet but no KeyboardInterrupt follows. The nodes must still exit cleanly (code 0).
`timeout -s INT ... ros2 launch` forwards one more SIGINT while the nodes stop.
"""

from __future__ import annotations

import queue
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from vehicle_sim.graph import topics
from vehicle_sim.graph.qos import GRAPH_QOS

from .graph_helpers import DEADLINE_S, Probe, fresh_domain_id, reap, ros_env

pytestmark = pytest.mark.graph

PRESET = 'vehicle_sim/presets/ex4_car.yaml'


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


# node -> (its arguments, the topic it waits on, that topic's type)
NODES = {
    'tyre': (['vehicle_sim.nodes.tyre', '--ros-args', '-p', 'wheel:=front', '--params-file',
              PRESET], topics.TYRE_INPUTS, Float64MultiArray),
    'player': (['scenario_player.player_node', '--ros-args', '-p', 'scenario:=ex4_braking'],
               topics.PLAYER_REQUEST, Clock),
}  # fmt: skip


def _start_waiting_tyre(
    repo_root: Path, probe_name: str, node: str = 'tyre', **popen: Any
) -> tuple[Probe, subprocess.Popen[bytes]]:
    """A node (default: a front tyre), returned once it is up and waiting for its input, and a
    probe node."""
    domain = fresh_domain_id()
    probe = Probe(probe_name, domain)
    argv, topic, msg_type = NODES[node]
    pub = probe.node.create_publisher(msg_type, topic, GRAPH_QOS)
    proc = subprocess.Popen(
        [sys.executable, '-m', *argv],
        env=ros_env(domain), cwd=repo_root, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        **popen,
    )  # fmt: skip
    try:
        # The node is up and waiting once its subscription matches our publisher.
        probe.spin_until(lambda: pub.get_subscription_count() > 0, f'the {node} node',
                         alive={node: proc})  # fmt: skip
    except BaseException:
        reap(proc)
        probe.close()
        raise
    return probe, proc


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_tyre_exits_on_signal_with_sigint_ignored(repo_root, sig: signal.Signals) -> None:
    probe, proc = _start_waiting_tyre(repo_root, 'shutdown_probe', preexec_fn=_ignore_sigint)
    try:
        proc.send_signal(sig)
        code = proc.wait(DEADLINE_S)
        assert code == 0, proc.stderr.read().decode(errors='replace') if proc.stderr else ''
    finally:
        reap(proc)
        probe.close()


@pytest.mark.parametrize('node', list(NODES))
@pytest.mark.parametrize(
    'signals',
    [(signal.SIGINT, signal.SIGINT), (signal.SIGINT, signal.SIGTERM), (signal.SIGTERM,)],
    ids=lambda sigs: '-'.join(s.name for s in sigs),
)
def test_signals_during_shutdown_still_exit_cleanly(
    repo_root, node: str, signals: tuple[signal.Signals, ...]
) -> None:
    """Signals sent one after another until the node is gone: every one of them may hit its
    teardown, and it still exits with code 0 and no traceback."""
    probe, proc = _start_waiting_tyre(repo_root, 'burst_probe', node)
    sent = 0
    deadline = time.monotonic() + DEADLINE_S
    try:
        while proc.poll() is None:
            assert time.monotonic() < deadline, f'still running after {sent} signals'
            proc.send_signal(signals[min(sent, len(signals) - 1)])
            sent += 1
            try:
                proc.wait(0.001)
            except subprocess.TimeoutExpired:
                pass
        stderr = proc.stderr.read().decode(errors='replace') if proc.stderr else ''
    finally:
        reap(proc)
        probe.close()
    assert proc.returncode == 0, f'after {sent} signals: {stderr}'
    assert 'Traceback' not in stderr and 'KeyboardInterrupt' not in stderr, stderr


def test_sigusr1_prints_the_node_stacks_and_the_node_runs_on(repo_root) -> None:
    probe, proc = _start_waiting_tyre(repo_root, 'stack_probe')
    lines: queue.Queue[str] = queue.Queue()

    def read_stderr() -> None:
        for raw in proc.stderr:
            lines.put(raw.decode(errors='replace'))

    reader = threading.Thread(target=read_stderr, daemon=True)
    reader.start()
    try:
        proc.send_signal(signal.SIGUSR1)
        dump = []
        while not any('lockstep.py' in line for line in dump):
            dump.append(lines.get(timeout=DEADLINE_S))
        assert any('most recent call first' in line for line in dump), dump
        assert proc.poll() is None, 'SIGUSR1 must not stop the node'
        proc.send_signal(signal.SIGINT)
        assert proc.wait(DEADLINE_S) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        reader.join(DEADLINE_S)  # the pipe is at its end once the node is gone
        reap(proc)
        probe.close()
