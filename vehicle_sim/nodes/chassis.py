"""Chassis node: owns the body state, the integration step and the sim clock.

Step k: wait for both tyres' step-k forces and integrate to k+1 with
:func:`vehicle_sim.physics.chassis.chassis_step`; then start step k+1 (publish ``/clock`` =
t_{k+1}, take step k+1's commands, publish its axle inputs on ``/vehicle/tyre_inputs``) and only
then publish step k's odometry, acceleration and applied commands, so the tyres compute
meanwhile. In scenario mode the commands come from the player in batches, requested half a batch
ahead on ``/vehicle/player/request``. With ``recorder_window`` > 0 the chassis also never runs
more than that many steps ahead of the recorder's progress, so a recording loses nothing, and
does not take step 0 before that recorder reported that it matched every per-step topic.
With ``sync_controllers`` the chassis also waits, at the steps that apply a control tick's
answers, for every listed controller's answer (:mod:`.chassis_sync`), and publishes the
previous step's outputs before it does.

Before step 0 the chassis waits until its tyres (and player) are discovered and refuses to run
in a domain that already holds another chassis. After the last step (``duration``) it
announces the end on ``/vehicle/run_end``; with a recorder it first waits for the recorder's
confirmation that the bag is finalized, then exits 0. Lockstep messages carry ``run_id``
(:mod:`vehicle_sim.graph.messages`); another run's are ignored with one warning.

Run: ``ros2 run vehicle_sim chassis --ros-args --params-file <preset.yaml> -p duration:=10.0``
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable

from rclpy.node import Node

from vehicle_sim.errors import SimulationError, VehicleSimError

from ..graph import topics
from ..graph.domain import domain_conflict, publishers_text
from ..graph.reports import received_line
from ..physics.chassis import ChassisState, Commands, chassis_step
from ..physics.constant_speed import SlipWatch
from ..physics.step import divergence_message, non_finite
from ..physics.tyre_types import TyreForces
from .chassis_config import declare_config
from .chassis_inputs import ChassisInputs
from .chassis_outputs import ChassisOutputs
from .chassis_sync import ControllerError, SyncControllers
from .hosted_controllers import HostedControllers
from .live_status import Progress, StatusMeter
from .lockstep import EXIT_FAILED, EXIT_OK, run_node

# A progress sample every this many steps, and at least every this long [s] (with
# report_progress printed, else fed to the status lines logged, nodes/live_status.py).
PROGRESS_STEPS = 250
PROGRESS_WALL_S = 1.0


class GraphConflict(VehicleSimError):
    """The domain already holds another graph (another chassis); this one refuses to run."""


class ChassisNode(Node):
    """The chassis: set-up (:mod:`.chassis_config`), inputs it waits for
    (:mod:`.chassis_inputs`), outputs (:mod:`.chassis_outputs`) and the step loop here."""

    def __init__(self) -> None:
        super().__init__('chassis')
        self.config = config = declare_config(self)
        self.vehicle = config.vehicle
        self.p = config.vehicle.chassis
        self.dt, self.dt_ns, self.steps = config.dt, config.dt_ns, config.steps
        self.window = config.window
        self.run_id = config.run_id
        self.state = config.initial
        self.outputs = ChassisOutputs(self, config)
        self.inputs = ChassisInputs(self, config, self._tap())
        self.inbox = self.inputs.inbox  # run_node closes it
        self.sync = SyncControllers(self.inputs, config) if config.sync_controllers else None
        self.hosted = None
        self._report_due = 0.0  # time.monotonic() of the next progress line at the latest
        self._wall0 = 0.0  # time.monotonic() at step 0
        self._at: tuple[int, ChassisState] | None = None  # the last step begun and its state
        self._meter = StatusMeter(config.rate)
        self._slip = SlipWatch(enabled=self.p.holds_speed)  # warns once: physics/constant_speed.py
        if config.controllers_scenario:
            self.hosted = HostedControllers(self, self.inbox, config)

    def _tap(self) -> Callable[[str, bytes], None] | None:
        """What also gets every message the chassis receives, ``tap(topic, data)`` (None:
        nothing; the hook of a chassis that feeds its recorder, :mod:`vehicle_sim.recorder`)."""
        return None

    def destroy_node(self) -> None:
        """Report the commands received (for the launcher: :mod:`vehicle_sim.launcher.commands`),
        destroy the hosted controller nodes, then this one."""
        if self.config.report_progress:
            print(received_line(self.inputs.echoed), flush=True)
        if self.hosted is not None:
            self.hosted.destroy()
        super().destroy_node()

    # -- the loop -----------------------------------------------------------------------------
    def _begin(self, k: int, state: ChassisState) -> Commands:
        """Start step k: publish /clock = t_k and the step's axle inputs; returns its commands.

        The commands of step k are the last input a step waits for before the tyres get it:
        a further one (answers a step must have) is waited for in :meth:`_commands`.
        """
        self.outputs.clock(k)
        cmd = self._commands(k)
        self.outputs.tyre_inputs(k, state, cmd, self.p)
        return cmd

    def _commands(self, k: int) -> Commands:
        """Step k's commands (waits for them in scenario mode, and for the synchronous
        controllers' answers that apply from step k on)."""
        cmd = self.inputs.wait_commands(k)
        return cmd if self.sync is None else self.sync.commands(k, cmd)

    def _forces(self, k: int) -> tuple[TyreForces, TyreForces]:
        """Wait for both tyres' step-k forces; GraphConflict if one answered another step."""
        (kf, ff), (kr, rf) = self.inputs.wait_forces(k)
        if k == 0:  # once more, now that discovery had a round trip longer
            self._check_alone()
        if kf != k or kr != k:
            raise GraphConflict(domain_conflict(f'a tyre answered step {kf}/{kr} at {k}'))
        return ff, rf

    def _pace(self, wall0: float, k: int) -> None:
        """With a rate, wait (handling messages) until step k+1 is due in wall time."""
        if self.config.rate > 0.0:
            target = wall0 + (k + 1) * self.dt / self.config.rate
            while (left := target - time.monotonic()) > 0.0:
                self.inputs.inbox.poll(left)

    def _follow_recorder(self, k: int) -> None:
        """With a recorder, do not run more than its window ahead of its progress."""
        if self.window:
            self.inputs.wait_recorder(
                k - self.window,
                f'progress to step {k - self.window}',
                first=self.inputs.progress < 0,  # the recorder may still be starting
            )

    def _report(self, k: int, state: ChassisState, *, last: bool = False) -> None:
        """Sample step k every 250 steps, at least once a second of wall time however slow the
        steps (the launcher fails a chassis whose sim time stands still), and at the last one.

        With ``report_progress`` the sample is a progress line on stdout (the launcher's
        status lines are made of them); else it feeds the status lines logged at INFO (WARN
        when the rate is not kept)."""
        self._at = (k, state)
        if (slip := self._slip.check(k * self.dt, state.u, state.v)) is not None:
            print(f'warning: {slip}', file=sys.stderr, flush=True)  # the launcher echoes it
        now = time.monotonic()
        if k % PROGRESS_STEPS and now < self._report_due and not last:
            return
        self._report_due = now + PROGRESS_WALL_S
        progress = Progress(k * self.dt, now - self._wall0, math.hypot(state.u, state.v))
        if self.config.report_progress:
            print(progress.line(), flush=True)
        elif (status := self._meter.add(progress)) is not None:
            logger = self.get_logger()
            (logger.warning if status.slow else logger.info)(status.text())

    def _stopped(self) -> None:
        """Stopped by a shutdown: the sim time reached, as a progress line or logged."""
        if self._at is None:  # before step 0
            return
        k, state = self._at
        if self.config.report_progress:
            self._report(k, state, last=True)
        else:
            # printed, not logged: the shutdown signal's thread may have finalized rcl's logging
            # already (the line was lost about 1 run in 2 at rate 1000 here)
            sim = f'stopped at sim time {k * self.dt:.3f} s ({k + 1} steps)'
            print(f'chassis: {sim}', file=sys.stderr, flush=True)

    def run(self) -> int:
        """Step the chassis until the last step (for ever without one); the exit code (1: a
        synchronous controller's answer was refused, or a hosted one could not answer)."""
        try:
            return self._loop()
        except (ControllerError, SimulationError) as err:  # (a hosted law failing a tick)
            return self._fail(str(err))
        except Exception:
            # Shutdown, or an rcl call that failed as the shutdown signal came (a publish)
            if not self.context.ok():
                self._stopped()
            raise

    def _loop(self) -> int:
        dt, p, last, sync = self.dt, self.p, self.steps, self.sync
        state = self.state
        self._start()
        wall0 = self._wall0 = time.monotonic()
        k = 0
        cmd = self._begin(0, state)
        while True:
            ff, rf = self._forces(k)
            nxt = chassis_step(state, cmd, ff, rf, p, dt)
            # One sum carries any NaN or inf of step k's row; a finite one only overflowed.
            if not math.isfinite(sum(state) + nxt.ax + nxt.ay + sum(ff) + sum(rf)):
                if bad := _non_finite(state, nxt, ff, rf):
                    return self._diverged(k, bad)
            more = last is None or k < last
            if more:
                self._pace(wall0, k)
            # Start step k+1 before publishing step k's outputs: the tyres compute meanwhile;
            # unless step k+1 waits for controllers, who may wait for step k's odometry.
            early = more and sync is not None and sync.needs_answer(k + 1)
            if early:
                self.outputs.step(k, state, nxt, cmd, (ff, rf))
            next_cmd = self._begin(k + 1, nxt) if more else cmd
            if not early:
                self.outputs.step(k, state, nxt, cmd, (ff, rf))
            self._follow_recorder(k)
            self._report(k, state, last=not more)
            if not more:
                break
            state, cmd = nxt, next_cmd
            k += 1
        if sync is not None:
            sync.finish()
        return self._finish(k, wall0)  # the loop only ends at the last step: k == self.steps

    def _finish(self, last: int, wall0: float) -> int:
        """After the last step: wait for the recorder, announce the end, report."""
        dt = self.dt
        if self.window:
            self.inputs.wait_recorder(last, f'progress to the last step {last}', first=False)
        wall = time.monotonic() - wall0
        self._end(last)
        self.get_logger().info(
            f'done: {last + 1} steps, {last * dt:.3f} s sim in {wall:.3f} s wall'
        )
        if self.config.report_progress:
            print(f'summary steps={last + 1} sim={last * dt:.6f} wall={wall:.6f}', flush=True)
        return EXIT_OK

    # -- start and end ------------------------------------------------------------------------
    def _wait_publisher(self, topic: str, name: str) -> None:
        """Wait until node ``name`` publishes on ``topic`` (TimeoutError after the start-up
        timeout)."""
        self.inputs.wait(
            lambda: self.count_publishers(topic) > 0,
            'publisher (node not started?)',
            topic,
            name,
            first=True,
        )

    def _start(self) -> None:
        """Wait until the run's peers are there (any start order); refuse a shared domain."""
        peers = [(topics.tyre_force(w), f'{w}_tyre') for w in topics.WHEELS]
        if self.config.use_player:
            peers.append((topics.PLAYER_COMMAND, 'player'))
        for topic, name in peers:
            self._wait_publisher(topic, name)
        for on, name, publishes in self.sync.peers() if self.sync else ():

            def there(
                *, on: tuple[str, ...] = on, name: str = name, pub: bool = publishes
            ) -> bool:
                assert self.sync is not None
                self.sync.check_qos(name)  # at once: no waiting for what cannot arrive
                return any(name in self._endpoint_nodes(topic, publishers=pub) for topic in on)

            what = 'publisher' if publishes else 'subscription'
            self.inputs.wait(
                there,
                f'{what} (controller not started?)',
                on,
                name,
                first=True,
                subscription=not publishes,
            )
        if self.sync:  # two processes of one controller's name, both discovered
            hosted = {node.get_name() for node in self.hosted.nodes} if self.hosted else set()
            self.sync.settle(wait=not hosted.issuperset(self.sync.names))
        if self.window:
            self.inputs.wait(
                lambda: self.inputs.recorder_ready,
                f'report "every per-step topic matched" (run_id {self.run_id!r})',
                topics.RECORDER_PROGRESS,
                'recorder',
                first=True,
            )
        self._check_alone()

    def _endpoint_nodes(self, topic: str, *, publishers: bool) -> set[str]:
        """Names of the nodes with a publisher (or subscription) on ``topic``."""
        info = (
            self.get_publishers_info_by_topic
            if publishers
            else self.get_subscriptions_info_by_topic
        )
        return {i.node_name for i in info(topic)}

    def _check_alone(self) -> None:
        """GraphConflict if another chassis publishes in this domain (ours counts once)."""
        for topic in (topics.TYRE_INPUTS, topics.CLOCK):
            others = [
                f'{i.node_namespace.rstrip("/")}/{i.node_name}'
                for i in self.get_publishers_info_by_topic(topic)
            ]
            if len(others) > 1:
                raise GraphConflict(domain_conflict(publishers_text(topic, others)))

    def _end(self, last: int) -> None:
        """Announce the end of the run; with a recorder, wait until it finalized its bag."""
        timeout = self.config.timeout
        if self.window:  # the recorder has every command echoed before the end
            self.inputs.echoes_acked(timeout)
        self.outputs.end(last)
        if self.window:
            self.inputs.wait(
                lambda: self.inputs.recorder_closed,
                'confirmation that the bag is finalized',
                topics.RECORDER_PROGRESS,
                'recorder',
                first=False,
            )
            # and until it is gone, so that stopping the launch on our exit cannot cut its exit
            # short (a foreign recorder would keep the count up: then only the timeout ends it)
            self.inputs.inbox.poll_until(
                lambda: self.count_publishers(topics.RECORDER_PROGRESS) == 0, timeout
            )
        # The others exit on the announcement: make sure every one of them has it, and wait
        # (up to the timeout: another graph's tyres would keep a count up) until they are gone.
        self.outputs.end_acked(timeout)
        peers = [topics.tyre_force(w) for w in topics.WHEELS]
        if self.config.use_player:
            peers.append(topics.PLAYER_COMMAND)
        self.inputs.inbox.poll_until(
            lambda: not any(self.count_publishers(t) for t in peers), timeout
        )

    def _diverged(self, k: int, bad: list[tuple[str, float]]) -> int:
        """Stop at step k, whose outputs went non-finite; steps < k stay published.

        Waits until every reader (the recorder) has acknowledged them, as a recorder drains
        what it has received when stopped. Not the recorder's progress: that also counts the
        player's requests, which may lag the step here.
        """
        timeout = self.config.timeout
        kept = f'steps 0 to {k - 1}' if k else 'no step'
        message = f'{divergence_message(k, k * self.dt, bad)}; published {kept}'
        if not self.outputs.steps_acked(timeout):
            message += f' (not all acknowledged by their readers within {timeout:g} s)'
        return self._fail(message)

    def _fail(self, message: str) -> int:
        """Print the chassis' ``error:`` line; the exit code of a failed run."""
        print(f'error: chassis: {message}', file=sys.stderr, flush=True)
        return EXIT_FAILED


def _non_finite(
    state: ChassisState, nxt: ChassisState, ff: TyreForces, rf: TyreForces
) -> list[tuple[str, float]]:
    """The non-finite quantities of a step the chassis sees, in the runner's column order."""
    return non_finite(
        (
            ('u', state.u),
            ('v', state.v),
            ('r', state.r),
            ('ax', nxt.ax),
            ('ay', nxt.ay),
            ('x', state.x),
            ('y', state.y),
            ('yaw', state.yaw),
            ('fx_front', ff.fx),
            ('fy_front', ff.fy),
            ('mz_front', ff.mz),
            ('fx_rear', rf.fx),
            ('fy_rear', rf.fy),
            ('mz_rear', rf.mz),
        )
    )


def main(args: list[str] | None = None) -> int:
    """Entry point of the chassis node (``ros2 run vehicle_sim chassis``); the exit code."""
    return run_node('chassis', ChassisNode, args)


if __name__ == '__main__':
    sys.exit(main())
