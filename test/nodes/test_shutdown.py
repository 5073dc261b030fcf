"""Nodes stop on SIGINT/SIGTERM even when started with SIGINT ignored (a script's background job).

A non-interactive shell starts background jobs with SIGINT ignored; rclpy's handler then wakes
the WaitSet but no KeyboardInterrupt follows. The nodes must still exit cleanly (code 0).
"""

from __future__ import annotations

import queue
import signal
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import pytest
from std_msgs.msg import Float64MultiArray

from vehicle_sim import topics
from vehicle_sim.qos import GRAPH_QOS

from .graph_helpers import DEADLINE_S, Probe, fresh_domain_id, reap, ros_env

PRESET = 'vehicle_sim/presets/ex4_car.yaml'


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _start_waiting_tyre(
    repo_root: Path, probe_name: str, **popen: Any
) -> tuple[Probe, subprocess.Popen[bytes]]:
    """A front tyre node, returned once it is up and waiting for inputs, and a probe node."""
    domain = fresh_domain_id()
    probe = Probe(probe_name, domain)
    pub = probe.node.create_publisher(Float64MultiArray, topics.TYRE_INPUTS, GRAPH_QOS)
    proc = subprocess.Popen(
        [sys.executable, '-m', 'vehicle_sim.nodes.tyre', '--ros-args', '-p', 'wheel:=front',
         '--params-file', str(repo_root / PRESET)],
        env=ros_env(domain), cwd=repo_root, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        **popen,
    )  # fmt: skip
    try:
        # The tyre is up and waiting once its subscription matches our publisher.
        probe.spin_until(lambda: pub.get_subscription_count() > 0, 'the tyre node',
                         alive={'tyre': proc})  # fmt: skip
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
