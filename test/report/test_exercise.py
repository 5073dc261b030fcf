"""Exercise 4's discussion on in-process runs and synthetic series: facts against the vehicle's
parameters (document 000's car: m 1500 kg, a = b = 1.5 m, h 0.6 m, brush tyres R 0.3 m,
c_z 250 kN/m, c_p 9 MN/m^2, mu 1.2, brake bias 75 % front), not the code's own numbers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vehicle_sim.analysis.timeseries import synthetic
from vehicle_sim.analysis.torque_events import torque_event
from vehicle_sim.report import balance, course, drive, exercise
from vehicle_sim.report.case import CaseInfo, CaseResult

M, A, B, H, L = 1500.0, 1.5, 1.5, 0.6, 3.0
RADIUS, C_Z, C_P = 0.3, 250000.0, 9.0e6


def _text(res: CaseResult) -> str:
    return ' '.join(res.discussion)


def _cornering_stiffness(fz: float) -> float:
    """Brush tyre 2 c_p a^2 with a^2 = R^2 - (R - Fz/c_z)^2 (rigid circle, document 000)."""
    rho = fz / C_Z
    return 2.0 * C_P * (RADIUS**2 - (RADIUS - rho) ** 2)


def _understeer_gradient(fz_front: float, fz_rear: float) -> float:
    """K = m/L (b/C_f - a/C_r) [rad/(m/s^2)] at the given axle loads."""
    return M / L * (B / _cornering_stiffness(fz_front) - A / _cornering_stiffness(fz_rear))


def test_braking_moves_load_forward_and_toward_oversteer(
    ex4_cases: dict[str, CaseResult],
) -> None:
    res = ex4_cases['ex4_braking']
    event = torque_event(res.ts, 'brake_torque')
    assert event is not None and event.time == pytest.approx(5.0) and event.value == 1500.0
    shift = balance.balance_shift(res.ts, event, res.info.wheelbase)
    # Window means from the series itself.
    t, fz = res.ts.t, res.ts['fz_front']
    before = (t > 4.5) & (t < 5.0)
    during = (t > 5.2) & (t <= 5.7)
    assert shift.fz_front_before == pytest.approx(float(np.mean(fz[before])), rel=1e-9)
    assert shift.fz_front_during == pytest.approx(float(np.mean(fz[during])), rel=1e-9)
    # Rigid chassis: the transfer is m |ax| h / L and the total load stays m g.
    transfer = shift.fz_front_during - shift.fz_front_before
    assert transfer == pytest.approx(-(shift.fz_rear_during - shift.fz_rear_before), abs=1.0)
    assert transfer == pytest.approx(-M * shift.ax_during * H / L, rel=0.02)
    assert transfer > 0.0
    # The brush stiffness grows with load: K = m/L (b/C_f - a/C_r) falls from the static
    # split to the braking one, so the car turns more for its steer: oversteer.
    static = M * 9.81 * B / L
    k_static = _understeer_gradient(static, static)
    k_braking = _understeer_gradient(static + transfer, static - transfer)
    assert k_braking < k_static
    assert shift.ratio_during is not None and shift.ratio_before is not None
    assert shift.ratio_during > shift.ratio_before
    text = _text(res)
    assert f'front load {shift.fz_front_before:.0f} N -> {shift.fz_front_during:.0f} N' in text
    assert 'the balance shifts toward oversteer' in text and 'brake oversteer' in text


def test_small_step_no_saturation(ex4_cases: dict[str, CaseResult]) -> None:
    res = ex4_cases['ex4_step_steer_small']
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
    m = course.analyse_case(CaseInfo('synthetic'), ts).metrics
    m = dataclasses.replace(m, saturation_time_front=front, saturation_time_rear=rear)
    text = exercise.saturation_text(m, ts)
    assert f'The {first} axle saturates first' in text
    assert ('pushes wide' if first == 'front' else 'oversteer') in text


@pytest.mark.parametrize(('bias', 'quoted'), [(0.75, '(75 % of the torque)'), (0.6, '(60 %'),
                                              (None, 'braking force and')])  # fmt: skip
def test_braking_understeer_quotes_the_vehicles_brake_bias(
    ex4_cases: dict[str, CaseResult], monkeypatch: pytest.MonkeyPatch, bias: float | None,
    quoted: str,
) -> None:  # fmt: skip
    res = ex4_cases['ex4_braking']
    event = torque_event(res.ts, 'brake_torque')
    assert event is not None
    measured = balance.balance_shift

    def toward_understeer(*args: object) -> balance.BalanceShift:
        return dataclasses.replace(measured(*args), ratio_before=1.0, ratio_during=0.9)

    monkeypatch.setattr(exercise, 'balance_shift', toward_understeer)
    info = dataclasses.replace(res.info, brake_bias_front=bias)
    text = exercise.braking_text(res.ts, event, info)
    assert 'moves toward understeer' in text and quoted in text


def test_rwd_3000_rear_saturates_first_and_spins(ex4_cases: dict[str, CaseResult]) -> None:
    res = ex4_cases['ex4_rwd_3000']
    m, t = res.metrics, res.ts.t
    assert m.saturation_time_rear is not None and m.saturation_time_front is not None
    assert m.saturation_time_rear < m.saturation_time_front
    assert m.spin_time is not None and 5.0 < m.spin_time < t[-1]
    assert m.saturation_time_rear < m.spin_time  # the rear lets go, then the car spins
    text = _text(res)
    assert 'rear axle saturates first' in text
    assert 'oversteer' in text
    assert 'spins' in text and f'{m.spin_time:.2f} s' in text
    event = torque_event(res.ts, 'drive_torque')
    assert event is not None and event.time == pytest.approx(5.0) and event.value == 3000.0
    assert drive.drive_effect(res.ts, event, res.info).driven == 'rear'


def test_fwd_3000_front_saturates_and_pushes_wide(ex4_cases: dict[str, CaseResult]) -> None:
    res = ex4_cases['ex4_fwd_3000']
    m = res.metrics
    assert m.saturation_time_front is not None and m.saturation_time_rear is None
    assert m.spin_time is None
    text = _text(res)
    assert 'front axle saturates first' in text and 'pushes wide' in text
    assert 'No spin' in text
    event = torque_event(res.ts, 'drive_torque')
    assert event is not None
    effect = drive.drive_effect(res.ts, event, res.info)
    assert effect.driven == 'front'
    # T/r = 3000 / 0.3 = 10 kN against mu Fz_front with Fz_front = (m g b - m ax h) / L.
    ax = effect.shift.ax_during
    fz_front = (M * 9.81 * B - M * ax * H) / L
    assert effect.fx_required == pytest.approx(10000.0)
    assert effect.grip == pytest.approx(1.2 * fz_front, rel=2e-3)
    assert effect.fx_required > effect.grip  # the driven wheel must spin up
    assert effect.fy_driven_during < 0.1 * effect.fy_driven_before  # combined slip: Fy lost


def test_rwd_fwd_comparison_claims_only_what_the_runs_show(
    ex4_cases: dict[str, CaseResult],
) -> None:
    results = list(ex4_cases.values())
    low, high = drive.compare_drive_text(results)
    assert low.startswith('1000 N m: ') and high.startswith('3000 N m: ')
    # At 1000 N m neither driven axle saturates: no axle "runs out of traction".
    for name in ('ex4_rwd_1000', 'ex4_fwd_1000'):
        m = ex4_cases[name].metrics
        assert m.saturation_time_front is None and m.saturation_time_rear is None
    assert 'runs out of traction' not in low and 'lowers the FWD axle' in low
    # At 3000 N m the FWD front saturates ~2 s before the RWD rear.
    t_fwd = ex4_cases['ex4_fwd_3000'].metrics.saturation_time_front
    t_rwd = ex4_cases['ex4_rwd_3000'].metrics.saturation_time_rear
    assert t_fwd is not None and t_rwd is not None and t_fwd < t_rwd
    assert 'FWD front runs out of traction first' in high
    assert 'FWD turns less for the same steer' in low and 'FWD turns less' in high
