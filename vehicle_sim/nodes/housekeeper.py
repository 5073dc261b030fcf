"""What an executor would do for a lockstep node, off its stepping path: services and the
ordinary subscriptions, served from a WaitSet of their own (see :class:`Housekeeper`)."""

from __future__ import annotations

import math
from typing import Any

from rclpy._rclpy_pybind11 import InvalidHandle, WaitSet
from rclpy.node import Node
from rclpy.service import Service
from rclpy.subscription import Subscription

# How often [s of wall time] a node answers its services. Keeping them out of the stepping
# WaitSet saves about 10 % of a lockstep step; ``ros2 param get`` waits at most this long.
SERVICE_PERIOD_S = 0.05


class Housekeeper:
    """Does for a node what an executor would, for what is off the lockstep path.

    That is the node's services (rclpy's parameter services, which ``ros2 param`` uses) and its
    ordinary, non-raw subscriptions (rclpy's TimeSource on /clock, so that the node's clock
    follows sim time). They sit in a WaitSet of their own that ``run_due`` polls without
    blocking at most every ``SERVICE_PERIOD_S``; their callbacks are plain and quick.
    """

    def __init__(self, node: Node) -> None:
        self._services: list[Service] = list(node.services)
        self._subs: list[Subscription] = [s for s in node.subscriptions if not s.raw]
        self._wait_set = WaitSet(
            len(self._subs), 0, 0, 0, len(self._services), 0, node.context.handle
        )
        # With nothing to serve, never due.
        self._due = 0.0 if self._services or self._subs else math.inf

    def run_due(self, now: float) -> None:
        """Serve what is pending if ``SERVICE_PERIOD_S`` passed since the last call that did."""
        if now < self._due:
            return
        self._due = now + SERVICE_PERIOD_S
        ws = self._wait_set
        ws.clear_entities()
        for sub in self._subs:
            ws.add_subscription(sub.handle)
        for srv in self._services:
            ws.add_service(srv.handle)
        ws.wait(0)
        ready = ws.get_ready_entities('subscription')
        for sub in self._subs:
            if sub.handle.pointer in ready:
                _deliver(sub)
        ready = ws.get_ready_entities('service')
        for srv in self._services:
            if srv.handle.pointer in ready:
                _answer(srv)


def _deliver(sub: Subscription) -> None:
    """Take every queued message of ``sub`` and call its callback (as an executor does)."""
    while True:
        try:
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, sub.raw)
        except InvalidHandle:
            return
        if taken is None:
            return
        if sub._callback_type is Subscription.CallbackType.MessageOnly:
            sub.callback(taken[0])
        else:
            sub.callback(*taken)


def _answer(srv: Service) -> None:
    """Take the pending request of ``srv`` and send the callback's response."""
    srv_type: Any = srv.srv_type  # rclpy types it as a bare TypeVar, without Request/Response
    try:
        with srv.handle:
            request, header = srv.handle.service_take_request(srv_type.Request)
    except InvalidHandle:
        return
    if header is not None:
        srv.send_response(srv.callback(request, srv_type.Response()), header)
