"""Exercise 4's drive-torque steps: what the step does to the driven axle (load, slip, lateral
stiffness, force) and the RWD / FWD comparison. Forces in N, torques in N m, times in s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vehicle_sim.analysis.metrics import Metrics
from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.analysis.torque_events import (
    TorqueEvent,
    lateral_stiffness,
    torque_event,
    window_mean,
)
from vehicle_sim.report.balance import (
    BEFORE_WINDOW_S,
    DURING_WINDOW_S,
    BalanceShift,
    balance_shift,
    balance_text,
    load_text,
)
from vehicle_sim.report.case import CaseInfo, CaseResult, cap, opt, pct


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
    """Driven axle, its slip, combined-slip loss of lateral force and traction margin.

    Args:
        ts: The run.
        event: The drive-torque step.
        info: The case's vehicle facts.

    Returns:
        The effect on the driven axle."""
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
    """Drive step: load transfer, driven-axle slip, combined-slip loss, traction limit.

    Args:
        ts: The run.
        event: The drive-torque step.
        info: The case's vehicle facts.

    Returns:
        The paragraph."""
    e = drive_effect(ts, event, info)
    layout = 'FWD' if e.driven == 'front' else 'RWD'
    other = 'rear' if e.driven == 'front' else 'front'
    parts = [
        f'Drive torque step to {event.value:.0f} N m at t = {event.time:.2f} s on the '
        f'{e.driven} axle ({layout}). Acceleration moves load rearward: {load_text(e.shift)}.'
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
    parts.append(cap(balance_text(e.shift)) + '.')
    parts.append(f'Yaw rate at the end of the run: {e.r_end:.4f} rad/s.')
    return ' '.join(parts)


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
    text += (
        f', driven axle saturates at {sat:.2f} s'
        if sat is not None
        else ', driven axle does not saturate'
    )
    return text + (f', spin at {m.spin_time:.2f} s' if m.spin_time is not None else ', no spin')


def _traction_text(rwd: Drive, fwd: Drive) -> str:
    """Which driven axle the load transfer favours and which one saturates first, if any."""
    if _driven_load(rwd[0]) <= _driven_load(fwd[0]):
        return ''
    text = (
        " Load transfer to the rear under acceleration raises the RWD axle's load and "
        "lowers the FWD axle's"
    )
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
                text += (
                    ' FWD turns less for the same steer (more understeer): drive torque '
                    'costs the driven axle lateral grip, which at the front reduces the '
                    'yaw moment and at the rear increases it.'
                )
            else:
                text += ' RWD turns less for the same steer (more understeer).'
        paragraphs.append(text + _traction_text(rwd, fwd))
    return paragraphs
