"""ISO 4138 steady-state circular driving (closed loop, constant radius): per case the steer
against lateral acceleration with its fit and the linear model's line, the understeer gradient
against the analytic one and the limit lateral acceleration; one table over the cases."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vehicle_sim.analysis import plots
from vehicle_sim.analysis.metrics import Metrics
from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.manoeuvres import iso4138, linear_fit
from vehicle_sim.report.case import CaseInfo, CaseResult, Section, opt
from vehicle_sim.scenario import load_scenario

# Fitted and analytic K within this [%] count as "agree" in the text: the linear-tyre runs'
# residual (second-order terms of the single-track geometry) is 0.2 %.
AGREE_PCT = 0.5
# A steer this much [rad] below its peak at the end of the steady part counts as falling.
FALLING_RAD = 1e-3


@dataclass(frozen=True)
class CircleCase:
    """One constant-radius case: its name, circle, wheelbase L [m] and analysis."""

    case: str
    circle: iso4138.Circle
    wheelbase: float
    result: iso4138.ConstantRadius


def circle_case(ts: TimeSeries, info: CaseInfo) -> CircleCase | None:
    """The analysis of a case whose scenario is a constant-radius test, None otherwise (the
    linear model from the scenario's vehicle, L and mu from the case's)."""
    scenario = load_scenario(info.name)
    circle = iso4138.circle_of(scenario)
    if circle is None:
        return None
    result = iso4138.constant_radius(
        ts, circle, info.wheelbase, vehicle=scenario.load_vehicle(), mu=info.mu
    )
    return CircleCase(info.name, circle, info.wheelbase, result)


ENDS = {
    'path': 'runs off the circle',
    'radius': "turns on a radius u/r off the circle's (it starts to slide or spin)",
    'speed': 'loses speed',
}


def k_text(r: iso4138.ConstantRadius) -> str:
    """The fitted K against the linear model's."""
    lo, hi = r.ay_range
    text = (
        f'Understeer gradient K = {r.k_deg_per_g:.3f} deg/g, fitted to the steer at '
        f'{lo:g}..{hi:g} m/s^2 ({r.fit.samples} samples, mean radius {r.radius:.1f} m)'
    )
    if r.k_analytic_deg_per_g is not None and r.k_error_pct is not None:
        verdict = 'agrees with' if abs(r.k_error_pct) <= AGREE_PCT else 'differs from'
        text += (
            f"; it {verdict} the linear model's m/L (b/Cf - a/Cr) = "
            f'{r.k_analytic_deg_per_g:.3f} deg/g ({r.k_error_pct:+.2f} %)'
        )
    return text + '.'


def limit_text(r: iso4138.ConstantRadius) -> str:
    """The limit lateral acceleration and why the steady part ends, or that it does not."""
    if not r.limit_reached:
        return (
            f'The car holds the circle to the end of the run (up to {r.limit:.2f} m/s^2): '
            'no limit within it.'
        )
    text = (
        f'Limit lateral acceleration {r.limit:.2f} m/s^2 ({r.limit / linear_fit.G:.2f} g) at '
        f'u = {r.limit_speed:.1f} m/s: the car {ENDS[r.end_reason]} at t = {r.steady_end:.1f} s'
    )
    if r.friction_bound is not None:
        text += f', {100.0 * r.limit / r.friction_bound:.0f} % of mu g'
    return text + '.'


def case_text(c: CircleCase, ts: TimeSeries) -> list[str]:
    """K against the linear model, a falling steer near the limit, and the limit."""
    paragraphs = [k_text(c.result)]
    ay, steer = iso4138.nominal_radius_steer(ts, c.circle, c.wheelbase)
    peak = int(np.argmax(steer))
    if steer[peak] - steer[-1] > FALLING_RAD:
        paragraphs.append(
            f'The steer peaks at ay = {ay[peak]:.2f} m/s^2 and falls beyond (by '
            f'{steer[peak] - steer[-1]:.4f} rad): limit oversteer.'
        )
    return [*paragraphs, limit_text(c.result)]


def discuss(ts: TimeSeries, m: Metrics, info: CaseInfo) -> list[str]:
    """Paragraphs of one constant-radius case.

    Args:
        ts: The run.
        m: Its metrics.
        info: The case's vehicle facts.

    Returns:
        The paragraphs."""
    case = circle_case(ts, info)
    if case is None:
        return [f'{info.name}: not a constant-radius test (no circle path with a rising speed).']
    return case_text(case, ts)


def steer_curve(c: CircleCase, ts: TimeSeries) -> plots.SteerCurve:
    """The data of a case's steer figure: the steady part at the nominal radius, the fit and the
    linear model's line L/R + K ay from 0 to the largest ay of the steady part."""
    ay, steer = iso4138.nominal_radius_steer(ts, c.circle, c.wheelbase)
    line = np.linspace(0.0, float(np.max(ay)), 200)
    base = c.wheelbase / c.circle.radius
    fit = base + c.result.fit.intercept + c.result.fit.understeer_gradient * line
    k = c.result.k_analytic
    analytic = None if k is None else base + k * line
    limit = c.result.limit if c.result.limit_reached else None
    return plots.SteerCurve(ay, steer, line, fit, analytic, c.result.ay_range, limit)


def summarise(section: Section, summary: Path) -> None:
    """The method, the table over the cases and a steer figure per case."""
    cases = [(res, circle_case(res.ts, res.info)) for res in section.cases]
    shown: list[tuple[CaseResult, CircleCase]] = [(res, c) for res, c in cases if c is not None]
    if not shown:
        return
    lo, hi = shown[0][1].result.ay_range
    section.paragraphs.append(
        'A path follower holds a circle while the speed rises slowly; every sample is taken as a '
        f'steady state delta = L/R + K ay, with R = u/r of the sample. K is fitted at {lo:g} to '
        f"{hi:g} m/s^2 ({lo / linear_fit.G:.1f} to {hi / linear_fit.G:.1f} g: the tyres' linear "
        'range, document 001) and compared with the linear model of the same vehicle (its axle '
        'cornering stiffnesses at the static loads). The limit lateral acceleration is the '
        f'largest {iso4138.LIMIT_WINDOW_S} s mean |ay| before the car leaves the circle by '
        f'{100 * iso4138.PATH_TOLERANCE:.0f} % of R (position or u/r) or loses '
        f'{iso4138.SPEED_DROP} m/s of speed.'
    )
    section.tables.append((
        'ISO 4138 constant radius: understeer gradient and limit lateral acceleration',
        ['case', 'K [deg/g]', 'K linear model [deg/g]', 'difference [%]', 'limit ay [m/s^2]',
         'limit [g]', 'u at limit [m/s]', 'steady part ends'],
        [[c.case, f'{c.result.k_deg_per_g:.3f}', opt(c.result.k_analytic_deg_per_g, '.3f'),
          opt(c.result.k_error_pct, '+.2f'), f'{c.result.limit:.2f}',
          f'{c.result.limit / linear_fit.G:.2f}', f'{c.result.limit_speed:.1f}',
          f'{c.result.steady_end:.1f} s ({c.result.end_reason})'] for _, c in shown],
    ))  # fmt: skip
    for res, c in shown:
        section.figures.append(
            plots.steer_figure(
                steer_curve(c, res.ts),
                f'Steer against lateral acceleration, {c.case}',
                summary / f'steer_ay_{c.case}.png',
            )
        )
