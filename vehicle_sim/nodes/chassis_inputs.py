"""What the chassis node waits for: tyre forces, commands and the recorder's progress.

:class:`ChassisInputs` owns the node's raw subscriptions (one :class:`RawInbox`) and what they
delivered; its ``wait_*`` methods block until a step's input is there or raise TimeoutError
naming the node and topic. A further per-step input (an answer the step needs before it may be
taken) is one more subscription here and one more ``wait_*`` method the step loop calls.
"""

from __future__ import annotations

from collections.abc import Callable

from geometry_msgs.msg import WrenchStamped
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, Float64MultiArray

from ..control.interface import stamp_of_step
from ..errors import VehicleSimError
from ..graph import messages, topics
from ..graph.qos import COMMAND_READER_QOS, ECHO_QOS, GRAPH_QOS, qos_mismatch
from ..physics.chassis import Commands
from ..physics.tyre_types import TyreForces
from .chassis_config import ChassisConfig
from .lockstep import RawInbox, Throttle, step_of_stamp


class HelperFailed(VehicleSimError):
    """A helper process of the chassis (its recorder) failed; the text of its error line."""


def own_qos(node: Node, topic: str, *, publisher: bool) -> QoSProfile | None:
    """The QoS of ``node``'s publisher (or subscription) on ``topic`` as the graph has it (None:
    it has none): compared with another endpoint's from the graph, both went through the same
    conversion (the profile given to rclpy says "default" where the graph says "infinite" for
    deadline and lease duration, which rcl's check then takes for a mismatch).

    Args:
        node: The node.
        topic: The topic.
        publisher: The publisher (else the subscription).

    Returns:
        Its QoS, None if it has no such endpoint."""
    info = node.get_publishers_info_by_topic if publisher else node.get_subscriptions_info_by_topic
    name, namespace = node.get_name(), node.get_namespace()
    return next(
        (
            i.qos_profile
            for i in info(topic)
            if i.node_name == name and i.node_namespace == namespace
        ),
        None,
    )


class ChassisInputs:
    """The chassis' inbound side: subscriptions, the latest of each input, waiting for one."""

    def __init__(
        self, node: Node, config: ChassisConfig, tap: Callable[[str, bytes], None] | None = None
    ) -> None:
        self.node = node
        self.config = config
        # tap(topic, data): also gets every message received (a recorder fed by the chassis)
        self._tap = tap
        self.run_id = config.run_id
        self.dt_ns = config.dt_ns
        self.limits = config.limits
        q = GRAPH_QOS
        self.c_clock = messages.clock_codec()
        self.c_force = {w: messages.wrench_codec(f'{w}_wheel') for w in topics.WHEELS}
        self.c_batch = messages.command_batch_codec(self.run_id)
        self.c_progress = messages.progress_codec(self.run_id)
        self.runs = messages.RunFilter(node.get_logger(), self.run_id)
        self.c_float = messages.float64_codec()

        self.inbox = RawInbox(node)
        self.forces: dict[str, tuple[int, TyreForces]] = {}
        for wheel in topics.WHEELS:
            topic = topics.tyre_force(wheel)
            self.inbox.subscribe(
                WrenchStamped, topic, q, self._tapped(topic, self._force_handler(wheel))
            )
        self.player_cmds: dict[int, Commands] = {}
        self.requested = -1  # first step of the last batch asked for
        self.known_until = -1  # last step whose commands arrived
        if config.use_player:
            self.pub_request = node.create_publisher(Clock, topics.PLAYER_REQUEST, q)
            on_player = self._tapped(topics.PLAYER_COMMAND, self._on_player)
            self.inbox.subscribe(Float64MultiArray, topics.PLAYER_COMMAND, q, on_player)
        self.progress = -1
        self.recorder_ready = False
        self.recorder_closed = False
        if config.window:
            self.inbox.subscribe(Float64MultiArray, topics.RECORDER_PROGRESS, q, self._on_progress)
        self.live = Commands()
        self.throttle = Throttle(1.0)
        self.echoed = dict.fromkeys(topics.COMMAND_TOPICS, 0)  # commands received (and echoed)
        self.pub_received = {
            t: node.create_publisher(Float64, topics.received_command(t), ECHO_QOS)
            for t in topics.COMMAND_TOPICS
        }
        for topic, field in (
            (topics.CMD_STEERING, 'steering_angle'),
            (topics.CMD_DRIVE, 'drive_torque'),
            (topics.CMD_BRAKE, 'brake_torque'),
        ):
            handler = self._tapped(topic, self._command_handler(topic, field))
            self.inbox.subscribe(Float64, topic, COMMAND_READER_QOS, handler)

    # -- inbound ------------------------------------------------------------------------------
    def _tapped(self, topic: str, handler: Callable[[bytes], None]) -> Callable[[bytes], None]:
        """``handler``, after handing each message of ``topic`` to the tap (if any)."""
        tap = self._tap
        if tap is None:
            return handler

        def handle(data: bytes) -> None:
            tap(topic, data)
            handler(data)

        return handle

    def _force_handler(self, wheel: str) -> Callable[[bytes], None]:
        codec = self.c_force[wheel]

        def handle(data: bytes) -> None:
            sec, nsec, fx, fy, fz, mz = codec.decode(data)
            k = step_of_stamp(sec, nsec, self.dt_ns)
            if k < self.forces.get(wheel, (-1,))[0]:
                return  # a stale answer (another graph's tyre): never used
            self.forces[wheel] = (k, TyreForces(fx, fy, mz, 0.0, 0.0, 0.0))

        return handle

    def _on_player(self, data: bytes) -> None:
        values = self.runs.decode(self.c_batch, topics.PLAYER_COMMAND, data)
        if values is None:
            return
        k0, n = int(values[0]), int(values[1])
        for i in range(n):
            j = 2 + 3 * i
            self.player_cmds[k0 + i] = Commands(values[j], values[j + 1], values[j + 2])
        self.known_until = max(self.known_until, k0 + n - 1)

    def _on_progress(self, data: bytes) -> None:
        values = self.runs.decode(self.c_progress, topics.RECORDER_PROGRESS, data)
        if values is None:
            return
        (ns,) = values
        self.recorder_ready = True
        if ns == messages.RECORDER_CLOSED:
            self.recorder_closed = True
        elif ns >= 0:
            self.progress = max(self.progress, step_of_stamp(0, int(ns), self.dt_ns))

    def _command_handler(self, topic: str, field: str) -> Callable[[bytes], None]:
        received = self.pub_received[topic]

        def handle(data: bytes) -> None:
            received.publish(data)  # for the recorder, valid or not
            self.echoed[topic] += 1
            (value,) = self.c_float.decode(data)
            problem = self.limits.problem(field, value)
            if problem:
                if self.throttle.ready(topic):
                    self.node.get_logger().warning(
                        f'{topic}: rejected {value!r} ({problem}); keeping '
                        f'{getattr(self.live, field)!r}'
                    )
                return
            self.live = self.live._replace(**{field: float(value)})

        return handle

    def echoes_acked(self, timeout_s: float) -> bool:
        """Wait until every reader (the recorder) acknowledged every command echoed so far."""
        limit = Duration(seconds=timeout_s)
        return all([pub.wait_for_all_acked(limit) for pub in self.pub_received.values()])

    # -- waiting ------------------------------------------------------------------------------
    def wait(
        self,
        done: Callable[[], bool],
        what: str,
        topic: str | tuple[str, ...],
        node_name: str,
        *,
        first: bool,
        quiet: bool = False,
        subscription: bool = False,
    ) -> None:
        """Handle messages until ``done()``; TimeoutError naming ``node_name`` and ``topic``
        (the topics, if several would do) after ``timeout`` (``startup_timeout`` if
        ``first``). ``quiet``: also on the subscriptions that do not wake (``RawInbox``).
        ``subscription``: what is awaited is a subscription of ``node_name`` (the error names
        the nodes subscribed there, not the publishers).

        Args:
            done: The condition waited for.
            what: What is awaited, named in the error.
            topic: The topic (or topics) it comes on.
            node_name: The node that sends it.
            first: Whether this is the run's first wait (the start-up timeout).
            quiet: Also wait on the subscriptions that do not wake.
            subscription: Whether a subscription of ``node_name`` is awaited.

        Raises:
            TimeoutError: ``done()`` stayed false for the timeout."""
        limit = self.config.startup_timeout if first else self.config.timeout
        if not self.inbox.poll_until(done, limit, quiet=quiet):
            on = (topic,) if isinstance(topic, str) else topic
            topic = ' or '.join(on)
            if subscription:
                get = self.node.get_subscriptions_info_by_topic
                there = sorted({i.node_name for t in on for i in get(t)})
                state = f'subscribed there: {", ".join(there) or "no node"}'
            else:
                state = self._publishers_state(on)
            raise TimeoutError(
                f'no {what} from node {node_name!r} on {topic} within {limit:g} s ({state})'
            )

    def _publishers_state(self, on: tuple[str, ...]) -> str:
        """What the publishers on the topics ``on`` are doing, for a timeout's message."""
        found = [(t, i) for t in on for i in self.node.get_publishers_info_by_topic(t)]
        refused = []
        for t, info in found:
            ours = own_qos(self.node, t, publisher=False)
            why = '' if ours is None else qos_mismatch(info.qos_profile, ours)
            if why:
                refused.append(f'node {info.node_name!r} publishes on {t} with {why}')
        if refused:
            return f'{"; ".join(refused)}: nothing it publishes can arrive'
        if found:
            matched = ', '.join(i.node_name for _, i in found)
            return f'still matched to {matched}: hung, or died before DDS noticed'
        return 'no publisher left on the topic'

    def wait_forces(self, k: int) -> tuple[tuple[int, TyreForces], tuple[int, TyreForces]]:
        """Wait until both tyres answered step ``k`` (or later); their latest (step, forces)."""
        for wheel in topics.WHEELS:
            self._wait_force(wheel, k)
        return self.forces['front'], self.forces['rear']

    def _wait_force(self, wheel: str, k: int) -> None:
        """Wait until tyre ``wheel`` answered step ``k`` (or later)."""
        forces = self.forces
        self.wait(
            lambda: forces.get(wheel, (-1,))[0] >= k,
            f'step-{k} force',
            topics.tyre_force(wheel),
            f'{wheel}_tyre',
            first=k == 0,
        )

    def wait_commands(self, k: int) -> Commands:
        """Commands for step k: the player's (scenario mode) or the latest valid live ones."""
        if not self.config.use_player:
            return self.live
        cmds = self.player_cmds
        # Ask for the next batch half a batch ahead, so it arrives while this one is used.
        start = self.known_until + 1
        steps = self.config.steps
        if (
            start - k < messages.COMMAND_BATCH // 2
            and start > self.requested
            and (steps is None or start <= steps)
        ):
            self.pub_request.publish(self.c_clock.encode(stamp_of_step(start, self.dt_ns)))
            self.requested = start
        cmd = cmds.pop(k, None)
        if cmd is not None:  # the usual case: the batch arrived ahead of time
            return cmd
        self.wait(
            lambda: k in cmds,
            f'command for step {k}',
            topics.PLAYER_COMMAND,
            'player',
            first=k == 0,
        )
        return cmds.pop(k)

    def wait_recorder(self, k: int, what: str, *, first: bool) -> None:
        """Wait until the recorder reported progress to step ``k``.

        Args:
            k: The step.
            what: What is awaited, named in the error.
            first: Whether the recorder may still be starting (the start-up timeout)."""
        self.wait(
            lambda: self.progress >= k, what, topics.RECORDER_PROGRESS, 'recorder', first=first
        )
