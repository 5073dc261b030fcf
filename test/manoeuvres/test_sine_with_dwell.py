"""Manoeuvre metrics against independent figures: the steady-state relation delta = L/R + K ay,
the linear bicycle's analytic K, synthetic yaw-rate traces with known ratios."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle_sim import runner
from vehicle_sim.errors import BagError
from vehicle_sim.manoeuvres import standard
from vehicle_sim.params import load_vehicle
from vehicle_sim.physics import linear_bicycle
from vehicle_sim.scenario import load_scenario, sine_dwell

G = 9.81


@pytest.mark.parametrize('vehicle', [linear_bicycle.VEHICLE_1, linear_bicycle.VEHICLE_2])
def test_constant_radius_fit_recovers_k_from_noisy_steady_states(
    vehicle: linear_bicycle.HandlingVehicle,
) -> None:
    radius, k = 100.0, linear_bicycle.understeer_gradient(vehicle)
    t = np.linspace(0.0, 100.0, 20001)
    speed = np.linspace(5.0, 30.0, t.size)  # slowly rising speed on the circle
    ay = speed**2 / radius
    rng = np.random.default_rng(7)
    noise = 2e-4  # [rad] 0.01 deg of steer noise
    steer = vehicle.wheelbase / radius + k * ay + rng.normal(0.0, noise, t.size)
    # Beyond 8 m/s^2 the synthetic car needs ever more steer (the limit), ignored by the fit.
    steer += np.where(ay > 8.0, 0.02 * (ay - 8.0) ** 2, 0.0)
    result = standard.steady_state_circular(t, steer, ay)
    samples = result.samples
    # Least squares standard error of the slope: noise / (std(ay) sqrt(n)).
    ay_fit = ay[(ay >= 1.0) & (ay <= 4.0)]
    stderr = noise / (np.std(ay_fit) * math.sqrt(samples))
    assert samples == ay_fit.size
    assert result.understeer_gradient == pytest.approx(k, abs=5 * stderr)
    assert result.intercept == pytest.approx(vehicle.wheelbase / radius, abs=5 * noise)
    assert result.understeer_gradient_deg_per_g == pytest.approx(math.degrees(k) * G, rel=1e-2)
    assert result.limit_lateral_acceleration == pytest.approx(ay.max(), rel=1e-2)


def test_right_hand_circle_gives_the_same_k() -> None:
    t = np.linspace(0.0, 10.0, 1001)
    ay = np.linspace(0.0, 6.0, t.size)
    left = standard.steady_state_circular(t, 0.03 + 0.002 * ay, ay)
    right = standard.steady_state_circular(t, -(0.03 + 0.002 * ay), -ay)
    assert left.understeer_gradient == pytest.approx(0.002, rel=1e-9)
    assert right.understeer_gradient == pytest.approx(0.002, rel=1e-9)


@pytest.mark.parametrize(
    ('preset', 'vehicle'),
    [('handling_vehicle1_linear', linear_bicycle.VEHICLE_1),
     ('handling_vehicle2_linear', linear_bicycle.VEHICLE_2)],
)  # fmt: skip
def test_constant_speed_run_of_the_linear_bicycle_gives_its_analytic_k(
    preset: str, vehicle: linear_bicycle.HandlingVehicle
) -> None:
    # Slowly increasing steer at constant speed (ISO 4138 constant speed): the radius shrinks,
    # so K comes from delta - L r/u. For a steer ramp the linear model's outputs settle to the
    # steady gains times the lagged input, so the slope is K exactly; the residual is the start
    # transient left above 1 m/s^2 and forward Euler.
    result = runner.run(load_scenario('slowly_increasing_steer_v1'), load_vehicle(preset))
    c = result.columns
    fit = standard.steady_state_circular(
        c['t'], c['steering_angle'], c['ay'], curvature=c['r'] / c['u'],
        wheelbase=vehicle.wheelbase,
    )  # fmt: skip
    k = linear_bicycle.understeer_gradient(vehicle)
    assert fit.understeer_gradient == pytest.approx(k, rel=5e-3)


def test_curvature_needs_the_wheelbase() -> None:
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(BagError, match='wheelbase'):
        standard.steady_state_circular(t, t, 5 * t, curvature=t)


def test_steer_at_lateral_acceleration_from_a_linear_ramp() -> None:
    ay = np.linspace(0.0, 6.0, 601)
    steer = -(0.005 + 0.01 * ay)  # a right turn: sign-free
    expected = 0.005 + 0.01 * 0.3 * G
    assert standard.steer_at_lateral_acceleration(steer, -ay) == pytest.approx(expected)
    with pytest.raises(BagError, match='steer further'):
        standard.steer_at_lateral_acceleration(steer[:300], ay[:300])


def test_shipped_sine_with_dwell_amplitude_is_five_times_the_sis_angle() -> None:
    result = runner.simulate('slowly_increasing_steer_v1')
    c = result.columns
    angle = standard.steer_at_lateral_acceleration(c['steering_angle'], c['ay'])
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
    result = standard.sine_dwell(t, steer, r)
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
    result = standard.sine_dwell(t, steer, r, x, y, np.full_like(t, heading))
    assert result.lateral_displacement == pytest.approx(2.0, abs=0.02)


def test_run_ending_before_the_ratio_times_has_no_verdict() -> None:
    t, steer, r = _sine_dwell_trace(0.1, 0.05)
    result = standard.sine_dwell(t[:4000], steer[:4000], r[:4000])
    assert result.ratio_1_0 is not None and result.ratio_1_75 is None
    assert result.passed is None
