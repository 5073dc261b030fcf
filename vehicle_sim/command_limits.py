"""Limits of the steer, drive and brake commands: one definition for live and scenario commands.

The chassis node checks every live command against them (its ``max_drive_torque`` /
``max_brake_torque`` parameters default to the constants here) and scenarios are checked
against them when loaded. Pure Python, no ROS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .physics.chassis import ChassisParams

MAX_DRIVE_TORQUE_NM = 20000.0  # default largest accepted |drive torque| command [N m]
MAX_BRAKE_TORQUE_NM = 20000.0  # default largest accepted brake torque command [N m]


@dataclass(frozen=True)
class CommandLimits:
    """Accepted command ranges: |steer| [rad], |drive| [N m], brake in [0, max] [N m]."""

    max_steering_angle: float
    max_drive_torque: float = MAX_DRIVE_TORQUE_NM
    max_brake_torque: float = MAX_BRAKE_TORQUE_NM

    @classmethod
    def of(cls, chassis: ChassisParams) -> CommandLimits:
        """The default limits of a vehicle (its ``chassis.max_steering_angle``)."""
        return cls(chassis.max_steering_angle)

    def problem(self, channel: str, value: float) -> str:
        """Why ``value`` is not accepted on ``channel`` ('' if it is)."""
        if not math.isfinite(value):
            return 'not a finite number'
        if channel == 'steering_angle' and abs(value) > self.max_steering_angle:
            return f'|steer| must be <= max_steering_angle = {self.max_steering_angle} rad'
        if channel == 'drive_torque' and abs(value) > self.max_drive_torque:
            return f'|drive torque| must be <= max_drive_torque = {self.max_drive_torque} N m'
        if channel == 'brake_torque' and not 0.0 <= value <= self.max_brake_torque:
            return f'brake torque must be in [0, max_brake_torque = {self.max_brake_torque}] N m'
        return ''
