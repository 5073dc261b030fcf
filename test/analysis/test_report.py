"""The report's discussion generator on in-process runs and synthetic series: facts, not prose.

The ex4 runs go through the in-process runner (the graph reproduces its numbers bit for bit, see
test_runner); each takes ~0.1 s.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from scenario_player.scenario import load_scenario, scenario_names
from vehicle_sim import runner
from vehicle_sim.analysis import report
from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries, synthetic
from vehicle_sim.cli import report as cli_report
from vehicle_sim.physics import linear_bicycle


def _case(name: str) -> report.CaseResult:
    result = runner.simulate(name)
    ts = TimeSeries({c: result.column(c) for c in COLUMNS}, name)
    # The CLI's own vehicle summary (wheelbase, mu, radii), as `vehicle-sim report` uses it.
    return report.analyse_case(cli_report.case_info(load_scenario(name)), ts)


@pytest.fixture(scope='module')
def cases() -> dict[str, report.CaseResult]:
    names = ('ex4_step_steer_small', 'ex4_braking', 'ex4_rwd_3000', 'ex4_fwd_3000')
    return {name: _case(name) for name in names}


def _text(res: report.CaseResult) -> str:
    return ' '.join(res.discussion)


def test_rwd_3000_rear_saturates_first_and_spins(cases: dict[str, report.CaseResult]) -> None:
    res = cases['ex4_rwd_3000']
    m, t = res.metrics, res.ts.t
    assert m.saturation_time_rear is not None and m.saturation_time_front is not None
    assert m.saturation_time_rear < m.saturation_time_front
    assert m.spin_time is not None and 5.0 < m.spin_time < t[-1]
    assert m.saturation_time_rear < m.spin_time  # the rear lets go, then the car spins
    text = _text(res)
    assert 'rear axle saturates first' in text
    assert 'oversteer' in text
    assert 'spins' in text and f'{m.spin_time:.2f} s' in text
    event = report.torque_event(res.ts, 'drive_torque')
    assert event is not None and event.time == pytest.approx(5.0) and event.value == 3000.0
    assert report.drive_effect(res.ts, event, res.info).driven == 'rear'


def test_fwd_3000_front_saturates_and_pushes_wide(cases: dict[str, report.CaseResult]) -> None:
    res = cases['ex4_fwd_3000']
    m = res.metrics
    assert m.saturation_time_front is not None and m.saturation_time_rear is None
    assert m.spin_time is None
    text = _text(res)
    assert 'front axle saturates first' in text and 'pushes wide' in text
    assert 'No spin' in text
    event = report.torque_event(res.ts, 'drive_torque')
    assert event is not None
    effect = report.drive_effect(res.ts, event, res.info)
    assert effect.driven == 'front'
    # T/r = 3000 / 0.3 = 10 kN against mu Fz_front with Fz_front = (m g b - m ax h) / L.
    ax = effect.shift.ax_during
    fz_front = (1500.0 * 9.81 * 1.5 - 1500.0 * ax * 0.6) / 3.0
    assert effect.fx_required == pytest.approx(10000.0)
    assert effect.grip == pytest.approx(1.2 * fz_front, rel=2e-3)
    assert effect.fx_required > effect.grip  # the driven wheel must spin up
    assert effect.fy_driven_during < 0.1 * effect.fy_driven_before  # combined slip: Fy lost


def test_braking_moves_load_forward(cases: dict[str, report.CaseResult]) -> None:
    res = cases['ex4_braking']
    event = report.torque_event(res.ts, 'brake_torque')
    assert event is not None and event.time == pytest.approx(5.0) and event.value == 1500.0
    shift = report.balance_shift(res.ts, event, res.info.wheelbase)
    # Window means from the series itself.
    t, fz = res.ts.t, res.ts['fz_front']
    before = (t > 4.5) & (t < 5.0)
    during = (t > 5.2) & (t <= 5.7)
    assert shift.fz_front_before == pytest.approx(float(np.mean(fz[before])), rel=1e-9)
    assert shift.fz_front_during == pytest.approx(float(np.mean(fz[during])), rel=1e-9)
    assert shift.fz_front_during > shift.fz_front_before
    assert shift.fz_rear_during < shift.fz_rear_before
    # Rigid chassis: the transfer is m |ax| h / L and the total load stays m g.
    transfer = shift.fz_front_during - shift.fz_front_before
    assert transfer == pytest.approx(-(shift.fz_rear_during - shift.fz_rear_before), abs=1.0)
    assert transfer == pytest.approx(-1500.0 * shift.ax_during * 0.6 / 3.0, rel=0.02)
    text = _text(res)
    assert f'front load {shift.fz_front_before:.0f} N -> {shift.fz_front_during:.0f} N' in text
    assert f'{shift.r_before:.4f} -> {shift.r_during:.4f} rad/s' in text
    assert shift.ratio_during is not None and shift.ratio_before is not None
    assert 'oversteer' in text if shift.ratio_during > shift.ratio_before else 'understeer' in text


def test_small_step_no_saturation(cases: dict[str, report.CaseResult]) -> None:
    res = cases['ex4_step_steer_small']
    assert res.metrics.saturation_time_front is None and res.metrics.saturation_time_rear is None
    assert 'Neither axle saturates' in _text(res)
    assert len(res.discussion) == 2  # steady response + saturation; no torque events


@pytest.mark.parametrize(
    ('front', 'rear', 'first'), [(2.0, 3.0, 'front'), (3.0, 2.0, 'rear'), (2.0, None, 'front'),
                                 (None, 2.5, 'rear')],
)  # fmt: skip
def test_saturation_text_names_first_axle(
    front: float | None, rear: float | None, first: str
) -> None:
    ts = synthetic(duration=4.0)
    m = report.analyse_case(report.CaseInfo('synthetic'), ts).metrics
    m = dataclasses.replace(m, saturation_time_front=front, saturation_time_rear=rear)
    text = report.saturation_text(m, ts)
    assert f'The {first} axle saturates first' in text
    assert ('pushes wide' if first == 'front' else 'oversteer') in text


def test_chirp_text_without_effect_says_so() -> None:
    same = report.ChirpRow('v1', 20, 3.0, 3.0, 0.2, 0.2, ('a', 'a_lt'))
    lower = report.ChirpRow('v1', 50, 8.0, 7.0, 0.4, 0.35, ('b', 'b_lt'))
    texts = report.chirp_text([same, lower])
    assert 'No measurable effect' in texts[0]
    assert 'lowers' in texts[1] and '-12 %' in texts[1]


@pytest.mark.parametrize(
    ('fwd', 'rwd', 'faster'), [(7.0, 7.005, 'tie'), (8.3, 9.2, 'FWD'), (9.2, 8.3, 'RWD'),
                               (8.0, None, None)],
)  # fmt: skip
def test_drag_row_faster(fwd: float, rwd: float | None, faster: str | None) -> None:
    assert report.DragRow('dry', fwd, rwd).faster == faster


@pytest.mark.skipif('handling_v1_step_u20' not in scenario_names(), reason='not shipped')
def test_handling_step_matches_linear_bicycle() -> None:
    name = 'handling_v1_step_u20'
    result = runner.simulate(name)
    ts = TimeSeries({c: result.column(c) for c in COLUMNS}, name)
    res = report.analyse_case(report.CaseInfo(name, wheelbase=3.2), ts)
    (point,) = report.yaw_points([res])
    expected = 0.035 * linear_bicycle.steady_state_yaw_gain(linear_bicycle.VEHICLE_1, 20.0)
    assert point.yaw_rate_analytic == pytest.approx(expected, rel=1e-3)
    # Same linear model at constant speed, forward Euler at 1 ms: the steady value agrees with
    # the closed form to far better than 0.5 % (the residual is the settling tail in the window).
    assert point.yaw_rate == pytest.approx(expected, rel=5e-3)


def test_write_report_sections_and_cases(
    cases: dict[str, report.CaseResult], tmp_path: Path
) -> None:
    path = report.write_report(list(cases.values()), tmp_path)
    assert path == tmp_path / 'report.html'
    page = path.read_text()
    for name in cases:
        assert f'id="{name}"' in page
    assert 'id="group-exercise"' in page and 'id="group-drag"' not in page
    assert '<img' not in page  # no figures were passed
