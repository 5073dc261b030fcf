"""Flow control of the recorder: how far every per-step topic is written, told the chassis.

After writing, the recorder publishes on ``RECORDER_PROGRESS`` (a Float64MultiArray, see
:mod:`vehicle_sim.graph.messages`) the sim time [ns] up to which every *per-step* topic is
written: the minimum, over the recorded self-stamped topics (stamped types and ``/clock``) that
currently have a publisher, of the latest stamp written. While messages keep arriving it is
published when it has advanced by ``PROGRESS_MIN_ADVANCE_NS`` (checked at least every
``PROGRESS_EVERY`` messages), as soon as the queues run dry, and every ``HEARTBEAT_S`` of wall
time; nothing is published until each such topic delivered a first message, and with
``expect_per_step_topics`` until every recorded topic of ``topics.PER_STEP_TOPICS`` did. The
chassis does not step more than its window ahead of that time, so no history (``qos.DEPTH``)
can overflow.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from rclpy.duration import Duration
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from vehicle_sim.graph import messages
from vehicle_sim.graph import topics as graph
from vehicle_sim.graph.qos import GRAPH_QOS

from .channel import Channel

PROGRESS_EVERY = 256  # messages between progress checks while draining
HEARTBEAT_S = 0.5
# Publishing costs the graph CPU: while busy, report progress only every 25 ms of sim time
# (the chassis' window is 200 steps = 200 ms); when the queues run dry, report at once.
PROGRESS_MIN_ADVANCE_NS = 25_000_000


class FlowControl:
    """The recorder's progress reports; ``since`` counts messages since the last check."""

    def __init__(
        self,
        node: Node,
        channels: Sequence[Channel],
        *,
        expect_per_step_topics: bool,
        run_id: str,
    ) -> None:
        self._node = node
        self._tracked = [c for c in channels if c.kind is not None]
        # In a graph run the per-step topics must all be matched before the chassis may rely on
        # the progress: a topic discovered late would otherwise miss its first messages.
        self._required = (
            [c for c in channels if c.spec.name in graph.PER_STEP_TOPICS]
            if expect_per_step_topics
            else []
        )
        self._per_step = [c for c in channels if c.per_step]
        self._c_progress = messages.progress_codec(run_id)
        self._ready = False
        self._progress_ns: int | None = None
        self._last_progress_wall = 0.0
        self._last_graph_check = -1.0
        self.since = 0
        self._progress_pub = node.create_publisher(
            Float64MultiArray, graph.RECORDER_PROGRESS, GRAPH_QOS
        )

    def tick(self, now: float, written: int) -> None:
        """After a wait that wrote ``written`` messages: check the publishers every
        ``HEARTBEAT_S``, report ready once, publish the progress if due."""
        if now - self._last_graph_check >= HEARTBEAT_S:
            self._last_graph_check = now
            for channel in self._tracked:
                channel.has_publisher = self._node.count_publishers(channel.spec.name) > 0
        if not self._ready:
            self._ready = all(self._node.count_publishers(c.spec.name) > 0 for c in self._per_step)
            if self._ready:
                self._report(messages.RECORDER_READY)
        self.publish(force=now - self._last_progress_wall >= HEARTBEAT_S, idle=written == 0)

    def progress_ns(self) -> int | None:
        """Sim time [ns] up to which every live per-step topic is written (None: not yet)."""
        if not all(c.seen for c in self._required):
            return None
        live = [c for c in self._tracked if c.has_publisher or c.latest_ns is not None]
        if not live or any(c.latest_ns is None for c in live):
            return None
        return min(c.latest_ns for c in live if c.latest_ns is not None)

    def publish(self, *, force: bool, idle: bool = False) -> None:
        """Publish the progress if it advanced enough (any advance if ``idle``) or ``force``."""
        self.since = 0
        progress = self.progress_ns()
        if progress is None:
            return
        last = self._progress_ns
        if not force and last is not None:
            if progress <= last:
                return
            if not idle and progress - last < PROGRESS_MIN_ADVANCE_NS:
                return
        self._progress_ns = progress
        self._last_progress_wall = time.monotonic()
        self._report(float(progress))

    def closed(self) -> None:
        """Report the bag finalized; the chassis waits for this before it exits."""
        self._report(messages.RECORDER_CLOSED)
        self._progress_pub.wait_for_all_acked(Duration(seconds=5.0))

    def _report(self, value: float) -> None:
        self._progress_pub.publish(self._c_progress.encode((value,)))
