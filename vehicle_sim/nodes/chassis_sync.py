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

The numbers depend only on what the controllers answer, never on when: the first answer of a
controller to a tick is its answer. A second one with other values (whenever it comes, before
or after the tick was applied) stops the run with an error naming the controller; a repeated
identical one (the same three doubles, bit for bit) is ignored with one warning. Two
publishers answering as one listed node (two processes of one name) are refused: before step 0
when both were there at the chassis' start (with a controller it does not host, step 0 waits
until the chassis has existed for ``DISCOVERY_SETTLE_S`` of :mod:`vehicle_sim.graph.domain`,
by when it has discovered every writer already there), else as soon as the answer reader
matches the second one.
"""

from __future__ import annotations

import struct
import time
from collections import Counter

from geometry_msgs.msg import Vector3Stamped
from rclpy.serialization import deserialize_message

from ..control.interface import CHANNELS, NOTHING, ControlOutput
from ..control.loop import answer_problem
from ..control.timing import merge, override
from ..errors import VehicleSimError
from ..graph import messages, topics
from ..graph.domain import DISCOVERY_SETTLE_S, UNKNOWN_NODE
from ..graph.qos import COMMAND_QOS, GRAPH_QOS, qos_mismatch
from ..physics.chassis import Commands
from .chassis_config import ChassisConfig
from .chassis_inputs import ChassisInputs, own_qos
from .lockstep import step_of_stamp

# Applied ticks whose answers are kept to compare a repeated answer with (10 s at 100 Hz).
KEPT_TICKS = 1000
RULE = 'the first answer to a tick is the answer; a second one with other values is refused'


class ControllerError(VehicleSimError):
    """A listed controller answered a tick with a value outside the command limits, answered
    a tick twice with different values, or two writers answer as one controller."""


NAMES_WAIT_S = 2.0  # [s] the longest a refusal waits for DDS to name the answer's writers


def _values(answer: ControlOutput) -> str:
    return f'({", ".join(repr(v) for v in answer)})'


def _identical(a: ControlOutput, b: ControlOutput) -> bool:
    """The same three doubles, bit for bit (NaN equal to NaN)."""
    return struct.pack('<3d', *a) == struct.pack('<3d', *b)


class SyncControllers:
    """ControlOutputs of the listed controllers, per tick; the commands in force at each step."""

    def __init__(self, inputs: ChassisInputs, config: ChassisConfig) -> None:
        self.inputs = inputs
        self.names = config.sync_controllers
        self.period, self.delay = config.control_period, config.control_delay
        self.dt_ns = config.dt_ns
        self.limits = config.limits
        # by tick: the first answer of each controller (applied ticks' kept for KEPT_TICKS)
        self.answers: dict[int, dict[str, ControlOutput]] = {}
        self.applied = -1  # the last tick whose answers are in force
        self.active: ControlOutput = NOTHING
        self.problem = ''  # the first refused answer: the run stops on it
        self.writers = -1  # the answer reader's matched publishers when last checked
        self.warned: set[tuple[str, str]] = set()
        self.created = time.monotonic()  # (just after the chassis' participant)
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
        if tick % self.period:
            self._warn(name, 'stale', f'from {name!r} for step {tick} (not a tick)')
            return
        first = self.answers.get(tick, {}).get(name)
        if first is None and tick <= self.applied:  # every listed one answered it: a repeat
            ago = (self.applied - tick) // self.period
            self._refuse(
                f'{self._answered(name, tick)} again, {ago} ticks after it was applied (the '
                f'answers of the last {KEPT_TICKS} ticks are kept to compare): {RULE}'
            )
        elif first is not None:
            if _identical(first, answer):
                self._warn(name, 'repeat', f'from {name!r} repeating its answer to a tick')
            else:
                self._refuse(
                    self._settled_writers_problem()
                    or f'{self._answered(name, tick)} twice with different values, '
                    f'{_values(first)} then {_values(answer)} ({", ".join(CHANNELS)}): {RULE}'
                )
        else:
            self._refuse(
                answer_problem(name, tick, self.dt_ns, answer, self.limits, via=topics.CMD_SYNC)
            )
            self.answers.setdefault(tick, {})[name] = answer

    def _answered(self, name: str, tick: int) -> str:
        t = tick * self.dt_ns / 1e9
        return f'controller {name!r} answered tick {tick} (t = {t:.9g} s) on {topics.CMD_SYNC}'

    def _refuse(self, problem: str) -> None:
        """Note a refused answer (the first one counts): the run stops on it when a step
        applies answers next."""
        if problem and not self.problem:
            self.problem = problem

    def writers_problem(self) -> tuple[str, bool]:
        """(why the answer topic's publishers are refused, '' if they are not; whether every
        publisher's node is known and each matched publisher is named): two publishers
        answering as one listed controller."""
        found = self.inputs.node.get_publishers_info_by_topic(topics.CMD_SYNC)
        count = Counter(i.node_name for i in found)
        for name in self.names:
            if count[name] > 1:
                return (
                    f'controller {name!r}: {count[name]} publishers on {topics.CMD_SYNC} '
                    f'answer as node {name!r} (two processes of that name?): two live writers '
                    'of one controller name are refused, their answers would mix by timing; '
                    'one publisher per controller',
                    True,
                )
        named = len(found) >= self.sub.get_publisher_count()
        return '', named and UNKNOWN_NODE not in count

    def _settled_writers_problem(self) -> str:
        """:meth:`writers_problem`'s text once DDS has named every matched publisher of the
        answer topic, or after :data:`NAMES_WAIT_S` (a node's name follows its endpoint, and a
        second writer's answer can come first): two runs then say the same of two writers."""
        deadline = time.monotonic() + NAMES_WAIT_S
        while True:
            problem, settled = self.writers_problem()
            if problem or settled or time.monotonic() >= deadline:
                return problem
            time.sleep(0.005)

    def settle(self, *, wait: bool) -> None:
        """Before step 0: if ``wait``, wait (handling messages) until the chassis has existed for
        ``DISCOVERY_SETTLE_S``, so it has discovered every writer of the answers that was
        there when it started; then ControllerError for two writers of one listed name. A run
        shorter than discovery would otherwise apply the answers of whichever writer it matched
        first, and two runs could differ (or one be refused and the other not)."""
        left = self.created + DISCOVERY_SETTLE_S - time.monotonic()
        if wait and left > 0.0:
            self.inputs.inbox.poll_until(lambda: False, left, quiet=True)
        problem = self._settled_writers_problem()
        if problem:
            raise ControllerError(problem)
        self.check_writers()

    def check_qos(self, name: str) -> None:
        """ControllerError if controller ``name``'s answer publisher or its odometry (or tick)
        subscription cannot match the chassis' QoS (a best-effort answer publisher, say): its
        answers, or the ticks, would never arrive, and the run would wait for them in vain."""
        node = self.inputs.node
        ours = own_qos(node, topics.CMD_SYNC, publisher=False) or COMMAND_QOS
        for info in node.get_publishers_info_by_topic(topics.CMD_SYNC):
            why = qos_mismatch(info.qos_profile, ours)
            if info.node_name == name and why:
                raise ControllerError(
                    f'controller {name!r} publishes on {topics.CMD_SYNC} with {why}: the '
                    "chassis' subscription is reliable, volatile (rclpy's default), so none of "
                    'its answers can arrive'
                )
        for topic in (topics.ODOMETRY, topics.CONTROL_TICK):
            offered = own_qos(node, topic, publisher=True) or GRAPH_QOS
            for info in node.get_subscriptions_info_by_topic(topic):
                why = qos_mismatch(offered, info.qos_profile)
                if info.node_name == name and why:
                    raise ControllerError(
                        f'controller {name!r} subscribes to {topic} with {why}: the chassis '
                        'publishes it reliable, transient local, so no tick can reach it'
                    )

    def check_writers(self) -> None:
        """ControllerError if two publishers answer as one listed controller; the graph is
        looked at only when the answer reader's count of matched publishers changed."""
        count = self.sub.get_publisher_count()
        if count != self.writers:
            problem, known = self.writers_problem()
            if problem:
                raise ControllerError(problem)
            if known:  # else look again next time: a node's name may follow its endpoint
                self.writers = count

    def _warn(self, name: str, kind: str, what: str) -> None:
        if (name, kind) not in self.warned:
            self.warned.add((name, kind))
            self.inputs.node.get_logger().warning(
                f'{topics.CMD_SYNC}: ignoring answers {what} (warned once)'
            )

    def commands(self, k: int, events: Commands) -> Commands:
        """Step k's commands from the events' ``events``: waits for a tick's answers first
        where step k applies them; ControllerError for a refused answer (or writer)."""
        if self.needs_answer(k):
            tick = k - self.delay
            self.inputs.inbox.drain(self.sub)
            self.check_writers()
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
            self.active = merge(got[n] for n in self.names)
            self.applied = tick
            self.answers.pop(tick - KEPT_TICKS * self.period, None)
        return override(events, self.active)

    def finish(self) -> None:
        """After the last step: ControllerError for a refused answer that came since the last
        tick was applied (a later one is not seen: the run is over)."""
        self.inputs.inbox.drain(self.sub)
        self.check_writers()
        if self.problem:
            raise ControllerError(self.problem)
