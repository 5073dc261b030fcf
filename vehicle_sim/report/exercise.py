"""Exercise 4 (document 000): step steer, braking, RWD/FWD drive steps; per-case discussion and
the RWD against FWD comparison, every statement chosen by and quoting the series."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vehicle_sim.analysis.metrics import SPIN_BETA_RAD, Metrics, side_slip_peak
from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.analysis.torque_events import (
    TorqueEvent,
    torque_event,
    window_mean,
)
from vehicle_sim.report.balance import DURING_WINDOW_S, balance_shift, balance_text, load_text
from vehicle_sim.report.case import CaseInfo, Section, cap, opt
from vehicle_sim.report.drive import compare_drive_text, drive_text


def saturation_text(m: Metrics, ts: TimeSeries) -> str:
    """Which axle saturates first and when, what that does to the balance, and any spin."""
    front, rear = m.saturation_time_front, m.saturation_time_rear
    parts: list[str] = []
    if front is None and rear is None:
        parts.append(
            f'Neither axle saturates (peak |alpha| front {m.peak_abs_alpha_front:.4f} rad, '
            f'rear {m.peak_abs_alpha_rear:.4f} rad; peak |ay| {m.peak_abs_ay:.2f} m/s^2): '
            'both tyres stay on the rising part of their curves.'
        )
    else:
        first = 'front' if rear is None or (front is not None and front <= rear) else 'rear'
        t_first = front if first == 'front' else rear
        other, t_other = ('rear', rear) if first == 'front' else ('front', front)
        text = f'The {first} axle saturates first, at t = {t_first:.2f} s'
        text += (
            f'; the {other} follows at t = {t_other:.2f} s.'
            if t_other is not None
            else f'; the {other} axle never does.'
        )
        if first == 'front':
            text += (
                ' With the front out of grip first the car cannot raise its yaw rate any '
                'further: it pushes wide (limit understeer)'
            )
            text += (
                f'; once the rear saturates too (t = {t_other:.2f} s) the balance tips '
                'into oversteer.'
                if t_other is not None and m.spin_time is not None
                else '.'
            )
        else:
            text += (
                ' With the rear out of grip first the rear slides out: the car oversteers '
                'and the yaw rate diverges.'
            )
        parts.append(text)
    if m.spin_time is not None:
        parts.append(
            f'The car spins: |beta| exceeds {SPIN_BETA_RAD:g} rad at '
            f't = {m.spin_time:.2f} s (peak |beta| {side_slip_peak(ts):.2f} rad).'
        )
    else:
        parts.append(f'No spin (peak |beta| {side_slip_peak(ts):.3f} rad).')
    return ' '.join(parts)


def steady_text(m: Metrics, ts: TimeSeries) -> str:
    """The steady step-steer response against the neutral-steer reference."""
    if m.steer_step_time is None or m.yaw_rate_neutral is None:
        return 'No steer step in this run.'
    u_step = float(np.interp(m.steer_step_time, ts.t, ts['u']))
    text = (
        f'Steer step of {m.steering_angle:.3f} rad at t = {m.steer_step_time:.2f} s from '
        f'u = {u_step:.1f} m/s: '
    )
    if m.spin_time is not None and m.spin_time <= m.response_end_time:
        return text + (
            f'no steady state is reached: the car spins at t = {m.spin_time:.2f} s '
            f'and ends at u = {float(ts["u"][-1]):.1f} m/s.'
        )
    ratio = m.yaw_rate_steady / m.yaw_rate_neutral
    text += (
        f'steady yaw rate {m.yaw_rate_steady:.4f} rad/s against the neutral-steer '
        f'u delta/L = {m.yaw_rate_neutral:.4f} rad/s (ratio {ratio:.3f}, {m.steer_verdict})'
    )
    if m.rise_time is not None:
        text += f', rise time {m.rise_time:.3f} s, overshoot {m.overshoot_pct or 0.0:.1f} %'
    return text + '.'


def braking_text(ts: TimeSeries, event: TorqueEvent, info: CaseInfo) -> str:
    """How braking load transfer moves the loads and the yaw balance (numbers from the series,
    the front brake share from the vehicle).

    Args:
        ts: The run.
        event: The brake-torque step.
        info: The case's vehicle facts.

    Returns:
        The paragraph."""
    s = balance_shift(ts, event, info.wheelbase)
    kf = window_mean(ts, 'kappa_front', *(event.time + dt for dt in DURING_WINDOW_S))
    kr = window_mean(ts, 'kappa_rear', *(event.time + dt for dt in DURING_WINDOW_S))
    text = (
        f'Brake torque step to {event.value:.0f} N m at t = {event.time:.2f} s. Deceleration '
        f'moves load forward: {load_text(s)}. Longitudinal slip front {kf:.4f}, rear {kr:.4f}. '
        f'{cap(balance_text(s))}.'
    )
    if s.ratio_before is not None and s.ratio_during is not None:
        if s.ratio_during > s.ratio_before:
            text += (
                " The loaded front tyre gains cornering stiffness (a brush tyre's grows "
                'with Fz) while the unloaded rear loses it, so the rear needs a larger '
                'slip angle than before: braking in a bend makes the car more willing to '
                'turn in (lift-off/brake oversteer).'
            )
        else:
            share = (
                f' ({100 * info.brake_bias_front:.0f} % of the torque)'
                if info.brake_bias_front is not None
                else ''
            )
            text += (
                f' The front, although more loaded, spends grip on the braking force{share} '
                'and the balance moves toward understeer.'
            )
    return text


def discuss(ts: TimeSeries, m: Metrics, info: CaseInfo) -> list[str]:
    """Paragraphs for one exercise-4 style case (step steer, braking or drive).

    Args:
        ts: The run.
        m: Its metrics.
        info: The case's vehicle facts.

    Returns:
        The paragraphs."""
    paragraphs = [steady_text(m, ts)]
    brake = torque_event(ts, 'brake_torque')
    drive = torque_event(ts, 'drive_torque')
    if brake is not None:
        paragraphs.append(braking_text(ts, brake, info))
    if drive is not None:
        paragraphs.append(drive_text(ts, drive, info))
    paragraphs.append(saturation_text(m, ts))
    return paragraphs


def summarise(section: Section, summary: Path) -> None:
    """The exercise table and the RWD/FWD comparison (no summary figures: ``summary`` unused)."""
    cases = section.cases
    section.tables.append((
        'Exercise 4 cases',
        ['case', 'r steady [rad/s]', 'verdict', 'peak |ay| [m/s^2]',
         'front sat. [s]', 'rear sat. [s]', 'spin [s]'],
        [[r.name, f'{r.metrics.yaw_rate_steady:.4f}', r.metrics.steer_verdict,
          f'{r.metrics.peak_abs_ay:.2f}', opt(r.metrics.saturation_time_front),
          opt(r.metrics.saturation_time_rear), opt(r.metrics.spin_time)] for r in cases],
    ))  # fmt: skip
    section.paragraphs += compare_drive_text(cases)
