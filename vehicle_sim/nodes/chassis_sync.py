"""The chassis' side of the synchronous-controller protocol (docs/guide/controllers.md).

Every step k with ``k % control_period == 0`` is a control tick. Each controller listed in
``sync_controllers`` answers it on ``/vehicle/cmd/sync`` (``geometry_msgs/Vector3Stamped``:
stamp t_k, ``frame_id`` its node name, x steer [rad], y drive torque [N m], z brake torque
[N m], NaN = not commanding that channel). The answer to tick k is applied from step
k + ``control_delay`` on, until the next tick's: the chassis waits for it when it begins that
step. Where an answer commands a channel it replaces the scenario's (or live) command; several
controllers are merged in their listed order, a later one's value winning.

The chassis publishes the outputs of the step before such a step (among them the odometry of
tick k when the delay is 1) before it waits, so a controller that answers on odometry t_k
never deadlocks it. A tick's odometry also goes out on ``/vehicle/odometry/control_tick`` at
that same point (the same bytes): a controller reading only the ticks is woken once per tick,
not every step. A listed controller must publish on ``/vehicle/cmd/sync`` and read either
topic before step 0. The answers wait in the reader's history until a step needs them (the
subscription does not wake the chassis' other waits): one arriving while the chassis waits for
the tyres' forces would otherwise interrupt that wait, twice a tick with two controllers.
"""

from __future__ import annotations

from geometry_msgs.msg import Vector3Stamped
from rclpy.serialization import deserialize_message

from ..control.interface import NOTHING, ControlOutput
from ..control.loop import answer_problem
from ..control.timing import merge, override
from ..errors import VehicleSimError
from ..graph import messages, topics
from ..graph.qos import COMMAND_QOS
from ..physics.chassis import Commands
from .chassis_config import ChassisConfig
from .chassis_inputs import ChassisInputs
from .lockstep import step_of_stamp


class ControllerError(VehicleSimError):
    """A listed controller answered a tick with a value outside the command limits."""


class SyncControllers:
    """ControlOutputs of the listed controllers, per tick; the commands in force at each step."""

    def __init__(self, inputs: ChassisInputs, config: ChassisConfig) -> None:
        self.inputs = inputs
        self.names = config.sync_controllers
        self.period, self.delay = config.control_period, config.control_delay
        self.dt_ns = config.dt_ns
        self.limits = config.limits
        self.answers: dict[int, dict[str, ControlOutput]] = {}
        self.applied = -1  # the last tick whose answers are in force
        self.active: ControlOutput = NOTHING
        self.problem = ''  # the first refused answer: the run stops on it
        self.warned: set[tuple[str, str]] = set()
        # A codec per listed name (its frame_id fixes the layout): an answer decodes in ~5 us
        # instead of rclpy's ~35 us, on the chassis' thread twice a tick.
        self.codecs = {name: messages.answer_codec(name) for name in self.names}
        # Answers are read when a step needs them, not as they come: each would otherwise wake
        # the chassis in the middle of its wait for the tyres' forces.
        self.sub = inputs.inbox.subscribe(
            Vector3Stamped, topics.CMD_SYNC, COMMAND_QOS, self._on_answer, wakes=False
        )

    def needs_answer(self, k: int) -> bool:
        """Whether step k applies a tick's answers (so waits for them)."""
        return k >= self.delay and (k - self.delay) % self.period == 0

    def peers(self) -> list[tuple[tuple[str, ...], str, bool]]:
        """(topics, node name, whether it publishes there) each controller must be matched on,
        on one topic of ``topics`` at least: its answers, and the odometry or the ticks."""
        odometry = (topics.ODOMETRY, topics.CONTROL_TICK)
        return [
            (on, name, publishes)
            for name in self.names
            for on, publishes in (((topics.CMD_SYNC,), True), (odometry, False))
        ]

    def _decode(self, data: bytes) -> tuple[str, int, ControlOutput]:
        """(node name, tick, answer) of an answer's bytes."""
        for name, codec in self.codecs.items():
            if (values := codec.decode_exact(data)) is not None:
                sec, nanosec, *answer = values
                return name, step_of_stamp(sec, nanosec, self.dt_ns), ControlOutput(*answer)
        msg = deserialize_message(data, Vector3Stamped)  # not a listed controller's
        stamp, vector = msg.header.stamp, msg.vector
        tick = step_of_stamp(stamp.sec, stamp.nanosec, self.dt_ns)
        return msg.header.frame_id, tick, ControlOutput(vector.x, vector.y, vector.z)

    def _on_answer(self, data: bytes) -> None:
        name, tick, answer = self._decode(data)
        if name not in self.names:
            self._warn(name, 'unlisted', f'from {name!r}, not in sync_controllers')
            return
        if tick % self.period or tick <= self.applied:
            why = 'not a tick' if tick % self.period else 'a tick already applied'
            self._warn(name, 'stale', f'from {name!r} for step {tick} ({why})')
            return
        if not self.problem:
            self.problem = answer_problem(
                name, tick, self.dt_ns, answer, self.limits, via=topics.CMD_SYNC
            )
        self.answers.setdefault(tick, {})[name] = answer

    def _warn(self, name: str, kind: str, what: str) -> None:
        if (name, kind) not in self.warned:
            self.warned.add((name, kind))
            self.inputs.node.get_logger().warning(
                f'{topics.CMD_SYNC}: ignoring answers {what} (warned once)'
            )

    def commands(self, k: int, events: Commands) -> Commands:
        """Step k's commands from the events' ``events``: waits for a tick's answers first
        where step k applies them; ControllerError for a refused answer."""
        if self.needs_answer(k):
            tick = k - self.delay
            self.inputs.inbox.drain(self.sub)
            got = self.answers.setdefault(tick, {})
            for name in self.names:

                def answered(name: str = name) -> bool:
                    return name in got or bool(self.problem)

                self.inputs.wait(
                    answered,
                    f'answer to tick {tick} (t = {tick * self.dt_ns / 1e9:.9g} s)',
                    topics.CMD_SYNC,
                    name,
                    first=tick == 0,
                    quiet=True,
                )
                if self.problem:
                    raise ControllerError(self.problem)
            got = self.answers.pop(tick)
            self.active = merge(got[n] for n in self.names)
            self.applied = tick
        return override(events, self.active)
