"""Sampled-control timing, the synchronous-controller protocol as a pure piece.

Every step k with ``k % period == 0`` is a control tick: each controller gets the observation of
step k (:func:`~vehicle_sim.control.interface.observe`) and answers. The answer to tick k is
applied from step ``k + delay`` on (1 <= delay; default delay = period, a sampled controller
with one period of computation delay), until the next answer takes over. Per channel, a NaN
answer leaves the scenario's events in force; where a controller and the events command the
same channel, the controller wins. Several controllers are merged in their listed order: a
later controller's value replaces an earlier one's on a channel both command.

Steps 0 .. delay - 1 run on the scenario's events alone (no answer is applied yet). A graph
chassis reproduces a run by calling :meth:`Schedule.submit` with the merged answers of tick k and
:meth:`Schedule.commands` for each step it begins, the same calls the in-process runner makes.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass

from ..errors import ScenarioError, shown
from ..physics.chassis import Commands
from .interface import NOTHING, ControlOutput

DEFAULT_PERIOD = 10  # steps: 100 Hz at dt = 1 ms
MAX_STEPS = 1000  # largest period or delay [steps]


@dataclass(frozen=True)
class ControlTiming:
    """Control period and delay [steps]; ``delay`` None = equal to the period."""

    period: int = DEFAULT_PERIOD
    delay: int | None = None

    def __post_init__(self) -> None:
        for name, value in (('control_period', self.period), ('control_delay', self.delay)):
            if value is None and name == 'control_delay':
                continue
            if (
                isinstance(value, bool)
                or not isinstance(value, int)
                or not 1 <= value <= MAX_STEPS
            ):
                raise ScenarioError(
                    f'{name} = {shown(value)}: must be a whole number of steps in [1, {MAX_STEPS}]'
                )

    @property
    def steps_of_delay(self) -> int:
        """The delay [steps] in force."""
        return self.period if self.delay is None else self.delay

    def is_tick(self, k: int) -> bool:
        """Whether step ``k`` is a control tick."""
        return k % self.period == 0


def override(events: Commands, answer: ControlOutput) -> Commands:
    """The commands of a step: the answer's channels that are not NaN, else the events'."""
    steer, drive, brake = answer
    return Commands(
        events.steering_angle if math.isnan(steer) else steer,
        events.drive_torque if math.isnan(drive) else drive,
        events.brake_torque if math.isnan(brake) else brake,
    )


def merge(answers: Iterable[ControlOutput]) -> ControlOutput:
    """One answer from several, in order: a later non-NaN value replaces an earlier one."""
    merged = list(NOTHING)
    for answer in answers:
        for i, value in enumerate(answer):
            if not math.isnan(value):
                merged[i] = value
    return ControlOutput(*merged)


class Schedule:
    """Holds submitted answers until their step comes, then keeps the latest one in force."""

    def __init__(self, timing: ControlTiming) -> None:
        self.delay = timing.steps_of_delay
        self.pending: deque[tuple[int, ControlOutput]] = deque()
        self.held = NOTHING

    def submit(self, tick: int, answer: ControlOutput) -> None:
        """The (merged) answer to tick ``tick``; ticks come in increasing order."""
        self.pending.append((tick + self.delay, answer))

    def commands(self, k: int, events: Commands) -> Commands:
        """The commands of step k (steps in increasing order), given the events' commands."""
        pending = self.pending
        while pending and pending[0][0] <= k:
            self.held = pending.popleft()[1]
        return override(events, self.held)
