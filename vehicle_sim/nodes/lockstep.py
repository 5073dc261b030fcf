"""Lockstep plumbing shared by the nodes: a WaitSet loop over raw subscriptions, stamps, QoS.

An executor costs about twice the round trip of a bare WaitSet + ``take_message`` loop here
(650 vs 320 us), and the round trip is the floor of every simulation step, so the nodes wait on
an rclpy WaitSet directly and take serialized messages. SIGINT/SIGTERM wake the wait through
rclpy's signal guard condition. The node's services (rclpy's parameter services, which
``ros2 param`` uses) and ordinary subscriptions (rclpy's /clock TimeSource) are served by a
:class:`Housekeeper` at most ``SERVICE_PERIOD_S`` apart.
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Callable
from typing import Any

import rclpy
from rclpy._rclpy_pybind11 import InvalidHandle, RCLError, WaitSet
from rclpy.context import Context
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerGuardCondition
from rclpy.utilities import get_default_context
from std_msgs.msg import Float64MultiArray

from ..errors import ParameterError, VehicleSimError
from ..graph import messages, topics
from ..graph.dds import use_profile
from ..graph.domain import domain_id
from ..graph.qos import GRAPH_QOS
from .housekeeper import SERVICE_PERIOD_S, Housekeeper
from .signals import (
    enable_stack_dumps,
    ignore_shutdown_signals,
    install_shutdown_signals,
    signalled,
)


class Shutdown(Exception):
    """The context was shut down (SIGINT, SIGTERM or rclpy.shutdown)."""


EXIT_OK, EXIT_FAILED, EXIT_BAD_PARAMS = 0, 1, 2


class LockstepError(VehicleSimError):
    """A peer's lockstep message skipped ahead (a step or tick missing): the run cannot go on."""


def run_node(label: str, factory: Callable[[], Any], args: list[str] | None) -> int:
    """The Jazzy ``main()`` pattern for a node with an ``inbox`` and a ``run() -> int``.

    Exit codes: 0 after a finished run or a shutdown signal, 1 when a peer did not answer
    (TimeoutError, logged by the node) or skipped a step (LockstepError), 2 for invalid
    parameters or scenario files.

    SIGINT and SIGTERM, any number of them, only shut the context down (rclpy's handler, which
    wakes the WaitSet, then chains to ours): no KeyboardInterrupt can hit the teardown. A process
    entry point: it returns with both signals ignored, so that none can kill the exit.

    Args:
        label: The node, named in messages.
        factory: Builds the node (after ``rclpy.init``).
        args: Command-line arguments (None: sys.argv).

    Returns:
        The exit code."""
    if not prepare_process():
        return EXIT_BAD_PARAMS
    rclpy.init(args=args)
    node = None
    try:
        if signalled():
            return EXIT_OK
        node = factory()
        return node.run()
    except LockstepError as err:
        print(f'error: {label}: {err}', file=sys.stderr, flush=True)
        return EXIT_FAILED
    except VehicleSimError as err:
        print(f'error: {label}: {err}', file=sys.stderr)
        return EXIT_BAD_PARAMS
    except TimeoutError as err:
        # printed, not also logged: one line, which the launcher reports as the node's failure
        print(f'error: {label}: {err}', file=sys.stderr, flush=True)
        return EXIT_FAILED
    except (Shutdown, KeyboardInterrupt):
        return EXIT_OK
    except (RCLError, InvalidHandle):
        # rclpy's signal handler shuts the context down asynchronously, so a signal during
        # start-up can make any rcl call fail; that is a shutdown, anything else is a fault.
        if rclpy.ok():
            raise
        return EXIT_OK
    finally:
        if node is not None:
            node.inbox.close()
            node.destroy_node()
        try_shutdown()
        ignore_shutdown_signals()


def prepare_process() -> bool:
    """What every node process does before ``rclpy.init``: check its ``ROS_DOMAIN_ID`` (False,
    after one ``error:`` line, if the RMW would refuse it: nothing started), name the graph's
    Fast DDS profile, enable the stack dumps and take the shutdown signals."""
    try:
        domain_id()
    except ParameterError as err:
        print(f'error: {err}', file=sys.stderr, flush=True)
        return False
    use_profile()
    enable_stack_dumps()
    install_shutdown_signals()
    return True


def try_shutdown(context: Context | None = None) -> None:
    """``rclpy.try_shutdown`` that loses the race with rclpy's signal handler gracefully.

    The handler shuts the context down from its own thread, so it can do so between
    ``try_shutdown``'s check and its ``shutdown`` call, which then raises RCLError.
    """
    ctx = context if context is not None else get_default_context()
    try:
        ctx.try_shutdown()
    except RCLError:
        if ctx.ok():
            raise


def step_of_stamp(sec: int, nanosec: int, dt_ns: int) -> int:
    """Step index of a stamp (nearest step).

    Args:
        sec: Stamp seconds.
        nanosec: Stamp nanoseconds.
        dt_ns: Step [ns].

    Returns:
        The step index."""
    total = sec * 1_000_000_000 + nanosec
    return (total + dt_ns // 2) // dt_ns


class RawInbox:
    """Raw subscriptions of one node behind one WaitSet; ``poll`` dispatches bytes to handlers.

    ``poll`` also lets a :class:`Housekeeper` serve the node's services and ordinary
    subscriptions when they are due, so it never blocks longer than ``SERVICE_PERIOD_S``.
    """

    def __init__(self, node: Node) -> None:
        self._node = node
        self._subs: list[tuple[Any, Callable[[bytes], None], bool]] = []
        self._guard = SignalHandlerGuardCondition(context=node.context)
        self._wait_set: WaitSet | None = None
        self._house: Housekeeper | None = None
        self._stack = contextlib.ExitStack()

    @property
    def node(self) -> Node:
        """The node the inbox serves."""
        return self._node

    def subscribe(
        self,
        msg_type: type,
        topic: str,
        qos: QoSProfile,
        handler: Callable[[bytes], None],
        *,
        wakes: bool = True,
        node: Node | None = None,
    ) -> Any:
        """A raw subscription whose serialized messages ``poll`` hands to ``handler``.

        One that does not wake (``wakes=False``) is waited on only by ``poll(..., quiet=True)``
        and read by ``drain``: its messages wait in the reader's history until asked for, so
        that their arrival does not interrupt a wait for something else. ``node``: another node
        of the same context that owns the subscription (default: the inbox's node).

        Args:
            msg_type: The message type.
            topic: The topic.
            qos: The QoS profile.
            handler: Called with each serialized message.
            wakes: Whether a message ends ``poll``'s wait.
            node: The node owning the subscription (None: the inbox's).

        Returns:
            The subscription."""
        owner = self._node if node is None else node
        sub = owner.create_subscription(msg_type, topic, _ignore, qos, raw=True)
        self._subs.append((sub, handler, wakes))
        self._wait_set = None
        return sub

    def _build(self) -> tuple[WaitSet, Housekeeper]:
        context = self._node.context.handle
        if context is None:  # never initialized
            raise Shutdown
        self._stack.close()
        self._stack = contextlib.ExitStack()
        for sub, _, _ in self._subs:
            self._stack.enter_context(sub.handle)
        self._stack.enter_context(self._guard.handle)
        self._stack.enter_context(context)
        self._handles = [(s.handle, s.msg_type, h) for s, h, wakes in self._subs if wakes]
        self._all = [(s.handle, s.msg_type, h) for s, h, _ in self._subs]
        house = Housekeeper(self._node)
        return WaitSet(len(self._subs), 1, 0, 0, 0, 0, context), house

    def poll(self, timeout_s: float | None, *, quiet: bool = False) -> int:
        """Wait up to timeout_s and handle what arrived; returns the count of messages.

        First serves the node's services and ordinary subscriptions if they are due. Never
        blocks longer than ``SERVICE_PERIOD_S`` (then returns 0), so callers loop; ``None``
        means no limit of their own. ``quiet``: also wait on the subscriptions that do not wake.
        """
        if not self._node.context.ok():
            raise Shutdown
        try:
            ws, house = self._wait_set, self._house
            if ws is None or house is None:  # (both are None until built and after close)
                ws, house = self._wait_set, self._house = self._build()
            house.run_due(time.monotonic())
            ws.clear_entities()
            handles = self._all if quiet else self._handles
            for handle, _, _ in handles:
                ws.add_subscription(handle)
            ws.add_guard_condition(self._guard.handle)
            wait_s = SERVICE_PERIOD_S if timeout_s is None else min(timeout_s, SERVICE_PERIOD_S)
            ws.wait(max(int(wait_s * 1e9), 0))
        except (RCLError, InvalidHandle) as err:
            # A signal shut the context down between the check above and the wait.
            if self._node.context.ok():
                raise
            raise Shutdown from err
        if not self._node.context.ok():
            raise Shutdown
        if ws.get_ready_entities('guard_condition'):
            # rclpy's SIGINT/SIGTERM handler fired. Where SIGINT was ignored at start-up (a
            # background job of a script) no KeyboardInterrupt follows, so stop here.
            raise Shutdown
        ready = ws.get_ready_entities('subscription')
        count = 0
        if ready:
            for handle, msg_type, handler in handles:
                if handle.pointer in ready:
                    count += _take_all(handle, msg_type, handler)
        return count

    def drain(self, sub: Any) -> int:
        """Hand every message queued on ``sub`` (one of ours) to its handler, without waiting;
        the count."""
        handler = next(h for s, h, _ in self._subs if s is sub)
        with sub.handle:
            return _take_all(sub.handle, sub.msg_type, handler)

    def poll_until(
        self, done: Callable[[], bool], timeout_s: float, *, quiet: bool = False
    ) -> bool:
        """Handle messages until ``done()`` or the timeout [s] runs out; returns ``done()``.

        Args:
            done: The condition waited for.
            timeout_s: The limit [s].
            quiet: Also wait on the subscriptions that do not wake.

        Returns:
            ``done()`` at the end."""
        if done():
            return True
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0.0:
                return done()
            self.poll(left, quiet=quiet)
            if done():
                return True

    def close(self) -> None:
        """Release the WaitSet's handles and the signal guard; safe to call twice."""
        self._stack.close()
        self._wait_set = None
        self._house = None
        with contextlib.suppress(Exception):
            self._guard.destroy()


class RunEnd:
    """The chassis' announcement that this node's run is over (``/vehicle/run_end``).

    Subscribes on ``inbox``; a message of another run (``runs``) is ignored with its warning.
    A chassis that leaves the graph without the announcement (stopped or killed on another
    host, where no launcher stops this node with it) ends the wait too, as a failure: its
    publisher of the announcement gone for ``LEFT_GRACE_S`` (checked every ``CHECK_S``), after
    it was seen.
    """

    CHECK_S = 0.5  # wall time [s] between looks at the chassis' publisher
    LEFT_GRACE_S = 2.0  # wall time [s] the chassis may be gone (a launcher stops us first)

    def __init__(self, inbox: RawInbox, runs: messages.RunFilter) -> None:
        self.ended = False
        self.chassis_seen = False
        self._inbox = inbox
        self._runs = runs
        self._codec = messages.end_codec(runs.run_id)
        inbox.subscribe(Float64MultiArray, topics.RUN_END, GRAPH_QOS, self._on_end)

    def _on_end(self, data: bytes) -> None:
        if self._codec.decode_exact(data) is not None or not self._runs.foreign(
            topics.RUN_END, data
        ):
            self.ended = True

    def wait(self) -> None:
        """Handle the inbox's messages until the run ends; then ignore shutdown signals.

        Raises:
            LockstepError: The chassis left before it announced the end."""
        node = self._inbox.node
        look = time.monotonic()
        gone: float | None = None
        while not self.ended:
            self._inbox.poll(None)
            now = time.monotonic()
            if now < look or self.ended:
                continue
            look = now + self.CHECK_S
            if node.count_publishers(topics.RUN_END):
                self.chassis_seen, gone = True, None
            elif self.chassis_seen:
                gone = now if gone is None else gone
                if now - gone >= self.LEFT_GRACE_S:
                    run = f' of run {self._runs.run_id!r}' if self._runs.run_id else ''
                    raise LockstepError(
                        f'the chassis{run} left the graph without announcing the end of the '
                        f'run (stopped or killed), gone {self.LEFT_GRACE_S:g} s'
                    )
        ignore_shutdown_signals()


def _take_all(handle: Any, msg_type: type, handler: Callable[[bytes], None]) -> int:
    """Hand every serialized message queued on a subscription ``handle`` to ``handler``; the
    count."""
    count = 0
    while (taken := handle.take_message(msg_type, True)) is not None:  # noqa: FBT003 (C API)
        handler(taken[0])
        count += 1
    return count


def _ignore(_msg: Any) -> None:
    """Callback of the raw subscriptions; never called, the inbox takes the messages."""


class Throttle:
    """At most one event per ``period_s`` of wall time per key (for warnings)."""

    def __init__(self, period_s: float = 1.0) -> None:
        self.period_s = period_s
        self._last: dict[str, float] = {}

    def ready(self, key: str) -> bool:
        """True (and the clock of ``key`` restarted) if ``period_s`` passed since its last."""
        now = time.monotonic()
        if now - self._last.get(key, -1e300) >= self.period_s:
            self._last[key] = now
            return True
        return False
