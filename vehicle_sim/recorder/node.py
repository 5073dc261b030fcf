"""Recorder node: writes graph topics to a rosbag2 (Jazzy, MCAP) bag, losing nothing.

Messages are taken serialized (``raw=True``) from a ``WaitSet`` loop and written as they are;
the log time of a message is the *sim* time of the step it belongs to: the header stamp for
stamped types, the clock value for ``/clock``, t_k of its own step k for ``tyre_inputs``, the
step asked for of a player request (its stamp), t_k0 of a player batch's first step; only the
std_msgs/Float64 commands, which anyone may publish, get the latest ``/clock`` written before
them. Every stamped type starts with its stamp, so the stamp is read with one
``struct.unpack_from`` after the 4-byte CDR encapsulation header.

Run: with ``run_id`` the recorder belongs to the run of that id. Lockstep messages of another
run (tyre inputs, player batches) are not written (one warning per topic), nor anything before
its run's step 0 (:mod:`.run_start`: another graph's). Once every selected per-step topic has a
publisher it reports ``RECORDER_READY`` (the chassis does not step before); on the chassis'
``/vehicle/run_end`` it writes what is queued, finalizes the bag, reports ``RECORDER_CLOSED``
and returns from :meth:`Recorder.run`.

Gaps (:mod:`.gaps`): the log times of each per-step topic must advance by one step
from step 0; a jump is warned about and, at close, written to metadata.yaml's ``custom_data``
(``metadata.GAPS_KEY``), which ``vehicle-sim bag info`` shows.

Flow control (:mod:`.flow`): after writing, the recorder publishes on
``RECORDER_PROGRESS`` the sim time [ns] up to which every *per-step* topic is written; the
chassis does not step more than its window ahead of it, so no history can overflow.

Crash safety: SIGINT / SIGTERM drain what is queued, finalize the bag (MCAP summary and
metadata.yaml) and exit 0. Against SIGKILL, metadata.yaml exists from the start and the MCAP
file is flushed at least once per second of sim or wall time; ``vehicle-sim bag recover DIR``
rebuilds the rest.

Parameters (:mod:`.config`): ``output`` (bag dir, required), topic selection, compression,
splitting, ``run_id``, ``scenario`` / ``vehicle`` (stored in the bag once at its start:
:mod:`vehicle_sim.run_info`). Commands the chassis received but the bag lacks are counted
(:mod:`.echoes`).
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Collection, Sequence

import rclpy
from rclpy.context import Context
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64MultiArray

from vehicle_sim.bag import metadata, schema
from vehicle_sim.errors import BagError, VehicleSimError
from vehicle_sim.graph import messages
from vehicle_sim.graph import topics as graph
from vehicle_sim.graph.qos import ECHO_QOS, GRAPH_QOS, subscription_qos
from vehicle_sim.nodes.housekeeper import SERVICE_PERIOD_S, Housekeeper
from vehicle_sim.nodes.lockstep import prepare_process
from vehicle_sim.nodes.ros_params import declare
from vehicle_sim.nodes.signals import ignore_shutdown_signals, signalled
from vehicle_sim.recorder.channel import Channel, message_class, stamp_ns, unstamped_log_ns
from vehicle_sim.recorder.config import declarations, log_start, open_bag, parse_config
from vehicle_sim.recorder.echoes import EchoLosses
from vehicle_sim.recorder.exit import destroy
from vehicle_sim.recorder.feed import Feed
from vehicle_sim.recorder.flow import PROGRESS_EVERY, FlowControl
from vehicle_sim.recorder.gaps import StepGaps
from vehicle_sim.recorder.run_start import RunStart

NODE_NAME = 'recorder'
WAIT_TIMEOUT_S = SERVICE_PERIOD_S  # the Housekeeper's period bounds every wait
END_WAIT_S = 5.0  # wall time after the end of the run to wait for the per-step topics' tail


class Recorder(Node):
    """The recorder node; call :meth:`spin_once` in a loop (or :meth:`run`), then close().

    Keyword arguments as :class:`rclpy.node.Node`'s; ``fed``: topics handed in through
    ``feed`` (:class:`~vehicle_sim.recorder.feed.Feed`), not subscribed.
    """

    def __init__(
        self,
        *,
        context: Context | None = None,
        parameter_overrides: Sequence[Parameter] | None = None,
        cli_args: Sequence[str] | None = None,
        namespace: str | None = None,
        use_global_arguments: bool = True,
        fed: Collection[str] = (),
    ) -> None:
        super().__init__(
            NODE_NAME,
            context=context,
            cli_args=list(cli_args) if cli_args is not None else None,
            parameter_overrides=list(parameter_overrides or []),
            namespace=namespace,
            use_global_arguments=use_global_arguments,
        )
        self.config = parse_config(declare(self, declarations()))
        self.bag = open_bag(self.config)
        self._channels: list[Channel] = []
        try:
            self._subscribe(fed)
        except BaseException:
            self.bag.close()
            raise
        subscribed = [c for c in self._channels if c.subscription is not None]
        self._by_pointer = {c.subscription.handle.pointer: c for c in subscribed}
        self.feed = Feed(self, [c for c in self._channels if c.subscription is None])
        self._clock_ns = 0
        self.run_id = self.config.run_id
        self._runs = messages.RunFilter(self.get_logger(), self.run_id)
        self._c_inputs = messages.tyre_inputs_codec(self.run_id)
        self._c_batch = messages.command_batch_codec(self.run_id)
        self._c_end = messages.end_codec(self.run_id)
        self._gaps = StepGaps(self.get_logger())
        self._echoes = EchoLosses(self.get_logger())
        self._per_step = [c for c in self._channels if c.per_step]
        self._start = RunStart(self, self.run_id, self._channels, on_begin=self._begin)
        self.ended = False
        self._end_deadline = math.inf
        self._last_ns: int | None = None  # the run's last step [ns], from its end
        self._end_sub = self.create_subscription(
            Float64MultiArray, graph.RUN_END, _ignore, GRAPH_QOS, raw=True
        )
        self.messages_written = 0
        self._flow = FlowControl(
            self,
            self._channels,
            expect_per_step_topics=self.config.expect_per_step_topics,
            run_id=self.run_id,
        )
        self._wait_set = _rclpy.WaitSet(
            len(self._channels) + 2, 1, 0, 0, 0, 0, self.context.handle
        )
        self._house = Housekeeper(self)
        self._closed = False
        log_start(
            self.get_logger(), self.config, f'{len(self._channels)} topics to {self.bag.path}'
        )

    def _subscribe(self, fed: Collection[str]) -> None:
        """A topic of the bag and a raw subscription for each recorded topic not ``fed``."""
        for spec in self.config.topics:
            if spec.name in fed:
                self.bag.add_topic(spec.name, spec.type_name, [subscription_qos(spec.name)])
                self._channels.append(Channel(spec, None, schema.stamp_kind(spec.type_name)))
                continue
            qos = subscription_qos(spec.name)
            self.bag.add_topic(spec.name, spec.type_name, [qos])
            source = spec.name
            if self.config.commands_from_chassis and spec.name in graph.COMMAND_TOPICS:
                source, qos = graph.received_command(spec.name), ECHO_QOS
            sub = self.create_subscription(
                message_class(spec.type_name), source, _ignore, qos, raw=True
            )
            channel = Channel(spec, sub, schema.stamp_kind(spec.type_name))
            channel.echo = source != spec.name
            self._channels.append(channel)

    # -- loop ----------------------------------------------------------------------------

    def spin_once(self, timeout_s: float = WAIT_TIMEOUT_S) -> int:
        """Wait up to ``timeout_s`` for messages, write every queued one; returns the count."""
        ws = self._wait_set
        ws.clear_entities()
        batched = bool(self.feed.topics)  # hosted: woken by the feed, not by each message
        if not batched:
            for channel in self._by_pointer.values():
                ws.add_subscription(channel.subscription.handle)
        ws.add_subscription(self._end_sub.handle)
        ws.add_guard_condition(self.feed.wake.handle)
        start = self._start.subscription
        if start is not None:
            ws.add_subscription(start.handle)
        ws.wait(0 if self.feed.pending() else int(min(timeout_s, SERVICE_PERIOD_S) * 1e9))
        written = self.feed.drain(self._write)
        end = self._end_sub.handle.pointer
        ready = ws.get_ready_entities('subscription')
        for pointer in [*ready, *self._by_pointer] if batched else ready:
            if pointer == end:
                self._take_end()
            elif start is not None and pointer == start.handle.pointer:
                self._start.take_start()
            elif pointer in self._by_pointer:
                written += self._drain(self._by_pointer[pointer])
        self._housekeeping(written)
        return written

    def _run_over(self) -> bool:
        """The run ended and every per-step topic is written up to its last step (or
        ``END_WAIT_S`` passed since the end: the gaps are reported)."""
        last = self._last_ns  # set with ``ended``
        if not self.ended or last is None:
            return False
        if time.monotonic() > self._end_deadline:
            return True
        return all(c.latest_ns is not None and c.latest_ns >= last for c in self._per_step)

    def _take_end(self) -> None:
        take = self._end_sub.handle.take_message  # (type, raw), positional only
        while (taken := take(Float64MultiArray, True)) is not None:  # noqa: FBT003
            values = self._runs.decode(self._c_end, graph.RUN_END, taken[0])
            if values is not None:
                last, dt_ns = values
                self._last_ns = int(last) * int(dt_ns)
                if not math.isfinite(self._gaps.step_ns):  # no per-step topic stepped yet
                    self._gaps.step_ns = int(dt_ns)
                if not self.ended:
                    self._end_deadline = time.monotonic() + END_WAIT_S
                self.ended = True

    def _backwards_clock(self, log_ns: int) -> None:
        """A /clock not after the last one: another graph's chassis; never written."""
        if graph.CLOCK not in self._runs.warned:
            self._runs.warned.add(graph.CLOCK)
            self.get_logger().warning(
                f'{graph.CLOCK}: ignoring {log_ns / 1e9:.6f} s after {self._clock_ns / 1e9:.6f} s '
                '(another graph in this domain?); not written'
            )

    def _log_time(self, channel: Channel, data: bytes) -> int | None:
        """Log time [ns] of an unstamped message; None for another run's lockstep message."""
        name = channel.spec.name
        if name == graph.TYRE_INPUTS:
            values = self._runs.decode(self._c_inputs, name, data)
            if values is None:
                return None
            return int(values[0]) * round(values[1] * 1e9)
        if name == graph.PLAYER_COMMAND:
            values = self._runs.decode(self._c_batch, name, data)
            if values is None:
                return None
            if math.isfinite(self._gaps.step_ns):
                return int(values[0]) * int(self._gaps.step_ns)
        return unstamped_log_ns(name, data, self._clock_ns)

    def gaps(self) -> dict[str, list[metadata.Gap]]:
        """Missing spans of every per-step topic, from step 0 to the last step written."""
        return self._gaps.gaps(self._per_step, self._last_ns)

    def _begin(self, held: list[tuple[Channel, bytes]]) -> None:
        """The run began: write what was held for it (:mod:`.run_start`)."""
        self._write(held, admitted=True)

    def _drain(self, channel: Channel) -> int:
        """Write what the subscription of ``channel`` has queued; the count written."""
        take = channel.subscription.handle.take_message
        msg_type = channel.msg_type
        echoes = self._echoes if channel.echo else None
        got: list[tuple[Channel, bytes]] = []
        while (taken := take(msg_type, True)) is not None:  # noqa: FBT003 (rclpy C API)
            if echoes is not None:
                echoes.note(channel.spec.name, taken[1])
            got.append((channel, taken[0]))
        return self._write(got) if got else 0

    def _write(self, batch: Sequence[tuple[Channel, bytes]], *, admitted: bool = False) -> int:
        """Write ``batch`` (``(channel, data)`` in the order taken or handed in) to the bag in
        one go, each message once its run began (:mod:`.run_start`: held or dropped before,
        unless ``admitted``) and given its log time (:meth:`_accepted`); the count written."""
        start, accepted = self._start, self._accepted
        out: list[tuple[str, int, bytes]] = []
        for channel, data in batch:
            if not admitted and not start.begun and not start.admit(channel, data):
                continue
            log_ns = accepted(channel, data)
            if log_ns is not None:
                out.append((channel.spec.name, log_ns, data))
        self.bag.write_many(out)
        self.messages_written += len(out)
        flow = self._flow
        flow.since += len(out)
        if flow.since >= PROGRESS_EVERY:
            flow.publish(force=False)
        return len(out)

    def _accepted(self, channel: Channel, data: bytes) -> int | None:
        """The log time [ns] of ``data`` of ``channel``, noted as written (its topic's latest
        time and gaps, the latest /clock); None: not written (another run's lockstep
        message, a /clock not after the last one)."""
        latest = channel.latest_ns
        if channel.kind is None:
            log_ns = self._log_time(channel, data)
            if log_ns is None:
                return None
        else:
            log_ns = stamp_ns(data)
            if channel.spec.name == graph.CLOCK:
                if latest is not None and log_ns <= self._clock_ns:
                    self._backwards_clock(log_ns)
                    return None
                self._clock_ns = log_ns
        if channel.per_step and (latest is None or log_ns - latest != self._gaps.step_ns):
            self._gaps.note(channel, log_ns)
        if latest is None or log_ns > latest:
            channel.latest_ns = log_ns
        channel.seen = True
        return log_ns

    def _housekeeping(self, written: int) -> None:
        now = time.monotonic()
        self._house.run_due(now)
        self._flow.tick(now, written)
        self.bag.flush_if_due()

    def run(self, should_stop: Callable[[], bool], *, main_thread: bool = True) -> None:
        """Record until ``should_stop()`` or the end of the run; then drain what is queued
        (in the process's ``main_thread``, with the shutdown signals ignored once it ended)."""
        while not should_stop() and not self._run_over():
            self.spin_once(WAIT_TIMEOUT_S)
        if self.ended and main_thread:
            ignore_shutdown_signals()
        while self.spin_once(0.0):
            pass

    def close(self) -> None:
        """Finalize the bag; idempotent."""
        if self._closed:
            return
        self._closed = True
        self._start.never_begun()
        gaps = self.gaps()
        if gaps:
            self.bag.set_custom_data(metadata.GAPS_KEY, metadata.gaps_text(gaps))
        if dropped := self._echoes.dropped:
            self.bag.set_custom_data(metadata.DROPPED_KEY, metadata.dropped_text(dropped))
        self.bag.close()
        self.get_logger().info(
            f'wrote {self.messages_written} messages to {self.bag.path}: '
            + ', '.join(f'{n} {c}' for n, c in self.bag.message_counts.items())
        )
        for name, spans in gaps.items():
            self.get_logger().warning(
                f'INCOMPLETE recording: {name} misses '
                + ', '.join(metadata.describe_gap(g) for g in spans)
            )
        for name, count in dropped.items():
            self.get_logger().warning(f'INCOMPLETE recording: {name} misses {count} commands')
        if self.ended:
            # The chassis waits for this before it exits (and a launch shuts down).
            self._flow.closed()

    def destroy_node(self) -> None:
        """Finalize the bag (:meth:`close`), then destroy the node."""
        self.close()
        super().destroy_node()


def _ignore(_msg: object) -> None:
    """Callback of the raw subscriptions; never called, messages are taken by spin_once."""


def _print_error(text: str) -> None:
    print(f'error: {text}', file=sys.stderr, flush=True)


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point ``recorder``: ``recorder --ros-args -p output:=bags/run1 ...``.

    Exit codes: 0 after SIGINT / SIGTERM (any number of them) with the bag finalized, 1 when
    writing failed (one ``error:`` line, the first failure), 2 when it could not start.
    """
    args = list(sys.argv if argv is None else argv)
    # use_sim_time defaults to true; a later -p on the command line still overrides it.
    args = args[:1] + ['--ros-args', '-p', 'use_sim_time:=true'] + args[1:]
    if not prepare_process():
        sys.exit(2)
    # Our own flag (prepare_process's), no rclpy handler: the recorder drains its queues
    # before it stops.
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node: Recorder | None = None
    code = 0
    try:
        try:
            node = Recorder()
        except (VehicleSimError, BagError) as err:
            print(f'error: recorder not started: {err}', file=sys.stderr)
            code = 2
        else:
            node.run(signalled)
    except BagError as err:
        print(f'error: recorder: {err}', file=sys.stderr, flush=True)
        code = 1
    finally:
        code = destroy(node, code, _print_error)
        rclpy.try_shutdown()
        ignore_shutdown_signals()
    sys.exit(code)


if __name__ == '__main__':
    main()
