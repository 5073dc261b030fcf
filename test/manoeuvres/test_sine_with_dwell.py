"""Sine with dwell metrics against independent figures: the slowly increasing steer's angle at
0.3 g of a linear ramp, synthetic yaw-rate traces with known ratios."""

from __future__ import annotations

import numpy as np
import pytest

from vehicle_sim import runner
from vehicle_sim.errors import AnalysisError
from vehicle_sim.manoeuvres import sine_with_dwell
from vehicle_sim.scenario import load_scenario, sine_dwell

G = 9.81


def test_steer_at_lateral_acceleration_from_a_linear_ramp() -> None:
    ay = np.linspace(0.0, 6.0, 601)
    steer = -(0.005 + 0.01 * ay)  # a right turn: sign-free
    expected = 0.005 + 0.01 * 0.3 * G
    assert sine_with_dwell.steer_at_lateral_acceleration(steer, -ay) == pytest.approx(expected)
    with pytest.raises(AnalysisError, match='steer further'):
        sine_with_dwell.steer_at_lateral_acceleration(steer[:300], ay[:300])


def test_shipped_sine_with_dwell_amplitude_is_five_times_the_sis_angle() -> None:
    result = runner.simulate('slowly_increasing_steer_v1')
    c = result.columns
    angle = sine_with_dwell.steer_at_lateral_acceleration(c['steering_angle'], c['ay'])
    (event,) = load_scenario('sine_with_dwell_v1').events
    assert event.amplitude == pytest.approx(5.0 * angle, abs=5e-5)  # 4 decimals in the file


def _sine_dwell_trace(ratio_1: float, ratio_2: float) -> tuple[np.ndarray, ...]:
    """Steer of the event shape from t = 1 s and a yaw rate with a known peak (-0.5 rad/s after
    the sign change) and known values 1.0 s and 1.75 s after the end of steer."""
    dt = 1e-3
    t = np.arange(0.0, 6.0, dt)
    steer = np.array([sine_dwell(0.1, 0.7, 0.5, tk - 1.0) for tk in t])
    t_end = 1.0 + 1.0 / 0.7 + 0.5
    peak = -0.5
    r = 0.3 * np.exp(-(((t - 1.4) / 0.15) ** 2)) + peak * np.exp(-(((t - 2.5) / 0.3) ** 2))
    tail = np.interp(t, [t_end + 0.6, t_end + 1.0, t_end + 1.75, 6.0],
                     [0.0, ratio_1 * peak, ratio_2 * peak, ratio_2 * peak])  # fmt: skip
    r = np.where(t > t_end + 0.6, tail, r)
    return t, steer, r


@pytest.mark.parametrize(
    ('ratio_1', 'ratio_2', 'passed'),
    [(0.10, 0.05, True), (0.34, 0.19, True), (0.40, 0.05, False), (0.30, 0.25, False)],
)
def test_yaw_rate_ratios_of_a_synthetic_trace(
    ratio_1: float, ratio_2: float, passed: bool
) -> None:
    t, steer, r = _sine_dwell_trace(ratio_1, ratio_2)
    result = sine_with_dwell.sine_dwell(t, steer, r)
    assert result.t_end == pytest.approx(1.0 + 1.0 / 0.7 + 0.5, abs=1.5e-3)
    assert result.yaw_rate_peak == pytest.approx(-0.5, abs=1e-3)
    assert result.ratio_1_0 == pytest.approx(ratio_1, abs=2e-3)
    assert result.ratio_1_75 == pytest.approx(ratio_2, abs=2e-3)
    assert result.passed is passed


def test_lateral_displacement_across_the_initial_heading() -> None:
    t, steer, r = _sine_dwell_trace(0.1, 0.05)
    heading = 0.3  # [rad] the car drives along 0.3 rad and moves 2 m to its left
    along = 20.0 * t
    left = np.clip(t - 1.0, 0.0, None) * 2.0 / 1.07
    x = along * np.cos(heading) - left * np.sin(heading)
    y = along * np.sin(heading) + left * np.cos(heading)
    result = sine_with_dwell.sine_dwell(t, steer, r, x=x, y=y, yaw=np.full_like(t, heading))
    assert result.lateral_displacement == pytest.approx(2.0, abs=0.02)


def test_run_ending_before_the_ratio_times_has_no_verdict() -> None:
    t, steer, r = _sine_dwell_trace(0.1, 0.05)
    result = sine_with_dwell.sine_dwell(t[:4000], steer[:4000], r[:4000])
    assert result.ratio_1_0 is not None and result.ratio_1_75 is None
    assert result.passed is None
