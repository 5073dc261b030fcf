"""The piped recorder process in the background while its chassis steps (Linux scheduling).

In lockstep the chassis steps alone while both tyres wait, and the two tyres step at once
while the chassis waits: a recorder that holds a core when a lockstep thread wakes delays the
step, even at nice 19. So while the chassis steps, its recorder process (every thread) runs
``SCHED_IDLE``: it gets only a core nothing else wants. It falls behind only on a busy machine:
the chassis puts it back to ``SCHED_OTHER`` (its nice 19 kept) before it would have to wait for
the recorder (``BEHIND`` of its window), and to the background again once it caught up
(``CAUGHT_UP``); and for good once the run ends, is stopped or fails, so that finalizing the
bag is never starved (a ``SCHED_IDLE`` process gets almost no CPU beside other users' work).

A process may lower its child's scheduling, but an unprivileged one may raise a thread back from
``SCHED_IDLE`` only within its ``RLIMIT_NICE``: without that (and not root) the recorder stays
at nice 19 throughout (:func:`can_restore`).
"""

from __future__ import annotations

import contextlib
import os

RECORDER_NICE = 19  # the recorder process's nice value (:mod:`.pipe_recorder`)
BEHIND = 0.75  # of the window: the recorder back in the foreground beyond this lag [steps]
CAUGHT_UP = 0.25  # of the window: back in the background within this lag [steps]


def can_restore(nice: int) -> bool:
    """Whether this process may raise a thread at ``nice`` from ``SCHED_IDLE`` back to
    ``SCHED_OTHER`` (root, or an ``RLIMIT_NICE`` that allows that nice value)."""
    if not hasattr(os, 'SCHED_IDLE'):
        return False
    if os.geteuid() == 0:
        return True
    import resource

    soft, _ = resource.getrlimit(resource.RLIMIT_NICE)
    return soft == resource.RLIM_INFINITY or soft >= 20 - nice


def set_idle(pid: int, *, idle: bool) -> bool:
    """Schedule every thread of process ``pid`` ``SCHED_IDLE`` (else ``SCHED_OTHER``, its nice
    value kept); False if refused or the process is gone (a thread that ended meanwhile is
    skipped)."""
    policy = os.SCHED_IDLE if idle else os.SCHED_OTHER
    param = os.sched_param(0)
    try:
        tids = [int(t) for t in os.listdir(f'/proc/{pid}/task')]
    except OSError:
        return False
    done = False
    for tid in tids:
        with contextlib.suppress(ProcessLookupError):
            try:
                os.sched_setscheduler(tid, policy, param)
            except PermissionError:
                return False
            done = True
    return done


def leave_background() -> bool:
    """This process back to ``SCHED_OTHER`` (every thread) if it is ``SCHED_IDLE``: the
    recorder process at the end of its pipe or a signal, whose chassis may have died (killed)
    before it could do that, so that finalizing the bag is never starved; whether it was
    idle."""
    if not hasattr(os, 'SCHED_IDLE') or os.sched_getscheduler(0) != os.SCHED_IDLE:
        return False
    set_idle(os.getpid(), idle=False)
    return True


class Background:
    """The recorder process ``pid`` in the background while a chassis steps ``window`` steps
    at most ahead of it; does nothing unless ``enabled`` (and :func:`can_restore`)."""

    def __init__(self, pid: int, window: int, *, nice: int, enabled: bool = True) -> None:
        self._pid = pid
        self._behind = max(1, round(BEHIND * window))
        self._caught_up = round(CAUGHT_UP * window)
        self.usable = enabled and window > 0 and can_restore(nice)
        self.idle = False
        self.switches = 0  # changes of the recorder's scheduling made

    def follow(self, k: int, progress: int) -> None:
        """At step ``k`` with the recorder's progress at step ``progress``: background or
        foreground as its lag says."""
        if not self.usable:
            return
        lag = k - progress
        if self.idle and lag > self._behind:
            self._set(idle=False)
        elif not self.idle and lag <= self._caught_up:
            self._set(idle=True)

    def foreground(self) -> None:
        """Back to ``SCHED_OTHER`` for good (the run ended, stopped or failed); safe twice."""
        if self.idle:
            self._set(idle=False)
        self.usable = False

    def _set(self, *, idle: bool) -> None:
        if set_idle(self._pid, idle=idle):
            self.idle = idle
            self.switches += 1
        else:  # refused, or the process is gone: no further change
            self.usable = False
