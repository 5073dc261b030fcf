"""Exercise 4 (document 000): step steer, braking, RWD/FWD drive steps; per-case discussion and
the RWD against FWD comparison, every statement chosen by and quoting the series."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vehicle_sim.analysis.metrics import (
    SPIN_BETA_RAD,
    Metrics,
    TorqueEvent,
    lateral_stiffness,
    neutral_ratio,
    side_slip_peak,
    torque_event,
    window_mean,
)
from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.report.case import CaseInfo, CaseResult, Section, cap, opt, pct

# Windows relative to a torque step [s]: "before" is the settled state just ahead of it; the
# "during" window skips the first 0.2 s, in which wheel spin and ax settle (the wheel's
# rotational time constant here is a few tens of ms), and ends before speed has changed much.
BEFORE_WINDOW_S = (-0.5, 0.0)
DURING_WINDOW_S = (0.2, 0.7)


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
        text += (f'; the {other} follows at t = {t_other:.2f} s.' if t_other is not None
                 else f'; the {other} axle never does.')  # fmt: skip
        if first == 'front':
            text += (' With the front out of grip first the car cannot raise its yaw rate any '
                     'further: it pushes wide (limit understeer)')  # fmt: skip
            text += (f'; once the rear saturates too (t = {t_other:.2f} s) the balance tips '
                     'into oversteer.' if t_other is not None and m.spin_time is not None
                     else '.')  # fmt: skip
        else:
            text += (' With the rear out of grip first the rear slides out: the car oversteers '
                     'and the yaw rate diverges.')  # fmt: skip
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
        return text + (f'no steady state is reached: the car spins at t = {m.spin_time:.2f} s '
                       f'and ends at u = {float(ts["u"][-1]):.1f} m/s.')  # fmt: skip
    ratio = m.yaw_rate_steady / m.yaw_rate_neutral
    text += (
        f'steady yaw rate {m.yaw_rate_steady:.4f} rad/s against the neutral-steer '
        f'u delta/L = {m.yaw_rate_neutral:.4f} rad/s (ratio {ratio:.3f}, {m.steer_verdict})'
    )
    if m.rise_time is not None:
        text += f', rise time {m.rise_time:.3f} s, overshoot {m.overshoot_pct or 0.0:.1f} %'
    return text + '.'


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
    """Loads and yaw balance before and during ``event``."""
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


def _load_text(s: BalanceShift) -> str:
    return (
        f'front load {s.fz_front_before:.0f} N -> {s.fz_front_during:.0f} N '
        f'({s.fz_front_during - s.fz_front_before:+.0f} N, '
        f'{pct(s.fz_front_during, s.fz_front_before)}), rear {s.fz_rear_before:.0f} N -> '
        f'{s.fz_rear_during:.0f} N ({s.fz_rear_during - s.fz_rear_before:+.0f} N, '
        f'{pct(s.fz_rear_during, s.fz_rear_before)}) at ax = {s.ax_during:.2f} m/s^2'
    )


def _balance_text(s: BalanceShift) -> str:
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


def braking_text(ts: TimeSeries, event: TorqueEvent, info: CaseInfo) -> str:
    """How braking load transfer moves the loads and the yaw balance (numbers from the series,
    the front brake share from the vehicle)."""
    s = balance_shift(ts, event, info.wheelbase)
    kf = window_mean(ts, 'kappa_front', *(event.time + dt for dt in DURING_WINDOW_S))
    kr = window_mean(ts, 'kappa_rear', *(event.time + dt for dt in DURING_WINDOW_S))
    text = (
        f'Brake torque step to {event.value:.0f} N m at t = {event.time:.2f} s. Deceleration '
        f'moves load forward: {_load_text(s)}. Longitudinal slip front {kf:.4f}, rear {kr:.4f}. '
        f'{cap(_balance_text(s))}.'
    )
    if s.ratio_before is not None and s.ratio_during is not None:
        if s.ratio_during > s.ratio_before:
            text += (" The loaded front tyre gains cornering stiffness (a brush tyre's grows "
                     'with Fz) while the unloaded rear loses it, so the rear needs a larger '
                     'slip angle than before: braking in a bend makes the car more willing to '
                     'turn in (lift-off/brake oversteer).')  # fmt: skip
        else:
            share = (f' ({100 * info.brake_bias_front:.0f} % of the torque)'
                     if info.brake_bias_front is not None else '')  # fmt: skip
            text += (
                f' The front, although more loaded, spends grip on the braking force{share} '
                'and the balance moves toward understeer.'
            )
    return text


@dataclass(frozen=True)
class DriveEffect:
    """Drive-torque effect on the driven axle (named from the forces, not the case name)."""

    shift: BalanceShift
    driven: str  # 'front' | 'rear'
    kappa_during: float  # [-] mean driven-axle slip in the during window
    kappa_peak: float  # [-] peak |kappa| of the driven axle after the event
    fx_required: float | None  # [N] T / r of the driven axle
    grip: float | None  # [N] mu * Fz of the driven axle, during window
    stiffness_driven_before: float | None  # [1/rad], see lateral_stiffness
    stiffness_driven_during: float | None
    stiffness_other_before: float | None
    stiffness_other_during: float | None
    fy_driven_before: float  # [N]
    fy_driven_during: float  # [N]
    r_end: float  # [rad/s] yaw rate at the end of the run


def drive_effect(ts: TimeSeries, event: TorqueEvent, info: CaseInfo) -> DriveEffect:
    """Driven axle, its slip, combined-slip loss of lateral force and traction margin."""
    shift = balance_shift(ts, event, info.wheelbase)
    b0, b1 = (event.time + dt for dt in BEFORE_WINDOW_S)
    b1 -= 0.5 * ts.dt
    d0, d1 = (event.time + dt for dt in DURING_WINDOW_S)
    fx_front = window_mean(ts, 'fx_front', d0, d1)
    fx_rear = window_mean(ts, 'fx_rear', d0, d1)
    driven = 'front' if fx_front > fx_rear else 'rear'
    other = 'rear' if driven == 'front' else 'front'
    after = ts.t >= event.time
    radius = info.radius_front if driven == 'front' else info.radius_rear
    fz = window_mean(ts, f'fz_{driven}', d0, d1)
    return DriveEffect(
        shift=shift,
        driven=driven,
        kappa_during=window_mean(ts, f'kappa_{driven}', d0, d1),
        kappa_peak=float(np.max(np.abs(ts[f'kappa_{driven}'][after]))),
        fx_required=event.value / radius if radius else None,
        grip=info.mu * fz if info.mu is not None else None,
        stiffness_driven_before=lateral_stiffness(ts, driven, b0, b1),
        stiffness_driven_during=lateral_stiffness(ts, driven, d0, d1),
        stiffness_other_before=lateral_stiffness(ts, other, b0, b1),
        stiffness_other_during=lateral_stiffness(ts, other, d0, d1),
        fy_driven_before=window_mean(ts, f'fy_{driven}', b0, b1),
        fy_driven_during=window_mean(ts, f'fy_{driven}', d0, d1),
        r_end=float(ts['r'][-1]),
    )


def drive_text(ts: TimeSeries, event: TorqueEvent, info: CaseInfo) -> str:
    """Drive step: load transfer, driven-axle slip, combined-slip loss, traction limit."""
    e = drive_effect(ts, event, info)
    layout = 'FWD' if e.driven == 'front' else 'RWD'
    other = 'rear' if e.driven == 'front' else 'front'
    parts = [
        f'Drive torque step to {event.value:.0f} N m at t = {event.time:.2f} s on the '
        f'{e.driven} axle ({layout}). Acceleration moves load rearward: {_load_text(e.shift)}.'
    ]
    if e.fx_required is not None and e.grip is not None:
        share = e.fx_required / e.grip
        verdict = (
            'more than the tyre can give: the driven wheel spins up'
            if share > 1.0
            else f'{100 * share:.0f} % of it, leaving only '
            f'{100 * math.sqrt(max(1.0 - share * share, 0.0)):.0f} % of mu Fz for cornering '
            '(friction circle)'
        )
        parts.append(
            f'The {e.driven} axle must transmit T/r = {e.fx_required:.0f} N against a grip of '
            f'mu Fz = {e.grip:.0f} N, {verdict}.'
        )
    parts.append(
        f'Longitudinal slip of the driven ({e.driven}) axle: {e.kappa_during:.4f} on average '
        f'{DURING_WINDOW_S[0]:g}-{DURING_WINDOW_S[1]:g} s after the step, peak '
        f'{e.kappa_peak:.3f}.'
    )
    if e.stiffness_driven_before is not None and e.stiffness_driven_during is not None:
        text = (
            f'Combined slip: the {e.driven} lateral force per unit load and slip angle, '
            f'Fy/(Fz tan alpha), goes {e.stiffness_driven_before:.1f} -> '
            f'{e.stiffness_driven_during:.1f} 1/rad '
            f'({pct(e.stiffness_driven_during, e.stiffness_driven_before)})'
        )
        if e.stiffness_other_before is not None and e.stiffness_other_during is not None:
            text += (
                f", the undriven {other} axle's {e.stiffness_other_before:.1f} -> "
                f'{e.stiffness_other_during:.1f} 1/rad '
                f'({pct(e.stiffness_other_during, e.stiffness_other_before)})'
            )
        parts.append(
            text + f'; driven-axle Fy {e.fy_driven_before:.0f} N -> {e.fy_driven_during:.0f} N.'
        )
    parts.append(cap(_balance_text(e.shift)) + '.')
    parts.append(f'Yaw rate at the end of the run: {e.r_end:.4f} rad/s.')
    return ' '.join(parts)


def discuss(ts: TimeSeries, m: Metrics, info: CaseInfo) -> list[str]:
    """Paragraphs for one exercise-4 style case (step steer, braking or drive)."""
    paragraphs = [steady_text(m, ts)]
    brake = torque_event(ts, 'brake_torque')
    drive = torque_event(ts, 'drive_torque')
    if brake is not None:
        paragraphs.append(braking_text(ts, brake, info))
    if drive is not None:
        paragraphs.append(drive_text(ts, drive, info))
    paragraphs.append(saturation_text(m, ts))
    return paragraphs


Drive = tuple[DriveEffect, Metrics]


def _drive_pairs(results: Sequence[CaseResult]) -> dict[int, dict[str, Drive]]:
    """Drive effect and metrics of each drive case by torque [N m] and driven axle."""
    pairs: dict[int, dict[str, Drive]] = {}
    for res in results:
        event = torque_event(res.ts, 'drive_torque')
        if event is None:
            continue
        effect = drive_effect(res.ts, event, res.info)
        pairs.setdefault(round(event.value), {})[effect.driven] = (effect, res.metrics)
    return pairs


def _driven_saturation(e: DriveEffect, m: Metrics) -> float | None:
    return m.saturation_time_front if e.driven == 'front' else m.saturation_time_rear


def _driven_load(e: DriveEffect) -> float:
    return e.shift.fz_front_during if e.driven == 'front' else e.shift.fz_rear_during


def _layout_text(label: str, e: DriveEffect, m: Metrics) -> str:
    sat = _driven_saturation(e, m)
    text = (
        f'{label}: driven-axle load {_driven_load(e):.0f} N, '
        f'r/(u delta/L) {opt(e.shift.ratio_during, ".3f")} just after the step'
    )
    text += (f', driven axle saturates at {sat:.2f} s' if sat is not None
             else ', driven axle does not saturate')  # fmt: skip
    return text + (f', spin at {m.spin_time:.2f} s' if m.spin_time is not None else ', no spin')


def _traction_text(rwd: Drive, fwd: Drive) -> str:
    """Which driven axle the load transfer favours and which one saturates first, if any."""
    if _driven_load(rwd[0]) <= _driven_load(fwd[0]):
        return ''
    text = (" Load transfer to the rear under acceleration raises the RWD axle's load and "
            "lowers the FWD axle's")  # fmt: skip
    t_fwd, t_rwd = _driven_saturation(*fwd), _driven_saturation(*rwd)
    if t_fwd is not None and (t_rwd is None or t_fwd < t_rwd):
        return text + ', so at equal torque the FWD front runs out of traction first.'
    return text + '.'


def compare_drive_text(results: Sequence[CaseResult]) -> list[str]:
    """RWD against FWD at each drive-torque level present among ``results``."""
    paragraphs = []
    for torque, pair in sorted(_drive_pairs(results).items()):
        if set(pair) != {'front', 'rear'}:
            continue
        rwd, fwd = pair['rear'], pair['front']
        lines = [_layout_text(label, *p) for label, p in (('RWD', rwd), ('FWD', fwd))]
        text = f'{torque:.0f} N m: ' + '; '.join(lines) + '.'
        r_rwd, r_fwd = rwd[0].shift.ratio_during, fwd[0].shift.ratio_during
        if r_rwd is not None and r_fwd is not None:
            if r_fwd < r_rwd:
                text += (' FWD turns less for the same steer (more understeer): drive torque '
                         'costs the driven axle lateral grip, which at the front reduces the '
                         'yaw moment and at the rear increases it.')  # fmt: skip
            else:
                text += ' RWD turns less for the same steer (more understeer).'
        paragraphs.append(text + _traction_text(rwd, fwd))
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
