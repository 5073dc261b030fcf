"""The course report: per-case discussion generated from the metrics, summary tables and figures
of the three exercise documents, rendered as one HTML page with relative PNG links.

Groups (by scenario name): ``ex4_*`` exercise 4 (document 000: step steer, braking, RWD/FWD),
``handling_*`` handling study (document 001: linear step steer against the analytic bicycle,
sine sweeps with and without lateral load transfer), ``drag_*`` drag race (document 002: time to
100 m). Every sentence of the discussion is derived from the series and its
:class:`~vehicle_sim.analysis.metrics.Metrics`; nothing is hard-coded per case. SI units
throughout, tyre forces in the wheel frame, loads per axle.
"""

from __future__ import annotations

import html
import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from vehicle_sim.analysis import metrics as metrics_mod
from vehicle_sim.analysis.metrics import Metrics
from vehicle_sim.analysis.plots import decimate
from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.errors import BagError, ParameterError
from vehicle_sim.physics import linear_bicycle
from vehicle_sim.physics.linear_bicycle import HandlingVehicle

GROUPS = ('exercise', 'handling', 'drag')
GROUP_TITLES = {
    'exercise': 'Exercise 4: non-linear bicycle model (document 000)',
    'handling': 'Handling study: linear and non-linear bicycle, vehicles 1 and 2 (document 001)',
    'drag': 'Drag race: time to 100 m, FWD against RWD (document 002)',
    'other': 'Other cases',
}
# Windows relative to a torque step [s]: "before" is the settled state just ahead of it; the
# "during" window skips the first 0.2 s, in which wheel spin and ax settle (the wheel's
# rotational time constant here is a few tens of ms), and ends before speed has changed much.
BEFORE_WINDOW_S = (-0.5, 0.0)
DURING_WINDOW_S = (0.2, 0.7)
# A torque channel change below this is no event [N m].
TORQUE_EVENT_MIN_NM = 1.0
# Below this |tan(alpha)| the lateral stiffness Fy/(Fz tan(alpha)) is not defined [-].
MIN_TAN_ALPHA = 1e-4
# Sweep peaks within 0.5 % with and without load transfer count as "no measurable effect".
CHIRP_SAME_REL = 0.005
# Drag-race times within this [s] are a tie (10 samples at the 1 ms step).
DRAG_TIE_S = 0.01
# A driven axle whose Fx stays below 95 % of T/r is grip-limited; the rest of T/r spins up the
# wheel inertia, which costs I_p a / r^2 ~ 2 % of T/r here at a = 4 m/s^2.
GRIP_LIMITED_FRACTION = 0.95
HANDLING_VEHICLES = {'v1': linear_bicycle.VEHICLE_1, 'v2': linear_bicycle.VEHICLE_2}
INLINE_FIGURES = {
    'exercise': ('slip_angle', 'longitudinal_slip', 'acceleration', 'yaw_rate', 'normal_load',
                 'tyre_forces', 'body_side_slip', 'path'),
    'handling': ('yaw_rate', 'acceleration', 'slip_angle', 'normal_load'),
    'drag': ('longitudinal_velocity', 'longitudinal_slip', 'normal_load', 'tyre_forces'),
    'other': ('slip_angle', 'longitudinal_slip', 'acceleration', 'yaw_rate'),
}  # fmt: skip
DPI = 100


def group_of(name: str) -> str:
    """Report group of a case name: exercise, handling, drag or other."""
    if name.startswith('ex4_'):
        return 'exercise'
    if name.startswith('handling_'):
        return 'handling'
    if name.startswith('drag_'):
        return 'drag'
    return 'other'


@dataclass(frozen=True)
class CaseInfo:
    """What the report needs besides the series.

    wheelbase L [m] (neutral-steer reference); mu [-] tyre friction (None: saturation from the
    force peak); radius_front, radius_rear [m] rolling radii (None: unknown, no T/r estimate).
    """

    name: str
    description: str = ''
    wheelbase: float = 3.0
    mu: float | None = None
    radius_front: float | None = None
    radius_rear: float | None = None

    @property
    def group(self) -> str:
        return group_of(self.name)


@dataclass(frozen=True)
class CaseResult:
    """One analysed case: its info, series, metrics, discussion paragraphs and figure files."""

    info: CaseInfo
    ts: TimeSeries
    metrics: Metrics
    discussion: tuple[str, ...]
    figures: tuple[Path, ...] = ()

    @property
    def name(self) -> str:
        return self.info.name


# ------------------------------------------------------------------------- helpers


def window_mean(ts: TimeSeries, column: str, t0: float, t1: float) -> float:
    """Mean of ``column`` over samples with t0 < t <= t1 [s] (the nearest sample if none)."""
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


def side_slip_peak(ts: TimeSeries) -> float:
    """Largest |beta| = |atan2(v, u)| [rad] while moving faster than the spin speed floor."""
    moving = np.hypot(ts['u'], ts['v']) > metrics_mod.SPIN_MIN_SPEED
    beta = np.abs(metrics_mod.side_slip(ts))[moving]
    return float(np.max(beta)) if beta.size else 0.0


def neutral_ratio(ts: TimeSeries, t0: float, t1: float, wheelbase: float) -> float | None:
    """Mean yaw rate over (t0, t1] divided by the kinematic u delta / L over it [-]."""
    r = window_mean(ts, 'r', t0, t1)
    reference = metrics_mod.neutral_yaw_rate(
        window_mean(ts, 'u', t0, t1), window_mean(ts, 'steering_angle', t0, t1), wheelbase
    )
    return r / reference if abs(reference) > 1e-9 else None


def lateral_stiffness(ts: TimeSeries, wheel: str, t0: float, t1: float) -> float | None:
    """Axle lateral force per unit load and slip, mean Fy / (mean Fz tan(mean alpha)) [1/rad].

    For a brush tyre in its linear range this is 2 c_p a^2 / Fz, independent of the load, so a
    drop under drive torque is the combined-slip loss of lateral force. None for tiny alpha.
    """
    tan_alpha = math.tan(window_mean(ts, f'alpha_{wheel}', t0, t1))
    fz = window_mean(ts, f'fz_{wheel}', t0, t1)
    if abs(tan_alpha) < MIN_TAN_ALPHA or fz <= metrics_mod.FZ_MIN_N:
        return None
    return window_mean(ts, f'fy_{wheel}', t0, t1) / (fz * tan_alpha)


def _pct(new: float, old: float) -> str:
    return f'{100.0 * (new - old) / abs(old):+.0f} %' if abs(old) > 1e-12 else 'n/a'


def _s(value: float | None, fmt: str = '.2f') -> str:
    return '-' if value is None else format(value, fmt)


def _cap(text: str) -> str:
    return text[:1].upper() + text[1:]


# ------------------------------------------------------------------------- exercise 4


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
            f'The car spins: |beta| exceeds {metrics_mod.SPIN_BETA_RAD:g} rad at '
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

    def mean(column: str, during: bool) -> float:
        return window_mean(ts, column, *((d0, d1) if during else (b0, b1)))

    def angle(during: bool) -> float:
        return mean('alpha_front', during) - mean('alpha_rear', during)

    return BalanceShift(
        event=event,
        fz_front_before=mean('fz_front', False),
        fz_front_during=mean('fz_front', True),
        fz_rear_before=mean('fz_rear', False),
        fz_rear_during=mean('fz_rear', True),
        ax_during=mean('ax', True),
        r_before=mean('r', False),
        r_during=mean('r', True),
        u_before=mean('u', False),
        u_during=mean('u', True),
        ratio_before=neutral_ratio(ts, b0, b1, wheelbase),
        ratio_during=neutral_ratio(ts, d0, d1, wheelbase),
        understeer_angle_before=angle(False),
        understeer_angle_during=angle(True),
    )


def _load_text(s: BalanceShift) -> str:
    return (
        f'front load {s.fz_front_before:.0f} N -> {s.fz_front_during:.0f} N '
        f'({s.fz_front_during - s.fz_front_before:+.0f} N, '
        f'{_pct(s.fz_front_during, s.fz_front_before)}), rear {s.fz_rear_before:.0f} N -> '
        f'{s.fz_rear_during:.0f} N ({s.fz_rear_during - s.fz_rear_before:+.0f} N, '
        f'{_pct(s.fz_rear_during, s.fz_rear_before)}) at ax = {s.ax_during:.2f} m/s^2'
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


def braking_text(ts: TimeSeries, event: TorqueEvent, wheelbase: float) -> str:
    """How braking load transfer moves the loads and the yaw balance (numbers from the series)."""
    s = balance_shift(ts, event, wheelbase)
    kf = window_mean(ts, 'kappa_front', *(event.time + dt for dt in DURING_WINDOW_S))
    kr = window_mean(ts, 'kappa_rear', *(event.time + dt for dt in DURING_WINDOW_S))
    text = (
        f'Brake torque step to {event.value:.0f} N m at t = {event.time:.2f} s. Deceleration '
        f'moves load forward: {_load_text(s)}. Longitudinal slip front {kf:.4f}, rear {kr:.4f}. '
        f'{_cap(_balance_text(s))}.'
    )
    if s.ratio_before is not None and s.ratio_during is not None:
        if s.ratio_during > s.ratio_before:
            text += (" The loaded front tyre gains cornering stiffness (a brush tyre's grows "
                     'with Fz) while the unloaded rear loses it, so the rear needs a larger '
                     'slip angle than before: braking in a bend makes the car more willing to '
                     'turn in (lift-off/brake oversteer).')  # fmt: skip
        else:
            text += (
                ' The front, although more loaded, spends grip on the braking force '
                '(75 % of the torque) and the balance moves toward understeer.'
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
            f'({_pct(e.stiffness_driven_during, e.stiffness_driven_before)})'
        )
        if e.stiffness_other_before is not None and e.stiffness_other_during is not None:
            text += (
                f", the undriven {other} axle's {e.stiffness_other_before:.1f} -> "
                f'{e.stiffness_other_during:.1f} 1/rad '
                f'({_pct(e.stiffness_other_during, e.stiffness_other_before)})'
            )
        parts.append(
            text + f'; driven-axle Fy {e.fy_driven_before:.0f} N -> {e.fy_driven_during:.0f} N.'
        )
    parts.append(_cap(_balance_text(e.shift)) + '.')
    parts.append(f'Yaw rate at the end of the run: {e.r_end:.4f} rad/s.')
    return ' '.join(parts)


def discuss_exercise(ts: TimeSeries, m: Metrics, info: CaseInfo) -> list[str]:
    """Paragraphs for one exercise-4 style case (step steer, braking or drive)."""
    paragraphs = [steady_text(m, ts)]
    brake = torque_event(ts, 'brake_torque')
    drive = torque_event(ts, 'drive_torque')
    if brake is not None:
        paragraphs.append(braking_text(ts, brake, info.wheelbase))
    if drive is not None:
        paragraphs.append(drive_text(ts, drive, info))
    paragraphs.append(saturation_text(m, ts))
    return paragraphs


def compare_drive_text(results: Sequence[CaseResult]) -> list[str]:
    """RWD against FWD at each drive-torque level present among ``results``."""
    by_torque: dict[float, dict[str, DriveEffect]] = {}
    cases: dict[tuple[float, str], CaseResult] = {}
    for res in results:
        event = torque_event(res.ts, 'drive_torque')
        if event is None:
            continue
        effect = drive_effect(res.ts, event, res.info)
        by_torque.setdefault(round(event.value), {})[effect.driven] = effect
        cases[(round(event.value), effect.driven)] = res
    paragraphs = []
    for torque, pair in sorted(by_torque.items()):
        if set(pair) != {'front', 'rear'}:
            continue
        rwd, fwd = pair['rear'], pair['front']
        lines = []
        for label, e in (('RWD', rwd), ('FWD', fwd)):
            m = cases[(torque, e.driven)].metrics
            sat = m.saturation_time_front if e.driven == 'front' else m.saturation_time_rear
            load = e.shift.fz_front_during if e.driven == 'front' else e.shift.fz_rear_during
            text = (
                f'{label}: driven-axle load {load:.0f} N, '
                f'r/(u delta/L) {_s(e.shift.ratio_during, ".3f")} just after the step'
            )
            text += (f', driven axle saturates at {sat:.2f} s' if sat is not None
                     else ', driven axle does not saturate')  # fmt: skip
            text += f', spin at {m.spin_time:.2f} s' if m.spin_time is not None else ', no spin'
            lines.append(text)
        text = f'{torque:.0f} N m: ' + '; '.join(lines) + '.'
        if rwd.shift.ratio_during is not None and fwd.shift.ratio_during is not None:
            more = 'FWD' if fwd.shift.ratio_during < rwd.shift.ratio_during else 'RWD'
            text += (f' {more} turns less for the same steer (more understeer): drive torque '
                     'costs the driven axle lateral grip, which at the front reduces the '
                     'yaw moment and at the rear increases it.')  # fmt: skip
        text += (" Load transfer to the rear under acceleration raises the RWD axle's load "
                 "and lowers the FWD axle's, so at equal torque the FWD front runs out of "
                 'traction first.')  # fmt: skip
        paragraphs.append(text)
    return paragraphs


# ------------------------------------------------------------------------- handling


def handling_key(name: str) -> tuple[str, str, int, bool] | None:
    """(vehicle 'v1'|'v2', 'step'|'chirp', speed [m/s], load transfer) from a handling name."""
    match = re.fullmatch(r'handling_(v\d+)_(step|chirp)_u(\d+)(_lt)?', name)
    if match is None:
        return None
    return match.group(1), match.group(2), int(match.group(3)), match.group(4) is not None


@dataclass(frozen=True)
class YawPoint:
    """One steady step-steer result: speed [m/s], steer [rad], simulated and analytic r [rad/s]."""

    case: str
    vehicle: str
    speed: float
    steer: float
    yaw_rate: float
    yaw_rate_analytic: float | None

    @property
    def error_pct(self) -> float | None:
        if self.yaw_rate_analytic is None or abs(self.yaw_rate_analytic) < 1e-12:
            return None
        return 100.0 * (self.yaw_rate - self.yaw_rate_analytic) / self.yaw_rate_analytic


def analytic_yaw_rate(vehicle: HandlingVehicle, speed: float, steer: float) -> float | None:
    """r = delta u / (L + K u^2) [rad/s]; None above an oversteering vehicle's critical speed."""
    try:
        return steer * linear_bicycle.steady_state_yaw_gain(vehicle, speed)
    except ParameterError:  # at or above the critical speed, or u <= 0: no steady state
        return None


def yaw_points(results: Sequence[CaseResult]) -> list[YawPoint]:
    """Steady yaw rate of every handling step case, with the analytic value of its vehicle."""
    points = []
    for res in results:
        key = handling_key(res.name)
        if key is None or key[1] != 'step' or key[0] not in HANDLING_VEHICLES:
            continue
        m = res.metrics
        analytic = analytic_yaw_rate(HANDLING_VEHICLES[key[0]], m.speed, m.steering_angle)
        points.append(
            YawPoint(res.name, key[0], m.speed, m.steering_angle, m.yaw_rate_steady, analytic)
        )
    return sorted(points, key=lambda p: (p.vehicle, p.speed))


def vehicle_text(label: str, vehicle: HandlingVehicle) -> str:
    """Understeer gradient and characteristic / critical speed of a handling vehicle."""
    k = linear_bicycle.understeer_gradient(vehicle)
    text = f'Vehicle {label[1:]}: understeer gradient K = {k * 1e3:.3f} mrad/(m/s^2) '
    u_char = linear_bicycle.characteristic_speed(vehicle)
    u_crit = linear_bicycle.critical_speed(vehicle)
    if u_char is not None:
        text += (f'(understeer); characteristic speed sqrt(L/K) = {u_char:.1f} m/s, where the '
                 'yaw gain u/(L + K u^2) peaks at half the neutral-steer value u/L.')  # fmt: skip
    elif u_crit is not None:
        text += f'(oversteer); critical speed sqrt(-L/K) = {u_crit:.1f} m/s.'
    else:
        text += '(neutral steer).'
    return text


def handling_text(points: Sequence[YawPoint]) -> list[str]:
    """Per-vehicle comparison of the simulated steady yaw rates with the analytic curve."""
    paragraphs = []
    for label, vehicle in HANDLING_VEHICLES.items():
        mine = [p for p in points if p.vehicle == label]
        text = vehicle_text(label, vehicle)
        errors = [abs(p.error_pct) for p in mine if p.error_pct is not None]
        if mine:
            peak = max(mine, key=lambda p: p.yaw_rate)
            text += (
                f' Simulated step steer at {len(mine)} speeds '
                f'({mine[0].speed:.0f}-{mine[-1].speed:.0f} m/s): the largest steady yaw rate, '
                f'{peak.yaw_rate:.4f} rad/s, is at {peak.speed:.0f} m/s'
            )
            if errors:
                text += f'; largest deviation from the analytic curve {max(errors):.2f} %'
            text += '.'
        paragraphs.append(text)
    return paragraphs


@dataclass(frozen=True)
class ChirpRow:
    """Peaks of one sine sweep pair: peak |ay| [m/s^2] and |r| [rad/s] without / with lateral
    load transfer (None where that case is missing)."""

    vehicle: str
    speed: int
    ay_plain: float | None
    ay_lt: float | None
    r_plain: float | None
    r_lt: float | None
    cases: tuple[str, ...]


def chirp_rows(results: Sequence[CaseResult]) -> list[ChirpRow]:
    """One row per (vehicle, speed) of the handling chirp cases."""
    table: dict[tuple[str, int], dict[bool, CaseResult]] = {}
    for res in results:
        key = handling_key(res.name)
        if key is not None and key[1] == 'chirp':
            table.setdefault((key[0], key[2]), {})[key[3]] = res

    def peak(res: CaseResult | None, column: str) -> float | None:
        return None if res is None else float(np.max(np.abs(res.ts[column])))

    rows = []
    for (vehicle, speed), pair in sorted(table.items()):
        plain, lt = pair.get(False), pair.get(True)
        rows.append(ChirpRow(
            vehicle, speed, peak(plain, 'ay'), peak(lt, 'ay'), peak(plain, 'r'), peak(lt, 'r'),
            tuple(pair[k].name for k in sorted(pair)),
        ))  # fmt: skip
    return rows


def chirp_text(rows: Sequence[ChirpRow]) -> list[str]:
    """What lateral load transfer does to the sweep peaks."""
    paragraphs = []
    for row in rows:
        if row.ay_plain is None or row.ay_lt is None or row.r_plain is None or row.r_lt is None:
            continue
        text = (
            f'Vehicle {row.vehicle[1:]} at {row.speed} m/s, without -> with lateral load '
            f'transfer: peak |ay| {row.ay_plain:.3f} -> {row.ay_lt:.3f} m/s^2 '
            f'({_pct(row.ay_lt, row.ay_plain)}), peak |r| {row.r_plain:.4f} -> {row.r_lt:.4f} '
            f'rad/s ({_pct(row.r_lt, row.r_plain)}).'
        )
        change = abs(row.ay_lt - row.ay_plain) / max(abs(row.ay_plain), 1e-12)
        if change < CHIRP_SAME_REL:
            text += (' No measurable effect: the axle force is the same when load moves from '
                     'the inner to the outer tyre, i.e. the tyre force is proportional to its '
                     'load (no load sensitivity), as long as no wheel lifts off.')  # fmt: skip
        elif row.ay_lt < row.ay_plain:
            text += (' Load transfer lowers the peaks: the outer tyre gains less lateral force '
                     "than the inner one loses (degressive load sensitivity), so the axle's "
                     'capacity drops.')  # fmt: skip
        else:
            text += ' Load transfer raises the peaks here.'
        paragraphs.append(text)
    return paragraphs


# ------------------------------------------------------------------------- drag race


def drag_key(name: str) -> tuple[str, str] | None:
    """(layout 'fwd'|'rwd', surface) from a drag case name."""
    match = re.fullmatch(r'drag_(fwd|rwd)_([a-z0-9]+)', name)
    return None if match is None else (match.group(1), match.group(2))


@dataclass(frozen=True)
class DragRow:
    """One surface: time to 100 m [s] FWD and RWD (None: missing or never reached)."""

    surface: str
    fwd: float | None
    rwd: float | None

    @property
    def faster(self) -> str | None:
        if self.fwd is None or self.rwd is None:
            return None
        if abs(self.fwd - self.rwd) < DRAG_TIE_S:
            return 'tie'
        return 'FWD' if self.fwd < self.rwd else 'RWD'


def drag_rows(results: Sequence[CaseResult]) -> list[DragRow]:
    """Rows in the order dry, wet, ice, then any other surface."""
    table: dict[str, dict[str, CaseResult]] = {}
    for res in results:
        key = drag_key(res.name)
        if key is not None:
            table.setdefault(key[1], {})[key[0]] = res
    order = {'dry': 0, 'wet': 1, 'ice': 2}
    rows = []
    for surface in sorted(table, key=lambda s: (order.get(s, 9), s)):
        pair = table[surface]
        rows.append(DragRow(
            surface,
            pair['fwd'].metrics.time_to_100m if 'fwd' in pair else None,
            pair['rwd'].metrics.time_to_100m if 'rwd' in pair else None,
        ))  # fmt: skip
    return rows


def _driven(name: str) -> str:
    key = drag_key(name)
    return 'front' if key is not None and key[0] == 'fwd' else 'rear'


@dataclass(frozen=True)
class DragRun:
    """A drag run up to 100 m (or its end): time [s], driven axle, mean loads [N] (static =
    first sample), mean driven slip [-], mean driven Fx/Fz [-], mean ax [m/s^2] and the share
    of the time the driven axle is grip-limited: Fx below :data:`GRIP_LIMITED_FRACTION` of the
    drive torque over the rolling radius (None without a radius)."""

    time_to_100m: float | None
    driven: str
    fz_driven: float
    fz_driven_static: float
    fz_front_static: float
    fz_rear_static: float
    transfer_to_rear: float  # [N] mean rear load minus static rear load
    kappa: float
    fx_per_fz: float
    ax: float
    grip_limited_share: float | None


def drag_run(res: CaseResult) -> DragRun:
    """Summary of one drag case from its series."""
    ts, m = res.ts, res.metrics
    driven = _driven(res.name)
    t0 = float(ts.t[0])
    t_end = m.time_to_100m if m.time_to_100m is not None else float(ts.t[-1])
    fz = window_mean(ts, f'fz_{driven}', t0, t_end)
    share = None
    radius = res.info.radius_front if driven == 'front' else res.info.radius_rear
    if radius:
        inside = ts.t <= t_end
        demand = ts['drive_torque'][inside] / radius
        driving = demand > TORQUE_EVENT_MIN_NM
        short = ts[f'fx_{driven}'][inside] < GRIP_LIMITED_FRACTION * demand
        share = float(np.mean(short[driving])) if np.any(driving) else None
    return DragRun(
        time_to_100m=m.time_to_100m,
        driven=driven,
        fz_driven=fz,
        fz_driven_static=float(ts[f'fz_{driven}'][0]),
        fz_front_static=float(ts['fz_front'][0]),
        fz_rear_static=float(ts['fz_rear'][0]),
        transfer_to_rear=window_mean(ts, 'fz_rear', t0, t_end) - float(ts['fz_rear'][0]),
        kappa=window_mean(ts, f'kappa_{driven}', t0, t_end),
        fx_per_fz=window_mean(ts, f'fx_{driven}', t0, t_end) / fz if fz > 0 else math.nan,
        ax=window_mean(ts, 'ax', t0, t_end),
        grip_limited_share=share,
    )


def drag_case_text(res: CaseResult) -> str:
    """Time to 100 m and what the driven axle did on the way."""
    d = drag_run(res)
    reach = (f'reaches 100 m in {d.time_to_100m:.3f} s' if d.time_to_100m is not None
             else f'does not reach 100 m within {res.ts.t[-1]:.1f} s')  # fmt: skip
    text = (
        f'The car {reach}. Driven ({d.driven}) axle up to then: mean load {d.fz_driven:.0f} N '
        f'(static {d.fz_driven_static:.0f} N, {_pct(d.fz_driven, d.fz_driven_static)}; '
        f'{d.transfer_to_rear:+.0f} N moved to the rear on average at mean ax {d.ax:.2f} '
        f'm/s^2), mean slip {d.kappa:.3f}, mean Fx/Fz {d.fx_per_fz:.3f}'
    )
    if d.grip_limited_share is not None:
        text += (f', grip-limited (Fx < {100 * GRIP_LIMITED_FRACTION:.0f} % of T/r) '
                 f'{100 * d.grip_limited_share:.0f} % of the time')  # fmt: skip
    return text + '.'


def drag_text(results: Sequence[CaseResult]) -> list[str]:
    """Which layout is faster on each surface, and why, from the loads and slips."""
    by_name = {r.name: r for r in results}
    paragraphs = []
    for row in drag_rows(results):
        if row.faster is None or row.fwd is None or row.rwd is None:
            continue
        fwd = drag_run(by_name[f'drag_fwd_{row.surface}'])
        rwd = drag_run(by_name[f'drag_rwd_{row.surface}'])
        text = (
            f'{_cap(row.surface)}: FWD {row.fwd:.3f} s, RWD {row.rwd:.3f} s; '
            + (f'equal within {DRAG_TIE_S:.2f} s. ' if row.faster == 'tie'
               else f'{row.faster} is faster by {abs(row.fwd - row.rwd):.3f} s. ')
            + f'Mean driven-axle load FWD {fwd.fz_driven:.0f} N, RWD {rwd.fz_driven:.0f} N '
            f'(static front {fwd.fz_front_static:.0f} N, rear {fwd.fz_rear_static:.0f} N; '
            f'acceleration moves {fwd.transfer_to_rear:+.0f} N (FWD) and '
            f'{rwd.transfer_to_rear:+.0f} N (RWD) to the rear); mean driven slip FWD '
            f'{fwd.kappa:.3f}, RWD {rwd.kappa:.3f}.'
        )  # fmt: skip
        limited = [d.grip_limited_share for d in (fwd, rwd) if d.grip_limited_share is not None]
        if row.faster == 'tie':
            text += (
                ' Both transmit the same force: the torque, not the grip, limits the '
                'acceleration for most of the run'
            )
            text += (
                f' (grip-limited FWD {100 * limited[0]:.0f} %, RWD '
                f'{100 * limited[1]:.0f} % of the time).'
                if len(limited) == 2
                else '.'
            )
        else:
            win, lose = (fwd, rwd) if row.faster == 'FWD' else (rwd, fwd)
            if win.fz_driven > lose.fz_driven:
                text += (
                    f' Traction decides: the {row.faster} driven axle carries more load '
                    f'({win.fz_driven:.0f} N against {lose.fz_driven:.0f} N), so it '
                    'transmits more force at the same friction coefficient.'
                )
                if row.faster == 'RWD':
                    text += (' Load transfer to the rear under acceleration is what gives the '
                             'RWD car that extra load.')  # fmt: skip
                else:
                    text += (' Load transfer to the rear under acceleration helps RWD, but the '
                             'front-heavy static split outweighs it here.')  # fmt: skip
            else:
                text += (
                    f' {row.faster} is faster although its driven axle carries less load; '
                    'the difference comes from elsewhere (wheel spin-up, slip).'
                )
        paragraphs.append(text)
    return paragraphs


def drag_saturation_text(res: CaseResult) -> str:
    """Traction limit of the driven axle (a drag race has no lateral balance to speak of)."""
    driven = _driven(res.name)
    m = res.metrics
    t_sat = m.saturation_time_front if driven == 'front' else m.saturation_time_rear
    if t_sat is None:
        return f'The driven ({driven}) axle never reaches its friction limit.'
    return (f'The driven ({driven}) axle first reaches its friction limit at t = {t_sat:.2f} s '
            '(driven wheels spinning up).')  # fmt: skip


# ------------------------------------------------------------------------- cases


def discuss(ts: TimeSeries, m: Metrics, info: CaseInfo) -> list[str]:
    """Discussion paragraphs of one case, chosen by its group."""
    group = info.group
    if group == 'drag':
        res = CaseResult(info, ts, m, ())
        return [drag_case_text(res), drag_saturation_text(res)]
    key = handling_key(info.name)
    if group == 'handling' and key is not None:
        vehicle = HANDLING_VEHICLES.get(key[0])
        paragraphs = []
        if key[1] == 'step':
            paragraphs.append(steady_text(m, ts))
            if vehicle is not None:
                analytic = analytic_yaw_rate(vehicle, m.speed, m.steering_angle)
                if analytic is not None:
                    paragraphs.append(
                        f'Linear bicycle (analytic): r = delta u/(L + K u^2) = {analytic:.4f} '
                        f'rad/s; simulated {m.yaw_rate_steady:.4f} rad/s '
                        f'({_pct(m.yaw_rate_steady, analytic)}).'
                    )
        else:
            paragraphs.append(
                f'Sine sweep at u = {m.speed:.1f} m/s'
                f'{" with" if key[3] else " without"} lateral load transfer: peak |ay| '
                f'{m.peak_abs_ay:.2f} m/s^2, peak |r| {float(np.max(np.abs(ts["r"]))):.4f} '
                f'rad/s, peak |alpha| front {m.peak_abs_alpha_front:.4f} rad, rear '
                f'{m.peak_abs_alpha_rear:.4f} rad.'
            )
        paragraphs.append(saturation_text(m, ts))
        return paragraphs
    return discuss_exercise(ts, m, info)


def analyse_case(info: CaseInfo, ts: TimeSeries, figures: Sequence[Path] = ()) -> CaseResult:
    """Metrics (with the case's wheelbase and mu) and discussion of one run."""
    m = metrics_mod.compute(ts, wheelbase=info.wheelbase, mu=info.mu)
    return CaseResult(info, ts, m, tuple(discuss(ts, m, info)), tuple(figures))


# ------------------------------------------------------------------------- summary figures


def _figure(title: str) -> Figure:
    fig = Figure(figsize=(8.0, 4.5), dpi=DPI, layout='constrained')
    FigureCanvasAgg(fig)
    fig.suptitle(title)
    return fig


def _save(fig: Figure, path: Path) -> Path:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path)
    except OSError as err:
        raise BagError(f'{path}: cannot write figure: {err}') from err
    return path


def yaw_rate_figure(points: Sequence[YawPoint], path: Path) -> Path:
    """Steady yaw rate against speed for both vehicles: simulation (markers) and the analytic
    linear bicycle delta u/(L + K u^2) (lines) at each vehicle's steer angle."""
    fig = _figure('Steady-state yaw rate against speed (step steer)')
    ax = fig.subplots()
    for k, (label, vehicle) in enumerate(HANDLING_VEHICLES.items()):
        mine = [p for p in points if p.vehicle == label]
        if not mine:
            continue
        steer = float(np.median([p.steer for p in mine]))
        speeds = np.linspace(0.5, max(60.0, max(p.speed for p in mine) * 1.1), 300)
        analytic = [analytic_yaw_rate(vehicle, float(u), steer) for u in speeds]
        curve = np.array([np.nan if a is None else a for a in analytic])
        ax.plot(speeds, curve, '-', color=f'C{k}', lw=1.2,
                label=f'vehicle {label[1:]} analytic (delta = {steer:.3f} rad)')  # fmt: skip
        ax.plot([p.speed for p in mine], [p.yaw_rate for p in mine], 'o', color=f'C{k}',
                label=f'vehicle {label[1:]} simulated')  # fmt: skip
        u_char = linear_bicycle.characteristic_speed(vehicle)
        if u_char is not None:
            ax.axvline(u_char, color=f'C{k}', ls=':', lw=1.0,
                       label=f'vehicle {label[1:]} u_char = {u_char:.1f} m/s')  # fmt: skip
    ax.set_xlabel('u [m/s]')
    ax.set_ylabel('steady yaw rate r [rad/s]')
    ax.grid(True, alpha=0.3)
    ax.legend(loc='best', fontsize='small')
    return _save(fig, path)


def overlay_figure(
    runs: Sequence[tuple[TimeSeries, str]], columns: Sequence[tuple[str, str]], title: str,
    path: Path, x: str = 't', xlabel: str = 't [s]',
    ylims: dict[str, tuple[float, float]] | None = None,
) -> Path:  # fmt: skip
    """One panel per (column, ylabel), every run overlaid, against ``x``; ``ylims`` fixes the
    y range of the named columns."""
    fig = _figure(title)
    fig.set_figheight(2.4 * len(columns) + 0.6)
    axes = fig.subplots(len(columns), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (column, ylabel) in zip(axes, columns, strict=True):
        for k, (ts, label) in enumerate(runs):
            xs, ys = decimate(ts[x] if x != 't' else ts.t, ts[column])
            ax.plot(xs, ys, ('-', '--', ':', '-.')[k % 4], color=f'C{k}', lw=1.2, label=label)
        ax.set_ylabel(ylabel)
        if ylims and column in ylims:
            ax.set_ylim(*ylims[column])
        ax.grid(True, alpha=0.3)
        ax.legend(loc='best', fontsize='small')
    axes[-1].set_xlabel(xlabel)
    return _save(fig, path)


def _distance(ts: TimeSeries, t_end: float | None) -> TimeSeries:
    """Forward distance x - x0 [m] and u [m/s], up to ``t_end`` [s] (None: the whole run)."""
    keep = ts.t <= (ts.t[-1] if t_end is None else t_end)
    return TimeSeries(
        {'t': ts.t[keep], 'distance': (ts['x'] - ts['x'][0])[keep], 'u': ts['u'][keep]},
        ts.source,
    )


# ------------------------------------------------------------------------- HTML


@dataclass
class Section:
    """One group of the report: summary paragraphs, tables, figures and its cases."""

    group: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[tuple[str, list[str], list[list[str]]]] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    cases: list[CaseResult] = field(default_factory=list)


def _table(caption: str, header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    head = ''.join(f'<th>{html.escape(h)}</th>' for h in header)
    body = ''.join(
        '<tr>' + ''.join(f'<td>{html.escape(c)}</td>' for c in row) + '</tr>' for row in rows
    )
    return f'<table><caption>{html.escape(caption)}</caption><tr>{head}</tr>{body}</table>'


def _img(path: Path, out_dir: Path) -> str:
    src = Path(os.path.relpath(path, out_dir)).as_posix()
    alt = html.escape(path.stem.replace('_', ' '))
    return f'<figure><img src="{html.escape(src)}" alt="{alt}" loading="lazy"></figure>'


def _case_html(res: CaseResult, out_dir: Path) -> str:
    inline = INLINE_FIGURES.get(res.info.group, INLINE_FIGURES['other'])
    shown = sorted((p for p in res.figures if p.stem in inline),
                   key=lambda p: inline.index(p.stem))  # fmt: skip
    others = [p for p in res.figures if p.stem not in inline]
    parts = [f'<section class="case" id="{html.escape(res.name)}">',
             f'<h3>{html.escape(res.name)}</h3>']  # fmt: skip
    if res.info.description:
        parts.append(f'<p class="desc">{html.escape(res.info.description)}</p>')
    parts += [f'<p>{html.escape(p)}</p>' for p in res.discussion]
    rows = [[n, metrics_mod.format_value(v), u] for n, v, u in res.metrics.table()]
    parts.append('<details><summary>metrics</summary>'
                 + _table('', ['metric', 'value', 'unit'], rows) + '</details>')  # fmt: skip
    parts.append('<div class="figs">' + ''.join(_img(p, out_dir) for p in shown) + '</div>')
    if others:
        links = ', '.join(
            f'<a href="{html.escape(Path(os.path.relpath(p, out_dir)).as_posix())}">'
            f'{html.escape(p.stem)}</a>'
            for p in others
        )
        parts.append(f'<p class="more">More figures: {links}</p>')
    parts.append('</section>')
    return '\n'.join(parts)


CSS = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; line-height: 1.4; }
table { border-collapse: collapse; margin: 1em 0; }
td, th { border: 1px solid #bbb; padding: 2px 8px; text-align: right; }
th { background: #eee; }
caption { font-weight: bold; text-align: left; }
.figs { display: flex; flex-wrap: wrap; gap: 4px; }
figure { margin: 0; }
figure img { width: 540px; }
.case { border-top: 1px solid #ccc; margin-top: 1.5em; }
.desc { color: #555; font-style: italic; }
"""


def render_html(sections: Sequence[Section], out_dir: Path, title: str, notes: str = '') -> str:
    """The whole page; image paths relative to ``out_dir`` (where the HTML goes)."""
    parts = [
        '<!DOCTYPE html>', '<html><head><meta charset="utf-8">',
        f'<title>{html.escape(title)}</title><style>{CSS}</style></head><body>',
        f'<h1>{html.escape(title)}</h1>',
    ]  # fmt: skip
    if notes:
        parts.append(f'<p>{html.escape(notes)}</p>')
    parts.append('<ul>' + ''.join(
        f'<li><a href="#group-{s.group}">{html.escape(GROUP_TITLES[s.group])}</a> '
        f'({len(s.cases)} cases)</li>' for s in sections) + '</ul>')  # fmt: skip
    for section in sections:
        parts.append(f'<h2 id="group-{section.group}">'
                     f'{html.escape(GROUP_TITLES[section.group])}</h2>')  # fmt: skip
        parts += [f'<p>{html.escape(p)}</p>' for p in section.paragraphs]
        parts += [_table(*t) for t in section.tables]
        parts.append('<div class="figs">'
                     + ''.join(_img(p, out_dir) for p in section.figures) + '</div>')  # fmt: skip
        parts += [_case_html(res, out_dir) for res in section.cases]
    parts.append('</body></html>')
    return '\n'.join(parts) + '\n'


def build_sections(results: Sequence[CaseResult], out_dir: Path) -> list[Section]:
    """Group the cases, add the cross-case tables and figures (written under out_dir/summary)."""
    summary = out_dir / 'summary'
    sections = []
    for group in (*GROUPS, 'other'):
        cases = [r for r in results if r.info.group == group]
        if not cases:
            continue
        section = Section(group, cases=cases)
        if group == 'exercise':
            section.tables.append((
                'Exercise 4 cases',
                ['case', 'r steady [rad/s]', 'verdict', 'peak |ay| [m/s^2]',
                 'front sat. [s]', 'rear sat. [s]', 'spin [s]'],
                [[r.name, f'{r.metrics.yaw_rate_steady:.4f}', r.metrics.steer_verdict,
                  f'{r.metrics.peak_abs_ay:.2f}', _s(r.metrics.saturation_time_front),
                  _s(r.metrics.saturation_time_rear), _s(r.metrics.spin_time)] for r in cases],
            ))  # fmt: skip
            section.paragraphs += compare_drive_text(cases)
        elif group == 'handling':
            points = yaw_points(cases)
            section.paragraphs += handling_text(points)
            if points:
                section.figures.append(yaw_rate_figure(points, summary / 'yaw_rate_vs_speed.png'))
                section.tables.append((
                    'Steady yaw rate: simulation against the linear bicycle',
                    ['case', 'u [m/s]', 'delta [rad]', 'r sim [rad/s]', 'r analytic [rad/s]',
                     'error [%]'],
                    [[p.case, f'{p.speed:.1f}', f'{p.steer:.4f}', f'{p.yaw_rate:.4f}',
                      _s(p.yaw_rate_analytic, '.4f'), _s(p.error_pct, '.2f')] for p in points],
                ))  # fmt: skip
            section.tables.append((
                'Handling vehicles (linear bicycle)',
                ['vehicle', 'K [mrad/(m/s^2)]', 'u_char [m/s]', 'u_crit [m/s]'],
                [[label, f'{1e3 * linear_bicycle.understeer_gradient(v):.3f}',
                  _s(linear_bicycle.characteristic_speed(v), '.1f'),
                  _s(linear_bicycle.critical_speed(v), '.1f')]
                 for label, v in HANDLING_VEHICLES.items()],
            ))  # fmt: skip
            rows = chirp_rows(cases)
            if rows:
                section.paragraphs += chirp_text(rows)
                section.tables.append((
                    'Sine sweeps: peaks without / with lateral load transfer',
                    ['vehicle', 'u [m/s]', 'peak |ay| [m/s^2]', 'peak |ay| LT',
                     'peak |r| [rad/s]', 'peak |r| LT'],
                    [[row.vehicle, str(row.speed), _s(row.ay_plain), _s(row.ay_lt),
                      _s(row.r_plain, '.4f'), _s(row.r_lt, '.4f')] for row in rows],
                ))  # fmt: skip
                by_name = {r.name: r for r in cases}
                for row in rows:
                    runs = [(by_name[c].ts, 'with LT' if c.endswith('_lt') else 'without LT')
                            for c in row.cases]  # fmt: skip
                    section.figures.append(overlay_figure(
                        runs, [('r', 'r [rad/s]'), ('ay', 'ay [m/s^2]')],
                        f'Sine sweep, vehicle {row.vehicle[1:]}, u = {row.speed} m/s',
                        summary / f'chirp_{row.vehicle}_u{row.speed}.png',
                    ))  # fmt: skip
        elif group == 'drag':
            rows = drag_rows(cases)
            section.tables.append((
                'Time to 100 m [s]', ['surface', 'FWD', 'RWD', 'faster'],
                [[row.surface, _s(row.fwd), _s(row.rwd), row.faster or '-'] for row in rows],
            ))  # fmt: skip
            section.paragraphs += drag_text(cases)
            # Show the race itself: up to a little past the slowest car's 100 m.
            times = [r.metrics.time_to_100m for r in cases if r.metrics.time_to_100m is not None]
            t_end = 1.15 * max(times) if times else None
            section.figures.append(overlay_figure(
                [(_distance(r.ts, t_end), r.name) for r in cases],
                [('distance', 'x - x0 [m]'), ('u', 'u [m/s]')], 'Drag race (100 m)',
                summary / 'drag_distance.png', ylims={'distance': (0.0, 120.0)},
            ))  # fmt: skip
        sections.append(section)
    return sections


def write_report(
    results: Sequence[CaseResult], out_dir: str | Path, title: str = 'vehicle_sim course report',
    notes: str = '',
) -> Path:  # fmt: skip
    """Write ``out_dir/report.html`` (and the summary figures); returns the HTML path."""
    out = Path(out_dir)
    sections = build_sections(results, out)
    path = out / 'report.html'
    try:
        out.mkdir(parents=True, exist_ok=True)
        path.write_text(render_html(sections, out, title, notes), encoding='utf-8')
    except OSError as err:
        raise BagError(f'{path}: cannot write report: {err}') from err
    return path
