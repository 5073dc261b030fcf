"""Drag race (document 002): time to 100 m, FWD against RWD on dry, wet and ice, explained by
the driven axle's load, slip and traction limit."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vehicle_sim.analysis import plots
from vehicle_sim.analysis.metrics import Metrics
from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.analysis.torque_events import TORQUE_EVENT_MIN_NM, window_mean
from vehicle_sim.report.case import CaseInfo, CaseResult, Section, cap, opt, pct

# Drag-race times within this [s] are a tie (10 samples at the 1 ms step).
DRAG_TIE_S = 0.01
# A driven axle whose Fx stays below 95 % of T/r is grip-limited; the rest of T/r spins up the
# wheel inertia, which costs I_p a / r^2 ~ 2 % of T/r here at a = 4 m/s^2.
GRIP_LIMITED_FRACTION = 0.95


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
        rows.append(
            DragRow(
                surface,
                pair['fwd'].metrics.time_to_100m if 'fwd' in pair else None,
                pair['rwd'].metrics.time_to_100m if 'rwd' in pair else None,
            )
        )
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
    reach = (
        f'reaches 100 m in {d.time_to_100m:.3f} s'
        if d.time_to_100m is not None
        else f'does not reach 100 m within {res.ts.t[-1]:.1f} s'
    )
    text = (
        f'The car {reach}. Driven ({d.driven}) axle up to then: mean load {d.fz_driven:.0f} N '
        f'(static {d.fz_driven_static:.0f} N, {pct(d.fz_driven, d.fz_driven_static)}; '
        f'{d.transfer_to_rear:+.0f} N moved to the rear on average at mean ax {d.ax:.2f} '
        f'm/s^2), mean slip {d.kappa:.3f}, mean Fx/Fz {d.fx_per_fz:.3f}'
    )
    if d.grip_limited_share is not None:
        text += (
            f', grip-limited (Fx < {100 * GRIP_LIMITED_FRACTION:.0f} % of T/r) '
            f'{100 * d.grip_limited_share:.0f} % of the time'
        )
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
            f'{cap(row.surface)}: FWD {row.fwd:.3f} s, RWD {row.rwd:.3f} s; '
            + (
                f'equal within {DRAG_TIE_S:.2f} s. '
                if row.faster == 'tie'
                else f'{row.faster} is faster by {abs(row.fwd - row.rwd):.3f} s. '
            )
            + f'Mean driven-axle load FWD {fwd.fz_driven:.0f} N, RWD {rwd.fz_driven:.0f} N '
            f'(static front {fwd.fz_front_static:.0f} N, rear {fwd.fz_rear_static:.0f} N; '
            f'acceleration moves {fwd.transfer_to_rear:+.0f} N (FWD) and '
            f'{rwd.transfer_to_rear:+.0f} N (RWD) to the rear); mean driven slip FWD '
            f'{fwd.kappa:.3f}, RWD {rwd.kappa:.3f}.'
        )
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
                    text += (
                        ' Load transfer to the rear under acceleration is what gives the '
                        'RWD car that extra load.'
                    )
                elif win.fz_front_static > win.fz_rear_static:
                    text += (
                        ' Load transfer to the rear under acceleration helps RWD, but the '
                        'front-heavy static split outweighs it here.'
                    )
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
    return (
        f'The driven ({driven}) axle first reaches its friction limit at t = {t_sat:.2f} s '
        '(driven wheels spinning up).'
    )


def discuss(ts: TimeSeries, m: Metrics, info: CaseInfo) -> list[str]:
    """Paragraphs of one drag case: the run to 100 m and the driven axle's traction limit.

    Args:
        ts: The run.
        m: Its metrics.
        info: The case's vehicle facts.

    Returns:
        The paragraphs."""
    res = CaseResult(info, ts, m, ())
    return [drag_case_text(res), drag_saturation_text(res)]


def distance_series(ts: TimeSeries, t_end: float | None) -> TimeSeries:
    """Forward distance x - x0 [m] and u [m/s], up to ``t_end`` [s] (None: the whole run)."""
    keep = ts.t <= (ts.t[-1] if t_end is None else t_end)
    return TimeSeries(
        {'t': ts.t[keep], 'distance': (ts['x'] - ts['x'][0])[keep], 'u': ts['u'][keep]},
        ts.source,
    )


def summarise(section: Section, summary: Path) -> None:
    """Times to 100 m per surface, the layout comparison and the race figure."""
    cases = section.cases
    rows = drag_rows(cases)
    section.tables.append((
        'Time to 100 m [s]', ['surface', 'FWD', 'RWD', 'faster'],
        [[row.surface, opt(row.fwd), opt(row.rwd), row.faster or '-'] for row in rows],
    ))  # fmt: skip
    section.paragraphs += drag_text(cases)
    # Show the race itself: up to a little past the slowest car's 100 m.
    times = [r.metrics.time_to_100m for r in cases if r.metrics.time_to_100m is not None]
    t_end = 1.15 * max(times) if times else None
    section.figures.append(
        plots.overlay_figure(
            [(distance_series(r.ts, t_end), r.name) for r in cases],
            [('distance', 'x - x0 [m]'), ('u', 'u [m/s]')],
            'Drag race (100 m)',
            summary / 'drag_distance.png',
            ylims={'distance': (0.0, 120.0)},
        )
    )
