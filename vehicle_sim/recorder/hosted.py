"""The recorder hosted in the chassis' process: the chassis with a recorder node on a thread.

``vehicle-sim run`` (``--recorder hosted``, the default) starts this instead of a chassis and
a recorder process: the same :class:`~vehicle_sim.recorder.node.Recorder` (same topics, log
times, gaps, echo counts, flow control and bag), created in the chassis' process with the
parameters of the file ``recorder_params`` names and run on a thread of its own. What the
chassis publishes every step (``FED``) it also hands to the recorder (:mod:`.feed`), so those
topics have no reader of the recorder's and publishing them costs no delivery; the topics of
the other processes (tyres, player, the command echoes) are read from DDS as by the recorder
process. The chassis steps on its thread and follows the recorder's progress as before; the
recorder's work runs while the chassis waits for its tyres.

Stopping: at the end of the run the recorder finalizes the bag and reports it closed, as a
process does; on SIGINT / SIGTERM it finalizes what it took; after SIGKILL the bag is
recoverable as a recorder process's (``vehicle-sim bag recover``). A failure to write ends
the recording and the chassis exits 1 with one ``error: recorder: ...`` line.
"""

from __future__ import annotations

import sys
import threading
from pathlib import Path
from typing import Any, Protocol

from rclpy.logging import LoggingSeverity
from rclpy.parameter import Parameter

from vehicle_sim.errors import BagError, ParameterError
from vehicle_sim.graph import topics
from vehicle_sim.nodes.chassis import ChassisNode
from vehicle_sim.nodes.lockstep import EXIT_FAILED, run_node
from vehicle_sim.nodes.ros_params import declare
from vehicle_sim.nodes.signals import signalled
from vehicle_sim.recorder.node import Recorder
from vehicle_sim.yaml_file import read_yaml

PARAM = 'recorder_params'
# What the chassis publishes every step (and the markers): handed to the recorder, not read.
FED = (
    topics.CLOCK,
    topics.TYRE_INPUTS,
    topics.ODOMETRY,
    topics.ACCELERATION,
    topics.CMD_APPLIED,
    topics.MARKERS,
)
JOIN_TIMEOUT_S = 30.0  # wall time the chassis waits for the recorder thread at exit


def recorder_parameters(path: str) -> list[Parameter]:
    """The hosted recorder's parameters from the flat YAML mapping in file ``path``."""
    values = read_yaml(Path(path), ParameterError, f'parameter {PARAM}: recorder parameters')
    if not isinstance(values, dict):
        raise ParameterError(f'parameter {PARAM} = {path!r}: not a mapping of parameters')
    return [Parameter(str(name), value=value) for name, value in values.items()]


class HostedRecorder:
    """Runs a recorder node (:class:`Recorder`, or what acts like one) on a thread until the
    end of its run or :meth:`stop`; then closes its bag (and, after the run's end, destroys
    it: the chassis waits for its progress publisher to go)."""

    def __init__(self, node: Any) -> None:
        self.node = node
        self.error: BaseException | None = None
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._destroyed = False
        self._reported = False
        self._thread = threading.Thread(target=self._run, name='recorder', daemon=True)
        self._thread.start()

    def _should_stop(self) -> bool:
        return self._stop.is_set() or signalled()

    def _run(self) -> None:
        node = self.node
        try:
            node.run(self._should_stop, main_thread=False)
        except BagError as err:
            self.error = err
        except Exception as err:  # a shutdown of the context ends the recording
            if node.context.ok():
                self.error = err
        finally:
            try:
                node.close()
            except Exception as err:  # the first failure counts
                self.error = self.error or err
            if node.ended and self.error is None:
                self.destroy()

    def stopping(self) -> bool:
        """:meth:`stop` was called."""
        return self._stop.is_set()

    def stop(self) -> str:
        """Stop the recording (it writes what it has and finalizes the bag) and wait for it;
        the failure that ended it as text, once ('' if none, or said before); safe twice."""
        self._stop.set()
        self._thread.join(JOIN_TIMEOUT_S)
        if self._reported:
            return ''
        self._reported = True
        if self._thread.is_alive():
            return f'recorder: did not finish within {JOIN_TIMEOUT_S:g} s'
        if self.error is not None:
            return f'recorder: {self.error}'
        return ''

    def destroy(self) -> None:
        """Destroy the recorder node (after it closed its bag); safe twice, from any thread."""
        with self._lock:
            if not self._destroyed:
                self._destroyed = True
                self.node.destroy_node()


class Tee:
    """A publisher that also hands each message it publishes to ``put(topic, data)``."""

    def __init__(self, publisher: Any, put: Any) -> None:
        self._publisher, self._put = publisher, put
        self._topic = publisher.topic_name

    def publish(self, data: bytes) -> None:
        """Publish the serialized ``data``, then hand it on."""
        self._publisher.publish(data)
        self._put(self._topic, data)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._publisher, name)


class Sink(Protocol):
    """What teed publishers hand their messages to (a :class:`~vehicle_sim.recorder.feed.Feed`,
    a :class:`~vehicle_sim.recorder.pipe.FrameWriter`)."""

    topics: frozenset[str]

    def put(self, topic: str, data: bytes) -> None:
        """Take one serialized message of ``topic`` (one of ``topics``)."""


def tee(holders: list[Any], feed: Sink) -> list[str]:
    """Make the publishers (attributes of ``holders``) of the fed topics hand their messages to
    ``feed`` too; the topics teed."""
    teed = []
    for holder in holders:
        for name, value in list(vars(holder).items()):
            topic = getattr(value, 'topic_name', None)
            if topic in feed.topics:
                setattr(holder, name, Tee(value, feed.put))
                teed.append(topic)
    return teed


class RecordingChassis(ChassisNode):
    """The chassis node hosting the run's recorder (:class:`HostedRecorder`)."""

    def __init__(self) -> None:
        super().__init__()
        path = declare(self, {PARAM: ('', 'YAML file of the hosted recorder parameters')})[PARAM]
        if not isinstance(path, str) or not path:
            raise ParameterError(f'parameter {PARAM}: required (a YAML file of recorder params)')
        self.recorder: HostedRecorder | None = None
        # Not the chassis' command line: its `-r __node:=chassis` would rename this node.
        node = Recorder(
            context=self.context,
            parameter_overrides=recorder_parameters(path),
            namespace=self.get_namespace(),
            use_global_arguments=False,
            fed=FED,
        )
        markers = self.outputs.markers
        tee([self.outputs] + ([markers] if markers is not None else []), node.feed)
        self.recorder = HostedRecorder(node)

    def run(self) -> int:
        """Step the run (:meth:`ChassisNode.run`); 1 if the recording failed."""
        code = super().run()
        if code:
            self._failed()
        return self._stop_recorder() or code

    def _failed(self) -> None:
        """Before the bag of a failed or stopped run is finalized: print the sim time reached
        (the launcher fails a chassis whose sim time stands still, and finalizing takes a while
        on a loaded machine), and let the recorder log only warnings from here (the chassis'
        ``error:`` line stays the last line of its stderr, as the launcher reports it)."""
        if self.config.report_progress and self._at is not None:
            self._report(*self._at, last=True)
        if self.recorder is not None:
            self.recorder.node.get_logger().set_level(LoggingSeverity.WARN)

    def _stop_recorder(self) -> int:
        """Stop the recorder; 1 after printing its failure, if any."""
        problem = self.recorder.stop() if self.recorder is not None else ''
        if problem:
            print(f'error: {problem}', file=sys.stderr, flush=True)
            return EXIT_FAILED
        return 0

    def destroy_node(self) -> None:
        """Stop the recorder (finalizing the bag), then destroy it and the chassis."""
        if self.recorder is not None:
            if not self.recorder.stopping():  # a failed or stopped run
                self._failed()
            self._stop_recorder()
            self.recorder.destroy()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point: the chassis with its recorder hosted (``-p recorder_params:=FILE``)."""
    return run_node('chassis', RecordingChassis, args)


if __name__ == '__main__':
    sys.exit(main())
