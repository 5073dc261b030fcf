"""The piped recorder process in the background while its chassis steps (recorder/background.py),
on a real child process with threads of its own."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from vehicle_sim.recorder.background import (
    BEHIND,
    CAUGHT_UP,
    RECORDER_NICE,
    Background,
    can_restore,
    set_idle,
)

# A process of three threads at nice RECORDER_NICE (set before they start: they inherit it),
# all blocked until its stdin closes.
CHILD = f"""
import os, sys, threading
os.nice({RECORDER_NICE})
done = threading.Event()
for _ in range(2):
    threading.Thread(target=done.wait, daemon=True).start()
print('ready', flush=True)
sys.stdin.read()
"""
WINDOW = 200


@pytest.fixture
def child() -> Iterator[int]:
    proc = subprocess.Popen(
        [sys.executable, '-c', CHILD], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None and proc.stdout.readline() == 'ready\n'
        yield proc.pid
    finally:
        assert proc.stdin is not None
        proc.stdin.close()
        proc.wait(30)


def policies(pid: int) -> list[tuple[int, int]]:
    """(scheduling policy, nice) of every thread of ``pid`` (fields 41 and 19 of its stat)."""
    out = []
    for task in Path(f'/proc/{pid}/task').iterdir():
        fields = (task / 'stat').read_text().rsplit(')', 1)[1].split()
        out.append((int(fields[38]), int(fields[16])))
    return out


IDLE = (os.SCHED_IDLE, RECORDER_NICE)
OTHER = (os.SCHED_OTHER, RECORDER_NICE)


def test_set_idle_schedules_every_thread_and_back_keeping_its_nice(child: int) -> None:
    assert policies(child) == [OTHER] * 3
    assert set_idle(child, idle=True)
    assert policies(child) == [IDLE] * 3
    restored = set_idle(child, idle=False)
    assert restored == can_restore(RECORDER_NICE)  # root, or an RLIMIT_NICE allowing it
    assert policies(child) == [OTHER if restored else IDLE] * 3


def test_set_idle_of_a_process_gone_is_false() -> None:
    proc = subprocess.Popen([sys.executable, '-c', ''])
    proc.wait(30)
    assert not set_idle(proc.pid, idle=True)


def test_background_follows_the_recorder_lag_with_hysteresis(child: int) -> None:
    """Idle from the first step; back in the foreground beyond BEHIND of the window's lag, in
    the background again once within CAUGHT_UP; for good in the foreground at the end."""
    background = Background(child, WINDOW, nice=RECORDER_NICE)
    if not can_restore(RECORDER_NICE):  # could not raise it back: never lowered
        assert not background.usable
        background.follow(0, -1)
        assert policies(child) == [OTHER] * 3
        return
    behind, caught_up = round(BEHIND * WINDOW), round(CAUGHT_UP * WINDOW)
    background.follow(0, -1)
    assert policies(child) == [IDLE] * 3
    background.follow(behind, 0)  # a lag of BEHIND: still idle
    assert policies(child) == [IDLE] * 3
    background.follow(behind + 1, 0)
    assert policies(child) == [OTHER] * 3
    background.follow(behind + 2, behind + 1 - caught_up)  # lag caught_up + 1: not yet
    assert policies(child) == [OTHER] * 3
    background.follow(behind + 2, behind + 2 - caught_up)
    assert policies(child) == [IDLE] * 3
    assert background.switches == 3
    background.foreground()
    assert policies(child) == [OTHER] * 3
    background.follow(behind + 3, behind + 3)  # the run is over: no change any more
    background.foreground()
    assert policies(child) == [OTHER] * 3 and background.switches == 4


def test_no_window_no_background(child: int) -> None:
    background = Background(child, 0, nice=RECORDER_NICE)
    background.follow(0, -1)
    assert not background.usable and policies(child) == [OTHER] * 3


LEAVING = f"""
import os, sys, threading
from vehicle_sim.recorder.background import leave_background
os.nice({RECORDER_NICE})
threading.Thread(target=threading.Event().wait, daemon=True).start()
print('ready', flush=True)
sys.stdin.readline()
print(leave_background(), flush=True)
sys.stdin.read()
"""


@pytest.mark.skipif(not can_restore(RECORDER_NICE), reason='may not raise SCHED_IDLE back here')
def test_a_recorder_left_idle_by_its_chassis_leaves_the_background_itself() -> None:
    """The recorder process at the end of its pipe (its chassis killed while it was idle)
    puts every thread of itself back to SCHED_OTHER: finalizing is not starved."""
    proc = subprocess.Popen(
        [sys.executable, '-c', LEAVING], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    assert proc.stdin is not None and proc.stdout is not None
    try:
        assert proc.stdout.readline() == 'ready\n'
        assert set_idle(proc.pid, idle=True)
        assert policies(proc.pid) == [IDLE] * 2
        proc.stdin.write('\n')
        proc.stdin.flush()
        assert proc.stdout.readline() == 'True\n'
        assert policies(proc.pid) == [OTHER] * 2
    finally:
        proc.stdin.close()
        proc.wait(30)
