"""The running node processes: started, watched, their logs echoed, stopped without a trace."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, TextIO

from ..errors import LaunchError as LaunchError
from ..graph.process import LAUNCHER_PID_ENV
from ..nodes.live_status import Progress
from .nodes import NodeSpec, command_line

# Seconds a node that ignored SIGINT gets to print its stacks (SIGUSR1) before SIGTERM.
STACK_DUMP_WAIT_S = 1.0

# Node stderr lines echoed to the launcher's stderr: rcutils' warning and worse, `warning:`
# lines and Python tracebacks (from their first line to the exception line); `error:` lines are
# held back (below).
_ECHOED = re.compile(r'\[(WARN|ERROR|FATAL)\]|(error|warning): |Traceback \(most recent call')
# A node's own one-line failure report, printed as it exits non-zero: the launcher reports it
# (failure), so the echo holds it back.
_ERROR = 'error: '
# Terminal colour codes (Fast DDS colours its log lines): not for an error message.
_ANSI = re.compile(r'\x1b\[[0-9;]*[A-Za-z]')
TAIL_LINES, DUMP_TAIL_LINES = 15, 60  # a failure's tail per stream; with a stack dump


class Graph:
    """The running processes; a context manager that always leaves no process behind.

    ``echo``: where the nodes' warnings and errors are echoed (None: nowhere).
    """

    def __init__(
        self,
        nodes: Sequence[NodeSpec],
        env: Mapping[str, str],
        log_dir: Path,
        echo: TextIO | None = None,
    ) -> None:
        self.nodes = list(nodes)
        self.env = dict(env)
        self.log_dir = log_dir
        self.echo = echo
        self.procs: dict[str, subprocess.Popen[bytes]] = {}
        self._logs: dict[str, Any] = {}
        self._echoed: dict[str, int] = {}  # name -> offset of its stderr echoed
        self._traceback: dict[str, list[str]] = {}  # name -> the traceback it is printing
        self._held: dict[str, list[str]] = {}  # `error:` lines echoed only if not reported
        self._reported: set[str] = set()  # nodes whose failure (and error line) was reported
        self.progress_step = -1
        self.escalated: set[str] = set()
        self._closed = False

    def __enter__(self) -> Graph:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:
        """Start every node in its own session, its stdout and stderr into ``log_dir``."""
        env = {**self.env, LAUNCHER_PID_ENV: str(os.getpid())}
        for node in self.nodes:
            err = (self.log_dir / f'{node.name}.stderr').open('wb')
            out = (self.log_dir / f'{node.name}.stdout').open('wb')
            self._logs[node.name] = (out, err)
            self.procs[node.name] = subprocess.Popen(
                command_line(node),
                env=env,
                stdout=out,
                stderr=err,
                stdin=subprocess.DEVNULL,
                start_new_session=True,
            )

    def echo_logs(self) -> None:
        """Echo the nodes' new warning and error lines to ``echo``, as ``<node>: <line>``."""
        if self.echo is None:
            return
        for name in self.procs:
            offset = self._echoed.get(name, 0)
            try:
                with (self.log_dir / f'{name}.stderr').open('rb') as fh:
                    fh.seek(offset)
                    data = fh.read()
            except OSError:
                continue
            end = data.rfind(b'\n') + 1  # whole lines only; the rest comes with the next call
            self._echoed[name] = offset + end
            lines = self._echoed_lines(name, data[:end].decode(errors='replace').splitlines())
            if lines:
                try:
                    print('\n'.join(lines), file=self.echo, flush=True)
                except OSError:  # the terminal went away (SIGHUP): the log files keep it all
                    self.echo = None
                    return

    def _echoed_lines(self, name: str, new: list[str]) -> list[str]:
        """What of node ``name``'s ``new`` stderr lines to echo: warnings and errors, and
        tracebacks whole, once their exception line came, unless it is ``KeyboardInterrupt``
        (a node the launcher stopped while it was still importing); its own ``error:`` line is
        held back for :meth:`close` (its failure reports it)."""
        lines = []
        for raw in new:
            line = f'{name}: {raw}'
            traceback = self._traceback.get(name)
            if traceback is not None:
                traceback.append(line)
                if not (raw.startswith(' ') and raw.strip()):  # the exception line ends it
                    del self._traceback[name]
                    lines += traceback if raw.strip() != 'KeyboardInterrupt' else []
            elif raw.startswith('Traceback (most recent call'):
                self._traceback[name] = [line]
            elif raw.startswith(_ERROR):
                self._held.setdefault(name, []).append(line)
            elif _ECHOED.match(raw):
                lines.append(line)
        return lines

    def log_tail(self, name: str, stream: str, lines: int = TAIL_LINES) -> list[str]:
        """The last non-blank lines of a node's log, colour codes removed, the chassis'
        ``progress`` reports left out.

        Args:
            name: The node.
            stream: ``stdout`` or ``stderr``.
            lines: How many lines at most.

        Returns:
            The lines ([] if the log is unreadable)."""
        try:
            text = (self.log_dir / f'{name}.{stream}').read_text(errors='replace')
        except OSError:
            return []
        kept = [
            line
            for raw in text.splitlines()
            if (line := _ANSI.sub('', raw).rstrip()) and Progress.parse(line) is None
        ]
        return kept[-lines:]

    def failure(self, name: str, code: int) -> LaunchError:
        """The LaunchError of node ``name`` that exited with ``code``: its own ``error:`` line
        if it printed one, else the last lines of its log, whichever stream they went to."""
        self._reported.add(name)
        # A node that hung has its stack dump (SIGUSR1) at the end of its stderr.
        err = self.log_tail(
            name, 'stderr', DUMP_TAIL_LINES if name in self.escalated else TAIL_LINES
        )
        head = f'node {name!r} exited with code {code}' + (
            ' after ignoring SIGINT' if name in self.escalated else ''
        )
        reports = [i for i, line in enumerate(err) if line.startswith(_ERROR)]
        if reports:
            cause, after = err[reports[-1]][len(_ERROR) :], err[reports[-1] + 1 :]
            then = f'; then on its stderr:\n{_indented(after)}' if after else ''
            return LaunchError(f'{head}: {cause}{then}', name, code)
        tails = [(stream, self.log_tail(name, stream)) for stream in ('stderr', 'stdout')]
        told = [
            f'last lines of its {stream}:\n{_indented(tail)}' for stream, tail in tails if tail
        ]
        text = '; '.join(told) if told else 'no output on its stderr or stdout'
        return LaunchError(f'{head}; {text}' if told else f'{head} ({text})', name, code)

    def wait(
        self,
        main: str = 'chassis',
        poll_s: float = 0.1,
        on_tick: Callable[[], None] | None = None,
        stop: Callable[[], bool] | None = None,
    ) -> None:
        """Wait for ``main`` to exit 0; any node exiting non-zero first is a LaunchError.

        Args:
            main: The node whose exit ends the wait.
            poll_s: Poll period [s].
            on_tick: Called every poll (e.g. a progress bar).
            stop: Ends the wait early when it returns True.

        Raises:
            LaunchError: A node exited non-zero first."""
        while True:
            for name, proc in self.procs.items():
                code = proc.poll()
                if code is None:
                    continue
                if code != 0:
                    raise self.failure(name, code)
                if name == main:
                    return
            if stop is not None and stop():
                return
            self.echo_logs()
            if on_tick is not None:
                on_tick()
            # Child exits are rare events; waiting on the main process bounds the latency.
            try:
                self.procs[main].wait(poll_s)
            except subprocess.TimeoutExpired:
                pass

    def stop(self, names: Sequence[str] | None = None, grace_s: float = 10.0) -> dict[str, int]:
        """SIGINT, wait, then SIGTERM, then SIGKILL; returns the exit codes.

        Each signal comes with a SIGCONT, so that a stopped node gets it too. A node still
        running after the SIGINT grace first gets SIGUSR1, on which every node
        prints its threads' stacks to stderr, so that its stderr tail shows where it hung; the
        names of such nodes are kept in ``escalated``.
        """
        targets = [n for n in (names or list(self.procs)) if n in self.procs]
        for sig, wait_s in (
            (signal.SIGINT, grace_s),
            (signal.SIGUSR1, STACK_DUMP_WAIT_S),
            (signal.SIGTERM, 3.0),
            (signal.SIGKILL, 3.0),
        ):
            alive = [n for n in targets if self.procs[n].poll() is None]
            if not alive:
                break
            if sig == signal.SIGUSR1:
                self.escalated.update(alive)
            for n in alive:
                try:
                    os.killpg(self.procs[n].pid, sig)
                    # A stopped node (SIGSTOP) acts on the signal only once continued.
                    os.killpg(self.procs[n].pid, signal.SIGCONT)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait_s
            for n in alive:
                try:
                    self.procs[n].wait(max(deadline - time.monotonic(), 0.01))
                except subprocess.TimeoutExpired:
                    pass
        self.echo_logs()
        return {n: self.procs[n].returncode for n in targets}

    def close(self) -> None:
        """Stop every node, echo the ``error:`` lines of those whose failure was not reported
        (a node failing while stopped after another's failure) and close the log files; safe
        to call twice."""
        if self._closed:
            return
        self._closed = True
        self.stop()
        unreported = [
            line for n, held in self._held.items() if n not in self._reported for line in held
        ]
        if unreported and self.echo is not None:
            with contextlib.suppress(OSError):
                print('\n'.join(unreported), file=self.echo, flush=True)
        for out, err in self._logs.values():
            out.close()
            err.close()


def _indented(lines: Sequence[str]) -> str:
    """``lines`` indented by four spaces, one per line (a log tail in an error message)."""
    return '\n'.join('    ' + line for line in lines)
