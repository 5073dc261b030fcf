"""The chassis' side of the recording through a pipe (recorder/piped.py).

Unit tier, with a stand-in for the recorder process (a small Python script, no ROS): it gets
the pipe's stream (the topic names first, then what was framed) and the options; its failure
reaches the chassis as the text of its ``error:`` line, once it exited (a flush to a recorder
that is gone raises it); close ends the pipe, waits, and is safe twice; a recorder that does
not exit is named. What the chassis pipes covers every per-step topic it publishes or receives.

Graph tier: a chassis stopped (SIGINT) or killed (SIGKILL) mid-run leaves a finalized bag,
every per-step topic whole from step 0 (the recorder process ran niced, every thread of it);
a disk that fills fails the run in one ``error:`` line naming the recorder (the bags' equality
with a recorder process's: test_hosted.py).
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from nodes.graph_helpers import (
    DEADLINE_S,
    children_of,
    fresh_domain_id,
    launched_past_one_second,
    ros_env,
)

from vehicle_sim.bag.reader import BagReader
from vehicle_sim.graph import topics
from vehicle_sim.nodes.chassis_inputs import HelperFailed
from vehicle_sim.recorder import piped
from vehicle_sim.recorder.pipe import FrameReader
from vehicle_sim.recorder.pipe_recorder import RECORDER_NICE
from vehicle_sim.recorder.piped import PIPED, RecorderProcess

# The stand-in: copies the pipe into the --params file, then says STATUS and exits with CODE.
CHILD = """
import os, sys
opts = dict(zip(sys.argv[1::2], sys.argv[2::2]))
fd, status = int(opts['--pipe']), int(opts['--status'])
text, code = os.environ.get('STATUS', ''), int(os.environ.get('CODE', '0'))
if os.environ.get('EARLY'):
    os.write(status, text.encode())
    sys.exit(code)
got = b''
while chunk := os.read(fd, 65536):
    got += chunk
with open(opts['--params'], 'wb') as out:
    out.write(got)
os.write(status, opts['--namespace'].encode() if code == 0 and not text else text.encode())
sys.exit(code)
"""
COMMAND = (sys.executable, '-c', CHILD)


def start(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, **env: str) -> RecorderProcess:
    for name, value in env.items():
        monkeypatch.setenv(name, value)
    return RecorderProcess(str(tmp_path / 'got'), '/ns', command=COMMAND)


def test_the_recorder_gets_the_names_then_what_was_framed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    recorder = start(tmp_path, monkeypatch, CODE='0', STATUS='')
    recorder.writer.put(topics.ODOMETRY, b'odom')
    recorder.writer.put(topics.tyre_force('front'), b'force')
    recorder.flush()
    recorder.writer.put(topics.CLOCK, b'clock')
    # exit 0: a status text is not a failure (the stand-in echoes the namespace)
    assert recorder.close() == ''
    assert recorder.close() == ''
    reader = FrameReader()
    got = reader.feed((tmp_path / 'got').read_bytes())
    reader.finish()
    assert reader.names == PIPED
    assert got == [(topics.ODOMETRY, b'odom'), (topics.tyre_force('front'), b'force'),
                   (topics.CLOCK, b'clock')]  # fmt: skip
    assert recorder.code == 0


def test_a_failed_recorder_is_its_error_line_once_it_exited(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    text = 'recorder: bags/x/x_0.mcap: cannot write: No space left on device'
    recorder = start(tmp_path, monkeypatch, CODE='1', STATUS=text, EARLY='1')
    assert recorder.exited.wait(30.0)
    assert recorder.problem() == text
    recorder.writer.put(topics.CLOCK, b'clock')
    with pytest.raises(HelperFailed, match='No space left on device'):
        recorder.flush()  # its reader is gone
    assert recorder.close() == text
    assert recorder.close() == text  # the chassis says it once: it takes it once


def test_a_recorder_that_exits_non_zero_without_a_word_is_named(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    recorder = start(tmp_path, monkeypatch, CODE='1', STATUS='')
    assert recorder.close() == 'recorder: its process exited with code 1'


def test_a_recorder_that_does_not_exit_is_named(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(piped, 'EXIT_WAIT_S', 0.2)
    hang = (sys.executable, '-c', 'import signal; signal.pause()')
    recorder = RecorderProcess(str(tmp_path / 'got'), '/', command=hang)
    try:
        assert recorder.close() == 'recorder: did not finish within 0.2 s'
    finally:
        os.kill(recorder.proc.pid, signal.SIGKILL)
        recorder.proc.wait()


def test_every_per_step_topic_the_chassis_sees_is_piped() -> None:
    """The chassis publishes /clock, the tyre inputs, odometry, acceleration and applied
    commands and receives both tyres' forces: those go through the pipe; the tyres' slips and
    wheel states it never sees (the recorder reads them from DDS)."""
    seen = {topics.CLOCK, topics.TYRE_INPUTS, topics.ODOMETRY, topics.ACCELERATION,
            topics.CMD_APPLIED, *(topics.tyre_force(w) for w in topics.WHEELS)}  # fmt: skip
    assert set(topics.PER_STEP_TOPICS) & set(PIPED) == seen
    assert set(topics.COMMAND_TOPICS) <= set(PIPED)
    assert len(set(PIPED)) == len(PIPED)


# -- through the graph: stopping and failing ----------------------------------------------------

PIPED_RUN = ['run', 'ex4_step_steer_small', '--rate', '1', '--quiet', '--recorder', 'piped']


def wait_exited(pids: list[int], timeout_s: float) -> bool:
    """Wait (on pidfds) until none of ``pids`` runs; False if one still does at the timeout."""
    fds = []
    for pid in pids:
        with contextlib.suppress(ProcessLookupError):
            fds.append(os.pidfd_open(pid))
    try:
        deadline = time.monotonic() + timeout_s
        pending = list(fds)
        while pending:
            ready, _, _ = select.select(pending, [], [], max(deadline - time.monotonic(), 0.0))
            if not ready:
                return False
            pending = [fd for fd in pending if fd not in ready]
        return True
    finally:
        for fd in fds:
            os.close(fd)


def thread_nices(pid: int) -> list[int]:
    """The nice value of every thread of process ``pid`` (field 19 of its stat)."""
    nices = []
    for task in Path(f'/proc/{pid}/task').iterdir():
        try:
            stat = (task / 'stat').read_text()
        except FileNotFoundError:  # the thread ended meanwhile
            continue
        nices.append(int(stat[stat.rindex(')') + 2 :].split()[16]))
    return nices


def the_chassis(nodes: dict[int, int]) -> int:
    """The pid of the chassis among a run's node processes (it runs recorder/piped.py)."""
    found = [
        pid
        for pid in nodes
        if b'vehicle_sim.recorder.piped' in Path(f'/proc/{pid}/cmdline').read_bytes()
    ]
    assert len(found) == 1, found
    return found[0]


@pytest.mark.graph
@pytest.mark.slow
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGKILL], ids=lambda s: s.name)
def test_a_stopped_or_killed_chassis_leaves_a_finalized_bag_of_whole_steps(
    tmp_path: Path, sig: signal.Signals
) -> None:
    """SIGINT: the chassis closes the pipe, its recorder finalizes what came; SIGKILL: the pipe
    ends as the chassis dies, and the recorder (SIGTERM from the kernel) does the same. Every
    per-step topic from step 0 without a gap, past the 1 s recorded when the signal came."""
    bag = tmp_path / 'bag'
    with launched_past_one_second(tmp_path, [*PIPED_RUN, '--bag', str(bag)], 'pipe_probe') as run:
        chassis = the_chassis(run.nodes)
        recorder = list(children_of(chassis))
        assert len(recorder) == 1, recorder
        assert set(thread_nices(recorder[0])) == {RECORDER_NICE}  # every thread, DDS's too
        os.kill(chassis, sig)
        run.run.wait(DEADLINE_S)
        assert wait_exited(recorder, DEADLINE_S), 'the recorder process still runs'
    reader = BagReader(bag)
    scans = reader.scan()
    assert reader.truncated == [] and all(scan.finalized for scan in reader.scans)
    for topic in topics.PER_STEP_TOPICS:
        times = [log_ns for name, _, log_ns, _ in reader.messages() if name == topic]
        assert len(times) >= 1001 and times == [k * 1_000_000 for k in range(len(times))], topic
        assert scans[topic].message_count == len(times)


@pytest.mark.graph
@pytest.mark.slow
def test_a_full_disk_fails_the_run_in_one_recorder_error_line(
    small_disk: Path, tmp_path: Path
) -> None:
    argv = [*PIPED_RUN[:2], '--quiet', '--recorder', 'piped', '--bag', str(small_disk / 'bag')]
    run = subprocess.run(
        [sys.executable, '-m', 'vehicle_sim.cli.main', *argv],
        env=ros_env(fresh_domain_id()), capture_output=True, text=True, timeout=240,
        stdin=subprocess.DEVNULL,
    )  # fmt: skip
    errors = [line for line in run.stderr.splitlines() if line.startswith('error:')]
    assert run.returncode == 1, run.stderr
    assert len(errors) == 1, run.stderr
    assert "node 'chassis' exited with code 1: recorder: " in errors[0], run.stderr
    assert 'No space left on device' in errors[0], run.stderr
    assert 'Traceback' not in run.stderr


def test_the_chassis_error_line_waits_for_the_recorder_process(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # The recorder process logs to the stderr it shares with the chassis: a chassis refused
    # before its first step printed its line before the recorder's late start-up line, and
    # the launcher reported that line's "then on its stderr" (CI, under load).
    chassis = object.__new__(piped.PipedChassis)  # no node: only the line's holding
    assert chassis._fail('refused') == 1
    assert capsys.readouterr().err == ''
    chassis._say_held()
    chassis._say_held()  # said once
    assert capsys.readouterr().err == 'error: chassis: refused\n'
