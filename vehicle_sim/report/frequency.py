"""The handling section's frequency response: each sine-sweep case's Bode rows against the linear
bicycle, its peak-gain and phase-lag text, the summary table and figures. Frequencies in Hz,
gains in 1/s, phases in deg.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vehicle_sim.analysis import plots
from vehicle_sim.manoeuvres import frequency
from vehicle_sim.physics.linear_bicycle import HandlingVehicle
from vehicle_sim.report.case import CaseResult, Section, opt
from vehicle_sim.report.handling_cases import HANDLING_VEHICLES, shipped_cases
from vehicle_sim.scenario import load_scenario


@dataclass(frozen=True)
class BodeCase:
    """Frequency response of one sweep case: H1 estimates of r/delta and ay/delta, their metrics
    and the linear bicycle's (vehicle and speed from the case name)."""

    case: str
    vehicle: HandlingVehicle
    speed: float
    sweep: frequency.Sweep
    responses: dict[str, frequency.FrequencyResponse]
    measured: frequency.ChirpMetrics
    analytic: frequency.ChirpMetrics


def bode_cases(results: Sequence[CaseResult]) -> list[BodeCase]:
    """Every handling chirp case of a shipped vehicle whose scenario sweeps the steer."""
    cases = []
    for res, key in shipped_cases(results, 'chirp'):
        sweep = frequency.steer_sweep(load_scenario(res.name))
        if sweep is None:
            continue
        vehicle, speed = HANDLING_VEHICLES[key[0]], float(key[2])
        responses = frequency.sweep_responses(res.ts, sweep.t_start, sweep.f_lo, sweep.f_hi)
        cases.append(
            BodeCase(
                res.name,
                vehicle,
                speed,
                sweep,
                responses,
                frequency.chirp_metrics(responses),
                frequency.analytic_metrics(vehicle, speed, sweep.f_lo, sweep.f_hi),
            )
        )
    return cases


def bode_rows(case: BodeCase) -> list[plots.BodeRow]:
    """The data of a case's Bode figure: estimate and linear bicycle over the swept band."""
    f_ref = np.geomspace(case.sweep.f_lo, case.sweep.f_hi, 400)
    ref = frequency.analytic_response(case.vehicle, case.speed, f_ref)
    ref_resp = {
        k: frequency.FrequencyResponse(f_ref, h, np.ones_like(f_ref)) for k, h in ref.items()
    }
    units = {'r': ('r/delta', '1/s'), 'ay': ('ay/delta', 'm/s^2/rad')}
    return [
        plots.BodeRow(
            *units[name],
            resp.f,
            resp.gain,
            resp.phase_deg(),
            resp.coherence,
            f_ref,
            ref_resp[name].gain,
            ref_resp[name].phase_deg(),
        )
        for name, resp in case.responses.items()
    ]


def bode_text(case: BodeCase) -> str:
    """The yaw-rate gain peak and 1 Hz phase lag of a case against the linear bicycle."""
    m, a = case.measured, case.analytic
    if m.yaw_gain_peak_frequency is None:
        return (
            f'{case.case}: the coherence of r/delta stays below '
            f'{frequency.COHERENCE_MIN} over the sweep: the response is not linear '
            'in the steer (saturated tyres), so no gain or phase is given.'
        )
    text = (
        f'{case.case}: yaw-rate gain peak {m.yaw_gain_peak:.2f} 1/s at '
        f'{m.yaw_gain_peak_frequency:.2f} Hz (linear bicycle {a.yaw_gain_peak:.2f} 1/s '
        f'at {a.yaw_gain_peak_frequency:.2f} Hz)'
    )
    if m.yaw_phase_lag_1hz is not None and a.yaw_phase_lag_1hz is not None:
        text += (
            f'; r lags the steer by {m.yaw_phase_lag_1hz:.1f} deg at 1 Hz '
            f'(linear {a.yaw_phase_lag_1hz:.1f} deg)'
        )
    return text + '.'


def bode_summary(section: Section, summary: Path) -> None:
    """The sine-sweep cases' table, text and Bode figures (into ``summary``) in ``section``."""
    cases = bode_cases(section.cases)
    if not cases:
        return
    section.paragraphs.append(
        'Frequency response of the sweeps: H1 = Gxy/Gxx from the whole record (one rectangular '
        f"segment, spectra averaged over {frequency.BAND_HZ} Hz), over the linear bicycle's "
        f'transfer functions; values count where the coherence is at least '
        f'{frequency.COHERENCE_MIN}.'
    )
    section.paragraphs += [bode_text(c) for c in cases]
    section.tables.append((
        'Sine sweeps: frequency response against the linear bicycle',
        ['case', 'r gain peak [Hz]', 'linear [Hz]', 'peak [1/s]', 'linear [1/s]',
         'r lag 1 Hz [deg]', 'linear [deg]', 'ay lag 1 Hz [deg]', 'linear [deg]'],
        [[c.case, opt(c.measured.yaw_gain_peak_frequency), opt(c.analytic.yaw_gain_peak_frequency),
          opt(c.measured.yaw_gain_peak), opt(c.analytic.yaw_gain_peak),
          opt(c.measured.yaw_phase_lag_1hz, '.1f'), opt(c.analytic.yaw_phase_lag_1hz, '.1f'),
          opt(c.measured.ay_phase_lag_1hz, '.1f'), opt(c.analytic.ay_phase_lag_1hz, '.1f')]
         for c in cases],
    ))  # fmt: skip
    for c in cases:
        section.figures.append(
            plots.bode_figure(
                bode_rows(c),
                f'Frequency response, {c.case}',
                summary / f'bode_{c.case}.png',
                'linear bicycle',
            )
        )
