"""The chassis that records through a pipe to a recorder process of its own (``--recorder
piped``).

``vehicle-sim run --recorder piped`` starts this instead of a chassis and a recorder process.
At start-up it starts its recorder process (:mod:`.pipe_recorder`, the parameters of the file
``recorder_params`` names, as the hosted recorder's) with the read end of a pipe. Every
message it publishes on a recorded topic (``PIPED``: /clock, the tyre inputs, odometry,
acceleration, applied commands, markers, the player requests) and every one it receives (the
tyres' forces, the player's batches, the commands) it hands to a
:class:`~vehicle_sim.recorder.pipe.FrameWriter`; every ``FLUSH_EVERY`` steps they go to the
pipe in one ``os.write``. So no per-step topic the chassis publishes has a reader of the
recorder's, and the recorder's Python work (cutting frames, writing the MCAP) runs in another
process, on the other core, not on the chassis' GIL. The rest (the tyres' slips and wheel
states, the end of the run) the recorder reads from DDS. Flow control is the recorder's
progress, as for a recorder process (the chassis runs at most its window ahead of it); while
the chassis steps, its recorder process runs in the background (``SCHED_IDLE``, back in the
foreground when it lags and for good at the end: :mod:`.background`).

Stopping: as a recorder process: the end of the run finalizes the bag; SIGINT / SIGTERM stop
the chassis, which writes what it has and closes the pipe, and the recorder finalizes at the
end of the pipe; after SIGKILL of the chassis the pipe ends too (the recorder finalizes what
came). The recorder failing ends the run: the chassis exits 1 (2: the recorder did not start)
with its one ``error: recorder: ...`` line.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
from collections.abc import Callable, Sequence
from typing import Any

from vehicle_sim.errors import ParameterError
from vehicle_sim.graph import topics
from vehicle_sim.graph.process import LAUNCHER_PID_ENV
from vehicle_sim.nodes.chassis import ChassisNode
from vehicle_sim.nodes.chassis_inputs import HelperFailed
from vehicle_sim.nodes.lockstep import EXIT_BAD_PARAMS, EXIT_FAILED, run_node
from vehicle_sim.nodes.ros_params import declare
from vehicle_sim.recorder.background import RECORDER_NICE, Background
from vehicle_sim.recorder.hosted import FED, PARAM, tee
from vehicle_sim.recorder.pipe import FrameWriter, widen

# What goes through the pipe: what the chassis publishes (as hosted) and what it receives.
PIPED = (
    *FED,
    topics.PLAYER_REQUEST,
    topics.PLAYER_COMMAND,
    *(topics.tyre_force(w) for w in topics.WHEELS),
    *topics.COMMAND_TOPICS,
)
FLUSH_EVERY = 10  # steps per write to the pipe (< the chassis' recorder window)
EXIT_WAIT_S = 30.0  # wall time the chassis waits for its recorder process at exit
CHILD = 'vehicle_sim.recorder.pipe_recorder'


class RecorderProcess:
    """The chassis' recorder process: started on a new pipe, its failure watched on a thread.

    ``writer`` frames into the pipe; :meth:`problem` is the text of its error line once it
    exited with one ('' before); :meth:`close` ends the pipe and waits for it.
    """

    def __init__(self, params_file: str, namespace: str, command: Sequence[str] = ()) -> None:
        """Start ``command`` (default: ``python -m`` :mod:`.pipe_recorder`) with the pipes'
        options, ``--params params_file`` and ``--namespace namespace``."""
        read, write = os.pipe()
        status_read, status_write = os.pipe()
        self.pipe_bytes = widen(write)
        try:
            self.proc = subprocess.Popen(
                [*(command or (sys.executable, '-m', CHILD)), '--pipe', str(read),
                 '--status', str(status_write), '--params', params_file, '--namespace', namespace],
                pass_fds=(read, status_write),
                stdin=subprocess.DEVNULL,
                # its parent is this process: it gets SIGTERM when the chassis dies
                env={**os.environ, LAUNCHER_PID_ENV: str(os.getpid())},
            )  # fmt: skip
        except OSError:
            os.close(write)
            os.close(status_read)
            raise
        finally:
            os.close(read)
            os.close(status_write)
        self.writer = FrameWriter(write, PIPED)
        self._text = ''
        self.code: int | None = None
        self.exited = threading.Event()
        self._watcher = threading.Thread(
            target=self._watch, args=(status_read,), name='recorder-watch', daemon=True
        )
        self._watcher.start()

    def _watch(self, fd: int) -> None:
        """Read the status pipe to its end (the recorder exited), then reap the process."""
        with os.fdopen(fd, 'rb') as status:
            text = status.read().decode(errors='replace').strip()
        self.code = code = self.proc.wait()
        if code and not text:
            text = f'recorder: its process exited with code {code}'
        self._text = text if code else ''
        self.exited.set()

    def problem(self) -> str:
        """The text of the recorder's error line once it failed ('' before, or if it did not)."""
        return self._text if self.exited.is_set() else ''

    def flush(self) -> None:
        """Write what was framed; HelperFailed if the recorder is gone (its error, once it
        said it, within ``EXIT_WAIT_S``)."""
        try:
            self.writer.flush()
        except BrokenPipeError:
            self.exited.wait(EXIT_WAIT_S)
            raise HelperFailed(self.problem() or 'recorder: its process ended') from None

    def close(self) -> str:
        """End the pipe and wait for the recorder to finalize its bag and exit; the text of its
        failure ('' if none); safe twice."""
        self.writer.close()
        if not self.exited.wait(EXIT_WAIT_S):
            return f'recorder: did not finish within {EXIT_WAIT_S:g} s'
        return self._text


class PipedChassis(ChassisNode):
    """The chassis node feeding its recorder process through a pipe (:class:`RecorderProcess`)."""

    recorder: RecorderProcess | None = None
    background: Background | None = None  # the recorder's scheduling, once started
    _held: tuple[str, ...] = ()  # the chassis' error line, until the recorder process ended

    def _tap(self) -> Callable[[str, bytes], None] | None:
        """Start the recorder process; what the chassis receives goes to its pipe."""
        path = declare(self, {PARAM: ('', 'YAML file of the recorder parameters')})[PARAM]
        if not isinstance(path, str) or not path:
            raise ParameterError(f'parameter {PARAM}: required (a YAML file of recorder params)')
        self.recorder = recorder = RecorderProcess(path, self.get_namespace())
        return recorder.writer.put

    def __init__(self) -> None:
        super().__init__()
        recorder = self.recorder
        assert recorder is not None  # started by _tap
        holders: list[Any] = [self.outputs, self.inputs]
        if self.outputs.markers is not None:
            holders.append(self.outputs.markers)
        tee(holders, recorder.writer)
        self.inputs.wait = _failing_with(self.inputs.wait, recorder.problem)  # type: ignore[method-assign]
        recorder.flush()  # the topic names: the recorder process waits for them
        self.background = Background(recorder.proc.pid, self.window, nice=RECORDER_NICE)

    def _follow_recorder(self, k: int) -> None:
        """Every ``FLUSH_EVERY`` steps write the pipe; the recorder process in the background
        or not as its lag says (:mod:`.background`); then follow its progress."""
        if self.recorder is not None:
            if k % FLUSH_EVERY == 0:
                self.recorder.flush()
            if self.background is not None:
                self.background.follow(k, self.inputs.progress)
        super()._follow_recorder(k)

    def _flush_last(self) -> None:
        """The stepping is over: write the pipe, the recorder process back in the foreground."""
        if self.recorder is not None:
            self.recorder.flush()
        if self.background is not None:
            self.background.foreground()

    def _finish(self, last: int, wall0: float) -> int:
        """Write the pipe, then wait for the recorder and end the run."""
        self._flush_last()
        return super()._finish(last, wall0)

    def _diverged(self, k: int, bad: list[tuple[str, float]]) -> int:
        """Write what was published before step k to the pipe, then stop (the chassis')."""
        self._flush_last()
        return super()._diverged(k, bad)

    def _fail(self, message: str) -> int:
        """Hold the chassis' error line until the recorder process has ended (:meth:`run`):
        its log lines go to the stderr they share, and the line must stay the last."""
        self._held += (message,)
        return EXIT_FAILED

    def _say_held(self) -> None:
        for message in self._held:
            super()._fail(message)
        self._held = ()

    def run(self) -> int:
        """Step the run (:meth:`ChassisNode.run`); 1 (2: it never started) if the recording
        failed, with its error line. The recorder has finalized its bag (or failed) before the
        chassis' own error line, if any, is printed: that line stays the last of its stderr."""
        try:
            code = super().run()
        except HelperFailed:
            code = EXIT_FAILED
        except BaseException:
            self._stop_recorder(failed=True)
            self._say_held()
            raise
        problem = self._stop_recorder(failed=code != 0, say=False)
        self._say_held()
        if problem:
            print(f'error: {problem}', file=sys.stderr, flush=True)
            not_started = problem.startswith('recorder not started')
            return EXIT_BAD_PARAMS if not_started else EXIT_FAILED
        return code

    def _stop_recorder(self, *, failed: bool, say: bool = True) -> str:
        """End the pipe and wait for the recorder; its failure's text ('' if none, or said
        before), printed as an error line if ``say``. After a ``failed`` run first the sim time
        reached (the launcher fails a chassis whose sim time stands still)."""
        recorder, self.recorder = self.recorder, None
        if recorder is None:
            return ''
        if self.background is not None:  # finalizing the bag is never starved
            self.background.foreground()
        if failed and self.config.report_progress and self._at is not None:
            self._report(*self._at, last=True)
        problem = recorder.close()
        if problem and say:
            print(f'error: {problem}', file=sys.stderr, flush=True)
        return problem

    def destroy_node(self) -> None:
        """Stop the recorder (after a signal or a failure: it finalizes what came), then
        destroy the chassis."""
        self._stop_recorder(failed=True)
        super().destroy_node()


def _failing_with(wait: Callable[..., None], problem: Callable[[], str]) -> Callable[..., None]:
    """The chassis inputs' ``wait``, also ending when ``problem()`` says a failure of the
    recorder process, then raising HelperFailed with it (the chassis waits on the recorder's
    progress: a recorder that died would otherwise cost the whole timeout)."""

    def failing(done: Callable[[], bool], *args: Any, **kwargs: Any) -> None:
        wait(lambda: done() or bool(problem()), *args, **kwargs)
        if text := problem():
            raise HelperFailed(text)

    return failing


def main(args: list[str] | None = None) -> int:
    """Entry point: the chassis with its recorder behind a pipe (``-p recorder_params:=FILE``)."""
    return run_node('chassis', PipedChassis, args)


if __name__ == '__main__':
    sys.exit(main())
