"""The report's ISO 4138 section: its numbers are the manoeuvre analysis', its figure draws the
run's steady part, the fit and the linear model's line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vehicle_sim import runner
from vehicle_sim.analysis import plots
from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries
from vehicle_sim.physics import linear_bicycle
from vehicle_sim.report import constant_radius, course
from vehicle_sim.report.case import CaseResult, Section, group_of
from vehicle_sim.scenario import load_scenario


@pytest.fixture(scope='module')
def linear_case() -> CaseResult:
    name = 'iso4138_v1_linear'
    result = runner.simulate(name)
    ts = TimeSeries({c: result.column(c) for c in COLUMNS}, name)
    return course.analyse_case(course.case_info(load_scenario(name)), ts)


def test_cases_are_the_iso4138_group() -> None:
    assert {group_of(n) for n in course.CASES['iso4138']} == {'iso4138'}
    names, skipped = course.select_cases('iso4138', None)
    assert names == list(course.CASES['iso4138']) and skipped == []


def test_section_draws_the_steady_part_fit_and_linear_model(
    linear_case: CaseResult, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    drawn: list[plots.SteerCurve] = []
    original = plots.steer_figure

    def record(curve: plots.SteerCurve, title: str, path: Path) -> Path:
        drawn.append(curve)
        return original(curve, title, path)

    monkeypatch.setattr(plots, 'steer_figure', record)
    section = Section('iso4138', cases=[linear_case])
    constant_radius.summarise(section, tmp_path)
    assert section.figures == [tmp_path / 'steer_ay_iso4138_v1_linear.png']
    assert section.figures[0].is_file()
    (curve,) = drawn
    ts = linear_case.ts
    # No friction limit: the steady part is the whole run after the controllers settled (5 s),
    # the steer taken to R = 100 m.
    settled = ts.t >= 5.0
    expected = (ts['steering_angle'] - 3.2 * ts['r'] / ts['u'] + 3.2 / 100.0)[settled]
    np.testing.assert_array_equal(curve.ay, ts['ay'][settled])
    np.testing.assert_allclose(curve.steer, expected, rtol=0, atol=1e-15)
    k = linear_bicycle.understeer_gradient(linear_bicycle.VEHICLE_1)
    assert curve.analytic is not None
    np.testing.assert_allclose(curve.analytic, 0.032 + k * curve.ay_line, rtol=1e-9)
    # The fit line runs within 0.5 % of K and 1e-4 rad of the analytic one (test_iso4138).
    assert curve.ay_line[-1] == pytest.approx(float(np.max(ts['ay'])))
    assert np.max(np.abs(curve.fit - curve.analytic)) < 5e-3 * k * curve.ay_line[-1] + 1e-4
    assert curve.fit_range == (1.0, 4.0) and curve.limit is None
    ((caption, header, rows),) = section.tables
    assert rows[0][0] == 'iso4138_v1_linear'
    assert float(rows[0][2]) == pytest.approx(np.degrees(k) * 9.81, abs=5e-4)
    assert float(rows[0][1]) == pytest.approx(np.degrees(k) * 9.81, rel=5e-3)
    assert 'agrees with' in ' '.join(linear_case.discussion)
    assert 'no limit within it' in ' '.join(linear_case.discussion)
    assert 'limit oversteer' not in ' '.join(linear_case.discussion)


@pytest.mark.slow
def test_magic_formula_case_names_its_limit() -> None:
    name = 'iso4138_v2'
    result = runner.simulate(name)
    ts = TimeSeries({c: result.column(c) for c in COLUMNS}, name)
    res = course.analyse_case(course.case_info(load_scenario(name)), ts)
    case = constant_radius.circle_case(res.ts, res.info)
    assert case is not None and case.result.limit_reached
    text = ' '.join(res.discussion)
    # The case's own numbers: its limit as a share of mu g (mu = 1) and its falling steer.
    assert f'{case.result.limit:.2f} m/s^2' in text
    assert f'{100 * case.result.limit / 9.81:.0f} % of mu g' in text
    assert 'limit oversteer' in text and 'differs from' in text
