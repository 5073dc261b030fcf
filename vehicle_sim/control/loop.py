"""Controllers in the loop of a run: ticks, observations, limit checks and the schedule."""

from __future__ import annotations

from collections.abc import Sequence

from ..command_limits import CommandLimits
from ..errors import SimulationError
from ..physics.chassis import ChassisState, Commands
from .interface import CHANNELS, Controller, ControlOutput, Observation, dt_ns_of, observe
from .timing import ControlTiming, Schedule, merge


def answer_problem(
    name: str, tick: int, dt_ns: int, answer: ControlOutput, limits: CommandLimits, via: str = ''
) -> str:
    """Why a controller's answer is refused ('' if it is not): NaN is allowed (not commanding);
    any other value must lie within the command limits. ``via``: where it came from (a topic),
    named in the message.

    Args:
        name: The controller.
        tick: Tick index.
        dt_ns: Step [ns] (the tick's time in the message).
        answer: The answer (steer [rad], drive and brake torque [N m]).
        limits: The command limits.
        via: Where the answer came from.

    Returns:
        The problem, '' if none."""
    for channel, value in zip(CHANNELS, answer, strict=True):
        if value != value:  # NaN: the channel is not commanded
            continue
        problem = limits.problem(channel, value)
        if problem:
            return (
                f'controller {name!r} answered tick {tick} (t = {tick * dt_ns / 1e9:.9g} s)'
                f'{f" on {via}" if via else ""} with {channel} = {value!r}: {problem}'
            )
    return ''


def tick_answer(controller: Controller, tick: int, dt_ns: int, obs: Observation) -> ControlOutput:
    """``controller``'s answer to the tick whose odometry is ``obs``: the one place a shipped
    law's failure (SimulationError, or arithmetic that failed) becomes an error naming the
    controller, the tick and why, in both runners.

    Args:
        controller: The controller.
        tick: Tick's step index.
        dt_ns: Step [ns] (the tick's time in the message).
        obs: The tick's observation.

    Returns:
        The answer.

    Raises:
        SimulationError: The controller could not compute its answer."""
    try:
        return controller.update(obs)
    except (SimulationError, ArithmeticError) as err:
        raise SimulationError(
            f'controller {controller.name!r} could not answer tick {tick} '
            f'(t = {tick * dt_ns / 1e9:.9g} s): {err}'
        ) from err


class ClosedLoop:
    """Runs ``controllers`` on the ticks of ``timing``; :meth:`commands` per step, in order."""

    def __init__(
        self,
        controllers: Sequence[Controller],
        timing: ControlTiming,
        dt: float,
        limits: CommandLimits,
    ) -> None:
        self.controllers, self.timing, self.limits = tuple(controllers), timing, limits
        self.dt_ns = dt_ns_of(dt)
        self.schedule = Schedule(timing)
        for controller in self.controllers:
            controller.reset()

    def commands(self, k: int, state: ChassisState, events: Commands) -> Commands:
        """The commands of step k from the body state at k and the events' commands of k.

        Args:
            k: Step index.
            state: Body state at step k.
            events: The scenario events' commands of step k.

        Returns:
            The commands applied at step k.

        Raises:
            SimulationError: A controller's answer is out of the command limits, or it could
                not compute one."""
        if k % self.timing.period == 0:
            obs = observe(k, self.dt_ns, state)
            answers = []
            for controller in self.controllers:
                answer = tick_answer(controller, k, self.dt_ns, obs)
                problem = answer_problem(controller.name, k, self.dt_ns, answer, self.limits)
                if problem:
                    raise SimulationError(problem)
                answers.append(answer)
            self.schedule.submit(k, merge(answers))
        return self.schedule.commands(k, events)
