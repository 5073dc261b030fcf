"""The balance shift a torque step causes: axle loads, yaw rate, speed and the understeer angle
in windows before and during it, and their text. Windows in s from the step, loads in N.
"""

from __future__ import annotations

from dataclasses import dataclass

from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.analysis.torque_events import (
    TorqueEvent,
    neutral_ratio,
    window_mean,
)
from vehicle_sim.report.case import pct

# Windows relative to a torque step [s]: "before" is the settled state just ahead of it; the
# "during" window skips the first 0.2 s, in which wheel spin and ax settle (the wheel's
# rotational time constant here is a few tens of ms), and ends before speed has changed much.
BEFORE_WINDOW_S = (-0.5, 0.0)
DURING_WINDOW_S = (0.2, 0.7)


@dataclass(frozen=True)
class BalanceShift:
    """Axle loads [N], yaw rate [rad/s], r/(u delta/L) [-] and alpha_f - alpha_r [rad] before
    and during a torque event (windows :data:`BEFORE_WINDOW_S`, :data:`DURING_WINDOW_S`)."""

    event: TorqueEvent
    fz_front_before: float
    fz_front_during: float
    fz_rear_before: float
    fz_rear_during: float
    ax_during: float  # [m/s^2]
    r_before: float
    r_during: float
    u_before: float  # [m/s]
    u_during: float  # [m/s]
    ratio_before: float | None
    ratio_during: float | None
    understeer_angle_before: float
    understeer_angle_during: float


def balance_shift(ts: TimeSeries, event: TorqueEvent, wheelbase: float) -> BalanceShift:
    """Loads and yaw balance before and during ``event``.

    Args:
        ts: The run.
        event: The torque step.
        wheelbase: L [m].

    Returns:
        The window means before and during the step."""
    b0, b1 = (event.time + dt for dt in BEFORE_WINDOW_S)
    d0, d1 = (event.time + dt for dt in DURING_WINDOW_S)
    # The "before" window ends on the sample ahead of the event, not on it.
    b1 -= 0.5 * ts.dt

    def mean(column: str, *, during: bool) -> float:
        return window_mean(ts, column, *((d0, d1) if during else (b0, b1)))

    def angle(*, during: bool) -> float:
        return mean('alpha_front', during=during) - mean('alpha_rear', during=during)

    return BalanceShift(
        event=event,
        fz_front_before=mean('fz_front', during=False),
        fz_front_during=mean('fz_front', during=True),
        fz_rear_before=mean('fz_rear', during=False),
        fz_rear_during=mean('fz_rear', during=True),
        ax_during=mean('ax', during=True),
        r_before=mean('r', during=False),
        r_during=mean('r', during=True),
        u_before=mean('u', during=False),
        u_during=mean('u', during=True),
        ratio_before=neutral_ratio(ts, b0, b1, wheelbase),
        ratio_during=neutral_ratio(ts, d0, d1, wheelbase),
        understeer_angle_before=angle(during=False),
        understeer_angle_during=angle(during=True),
    )


def load_text(s: BalanceShift) -> str:
    """The axle loads [N] before and during the step, and the ax [m/s^2] that moved them."""
    return (
        f'front load {s.fz_front_before:.0f} N -> {s.fz_front_during:.0f} N '
        f'({s.fz_front_during - s.fz_front_before:+.0f} N, '
        f'{pct(s.fz_front_during, s.fz_front_before)}), rear {s.fz_rear_before:.0f} N -> '
        f'{s.fz_rear_during:.0f} N ({s.fz_rear_during - s.fz_rear_before:+.0f} N, '
        f'{pct(s.fz_rear_during, s.fz_rear_before)}) at ax = {s.ax_during:.2f} m/s^2'
    )


def balance_text(s: BalanceShift) -> str:
    """The yaw rate, speed and understeer angle before and during the step, and the verdict."""
    text = (
        f'yaw rate {s.r_before:.4f} -> {s.r_during:.4f} rad/s while u goes '
        f'{s.u_before:.1f} -> {s.u_during:.1f} m/s'
    )
    if s.ratio_before is not None and s.ratio_during is not None:
        way = 'oversteer' if s.ratio_during > s.ratio_before else 'understeer'
        text += (
            f'; relative to the neutral-steer u delta/L the ratio moves {s.ratio_before:.3f} '
            f'-> {s.ratio_during:.3f}, and alpha_f - alpha_r '
            f'{1e3 * s.understeer_angle_before:+.2f} -> {1e3 * s.understeer_angle_during:+.2f} '
            f'mrad: the balance shifts toward {way}'
        )
    return text
