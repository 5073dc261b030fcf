"""A torque step of a run and the means around it: the step's onset, means over windows before
and during it, the neutral-steer ratio and an axle's lateral stiffness in a window. Times in s,
forces in N, torques in N m, angles in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vehicle_sim.analysis.metrics import FZ_MIN_N, neutral_yaw_rate
from vehicle_sim.analysis.timeseries import TimeSeries

# A torque channel change below this is no event [N m].
TORQUE_EVENT_MIN_NM = 1.0
# Below this |tan(alpha)| the lateral stiffness Fy/(Fz tan(alpha)) is not defined [-].
MIN_TAN_ALPHA = 1e-4


def window_mean(ts: TimeSeries, column: str, t0: float, t1: float) -> float:
    """Mean of ``column`` over samples with t0 < t <= t1 [s] (the nearest sample if none).

    Args:
        ts: The run.
        column: The column averaged.
        t0: Start of the window [s] (excluded).
        t1: End of the window [s] (included).

    Returns:
        The mean, in the column's unit."""
    t = ts.t
    mask = (t > t0) & (t <= t1)
    if not np.any(mask):
        return float(ts[column][int(np.argmin(np.abs(t - t1)))])
    return float(np.mean(ts[column][mask]))


@dataclass(frozen=True)
class TorqueEvent:
    """First change of a torque channel: onset time [s] and the value it settles at [N m]."""

    channel: str
    time: float
    value: float


def torque_event(ts: TimeSeries, channel: str) -> TorqueEvent | None:
    """The first change of ``channel`` (drive_torque or brake_torque) by more than
    :data:`TORQUE_EVENT_MIN_NM` from its initial value; None if it never changes."""
    if channel not in ts:
        return None
    torque = ts[channel]
    moved = np.nonzero(np.abs(torque - torque[0]) > TORQUE_EVENT_MIN_NM)[0]
    if moved.size == 0:
        return None
    return TorqueEvent(channel, float(ts.t[int(moved[0])]), float(torque[-1]))


def neutral_ratio(ts: TimeSeries, t0: float, t1: float, wheelbase: float) -> float | None:
    """Mean yaw rate over (t0, t1] divided by the kinematic u delta / L over it [-].

    Args:
        ts: The run.
        t0: Start of the window [s] (excluded).
        t1: End of the window [s] (included).
        wheelbase: L [m].

    Returns:
        r / (u delta / L) [-], or None without steer."""
    r = window_mean(ts, 'r', t0, t1)
    reference = neutral_yaw_rate(
        window_mean(ts, 'u', t0, t1), window_mean(ts, 'steering_angle', t0, t1), wheelbase
    )
    return r / reference if abs(reference) > 1e-9 else None


def lateral_stiffness(ts: TimeSeries, wheel: str, t0: float, t1: float) -> float | None:
    """Axle lateral force per unit load and slip, mean Fy / (mean Fz tan(mean alpha)) [1/rad].

    For a brush tyre in its linear range this is 2 c_p a^2 / Fz, independent of the load, so a
    drop under drive torque is the combined-slip loss of lateral force. None for tiny alpha.

    Args:
        ts: The run.
        wheel: 'front' or 'rear'.
        t0: Start of the window [s] (excluded).
        t1: End of the window [s] (included).

    Returns:
        The stiffness [1/rad], or None."""
    tan_alpha = math.tan(window_mean(ts, f'alpha_{wheel}', t0, t1))
    fz = window_mean(ts, f'fz_{wheel}', t0, t1)
    if abs(tan_alpha) < MIN_TAN_ALPHA or fz <= FZ_MIN_N:
        return None
    return window_mean(ts, f'fy_{wheel}', t0, t1) / (fz * tan_alpha)
