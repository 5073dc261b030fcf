"""Longitudinal control: PI on the speed error to one wheel torque, split to drive and brake.

tau = kp e + I, e = u_target(t) - u [m/s]; tau >= 0 is drive torque (brake 0), tau < 0 brake
torque -tau (drive 0); tau is limited to [-max_brake_torque, max_drive_torque]. The integral
I advances by ki e T_s per tick (T_s = the control period [s]).

Anti-windup by conditional integration (clamping): a tick whose new integral would push the
unlimited tau further past the limit it is at is not integrated. Chosen over back-calculation
because it needs no tracking gain to tune, keeps I bounded by the limits (|I| <= limit +
kp |e|), and recovers at once when the error changes sign.

Throttle release: from the first tick with odom x >= ``release_x`` [m] on, the answer is drive 0
and brake 0 (coasting), as a driver releases the accelerator on entering the ISO 3888-2 track.
Why: holding the speed through a limit manoeuvre puts drive torque on an axle that already uses
its whole friction (the PI sees the cornering drag as a speed error and winds the torque up), and
on a rear-driven car that spins it (handling vehicle 1 at 55 km/h: docs/guide/manoeuvres.md).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass

from .interface import ControlOutput, Observation


@dataclass(frozen=True)
class SpeedProfile:
    """Target speed: linear between the (t [s], u [m/s]) points, held before and after."""

    points: tuple[tuple[float, float], ...]

    @classmethod
    def constant(cls, speed: float) -> SpeedProfile:
        """The profile holding ``speed`` [m/s] throughout."""
        return cls(((0.0, speed),))

    @classmethod
    def of(cls, points: Sequence[Sequence[float]]) -> SpeedProfile:
        """The profile through (t [s], u [m/s]) ``points``, sorted by t."""
        return cls(tuple((float(t), float(u)) for t, u in points))

    def at(self, t: float) -> float:
        """Target speed [m/s] at sim time ``t`` [s]."""
        pts = self.points
        i = bisect_right([p[0] for p in pts], t)
        if i == 0:
            return pts[0][1]
        if i == len(pts):
            return pts[-1][1]
        (t0, u0), (t1, u1) = pts[i - 1], pts[i]
        return u0 + (u1 - u0) * (t - t0) / (t1 - t0)


@dataclass(frozen=True)
class SpeedControllerParams:
    """Gains kp [N m / (m/s)], ki [N m / m], torque limits [N m] (total at the wheels) and the
    odom x [m] from which the controller coasts (inf: never)."""

    kp: float = 1000.0
    ki: float = 300.0
    max_drive_torque: float = 4000.0
    max_brake_torque: float = 8000.0
    release_x: float = math.inf


def pi_step(
    integral: float, error: float, p: SpeedControllerParams, sample_time: float
) -> tuple[float, float]:
    """(limited torque tau [N m], next integral) of one tick with conditional integration.

    Args:
        integral: The integral of the speed error [m].
        error: Speed error [m/s].
        p: The gains and torque limits.
        sample_time: Tick [s].

    Returns:
        (Torque [N m], next integral [m])."""
    candidate = integral + p.ki * error * sample_time
    raw = p.kp * error + candidate
    if (raw > p.max_drive_torque and error > 0.0) or (raw < -p.max_brake_torque and error < 0.0):
        candidate = integral  # integrating would only wind up past the limit
        raw = p.kp * error + candidate
    return min(max(raw, -p.max_brake_torque), p.max_drive_torque), candidate


class SpeedController:
    """A :class:`~vehicle_sim.control.interface.Controller` of the drive and brake channels."""

    def __init__(
        self,
        profile: SpeedProfile,
        params: SpeedControllerParams,
        sample_time: float,
        name: str = 'speed_controller',
    ) -> None:
        self.profile, self.params, self.sample_time, self.name = profile, params, sample_time, name
        self.integral = 0.0
        self.released = False

    def reset(self) -> None:
        """Clear the integral state and the throttle release."""
        self.integral = 0.0
        self.released = False

    def update(self, obs: Observation) -> ControlOutput:
        """Drive or brake torque [N m] from the PI law on the speed error (0 and 0 once
        released); steering left NaN."""
        self.released = self.released or obs.x >= self.params.release_x
        if self.released:  # latched: a car sliding back past release_x keeps coasting
            return ControlOutput(drive_torque=0.0, brake_torque=0.0)
        error = self.profile.at(obs.t) - obs.u
        tau, self.integral = pi_step(self.integral, error, self.params, self.sample_time)
        if math.copysign(1.0, tau) > 0.0:
            return ControlOutput(drive_torque=tau, brake_torque=0.0)
        return ControlOutput(drive_torque=0.0, brake_torque=-tau)
