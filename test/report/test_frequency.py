"""The handling section's frequency response against the linear bicycle."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vehicle_sim import runner
from vehicle_sim.analysis import plots
from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries
from vehicle_sim.manoeuvres import frequency
from vehicle_sim.physics import linear_bicycle
from vehicle_sim.report import course, handling
from vehicle_sim.report import frequency as report_frequency
from vehicle_sim.report.case import CaseInfo, Section


def test_handling_chirp_bode_section_draws_the_estimate(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    name = 'handling_v1_chirp_u20'
    result = runner.simulate(name)
    ts = TimeSeries({c: result.column(c) for c in COLUMNS}, name)
    res = course.analyse_case(CaseInfo(name, wheelbase=3.2), ts)
    (case,) = report_frequency.bode_cases([res])
    # Vehicle 1 at 20 m/s, 0.035 rad: ay <= 3.2 m/s^2, the Magic Formula tyres stay linear,
    # so the estimate has the linear bicycle's 1 Hz lag within a degree.
    assert case.measured.yaw_phase_lag_1hz == pytest.approx(
        case.analytic.yaw_phase_lag_1hz, abs=1.0
    )
    drawn: list[list[plots.BodeRow]] = []
    monkeypatch.setattr(
        plots, 'bode_figure', lambda rows, title, path, ref: drawn.append(rows) or path
    )
    section = Section('handling', cases=[res])
    handling.summarise(section, tmp_path)
    assert tmp_path / f'bode_{name}.png' in section.figures
    ((r_row, ay_row),) = drawn
    for row, key in ((r_row, 'r'), (ay_row, 'ay')):
        resp = case.responses[key]
        np.testing.assert_array_equal(row.f, resp.f)
        np.testing.assert_array_equal(row.gain, np.abs(resp.h))
        np.testing.assert_array_equal(row.phase_deg, resp.phase_deg())
        ref = frequency.analytic_response(linear_bicycle.VEHICLE_1, 20.0, row.f_ref)[key]
        np.testing.assert_allclose(row.gain_ref, np.abs(ref), rtol=1e-12)
    assert any(name in text and 'lags the steer' in text for text in section.paragraphs)
