"""ISO 4138 (the steady-state fit, the closed-loop constant radius) against independent figures:
synthetic steady states with a known K,
document 001's K (its parameter table and its hand-calculated validation), linear-tyre runs whose
K is the analytic one, and the limit against the tyres' mu g bound."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle_sim import runner
from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries
from vehicle_sim.errors import AnalysisError
from vehicle_sim.manoeuvres import iso4138
from vehicle_sim.params import load_vehicle
from vehicle_sim.physics import linear_bicycle
from vehicle_sim.scenario import load_scenario
from vehicle_sim.vehicle import friction

G = 9.81
CIRCLE = iso4138.Circle(100.0, (0.0, 100.0))


def _circle_run(k: float, wheelbase: float, radius_gain: float = 0.0,
                noise: float = 0.0) -> TimeSeries:  # fmt: skip
    """Steady states on the circle at a speed rising 5 -> 30 m/s over 100 s, steer
    L/R + K ay; above u^2/R = 8 m/s^2 the car runs wide by ``radius_gain`` [m per m/s^2] of
    u^2/R beyond 8 (its ay then rises only slowly: the limit)."""
    t = np.arange(0.0, 100.0, 0.01)
    u = np.linspace(5.0, 30.0, t.size)
    radius = CIRCLE.radius + radius_gain * np.clip(u**2 / CIRCLE.radius - 8.0, 0.0, None)
    ay = u**2 / radius
    heading = np.cumsum(u / radius) * 0.01
    rng = np.random.default_rng(3)
    steer = wheelbase / radius + k * ay + rng.normal(0.0, noise, t.size)
    x, y = radius * np.sin(heading), CIRCLE.centre[1] - radius * np.cos(heading)
    return TimeSeries({'t': t, 'u': u, 'r': u / radius, 'ay': ay, 'x': x, 'y': y,
                       'steering_angle': steer})  # fmt: skip


@pytest.mark.parametrize('vehicle', [linear_bicycle.VEHICLE_1, linear_bicycle.VEHICLE_2])
def test_fit_of_synthetic_steady_states_recovers_k(
    vehicle: linear_bicycle.HandlingVehicle,
) -> None:
    k = linear_bicycle.understeer_gradient(vehicle)
    noise = 2e-4  # [rad] 0.01 deg
    ts = _circle_run(k, vehicle.wheelbase, noise=noise)
    result = iso4138.constant_radius(ts, CIRCLE, vehicle.wheelbase)
    fitted = ts['ay'][(ts['ay'] >= 1.0) & (ts['ay'] <= 4.0)]
    stderr = noise / (np.std(fitted) * math.sqrt(fitted.size))  # least squares slope error
    assert result.fit.samples == fitted.size
    assert result.fit.understeer_gradient == pytest.approx(k, abs=5 * stderr)
    assert result.fit.intercept == pytest.approx(0.0, abs=5 * noise / math.sqrt(fitted.size))
    assert result.k_deg_per_g == math.degrees(result.fit.understeer_gradient) * G
    assert result.end_reason == 'run end' and not result.limit_reached
    assert result.radius == pytest.approx(CIRCLE.radius)
    # The mean over +-0.05 m/s^2 of a line is the line at the centre, plus the noise's mean.
    targets = [g * G for g in iso4138.STEER_ROWS_G]
    fewest = min(np.count_nonzero(np.abs(ts['ay'] - a) <= iso4138.STEER_BIN) for a in targets)
    assert [s for _, s in result.steer_rows] == pytest.approx(
        [vehicle.wheelbase / CIRCLE.radius + k * a for a in targets],
        abs=5 * noise / math.sqrt(fewest),
    )


def test_right_hand_circle_gives_the_same_result() -> None:
    left = _circle_run(0.002, 3.0)
    mirrored = {c: -left[c] if c in ('r', 'ay', 'steering_angle') else left[c] for c in left}
    mirrored['y'] = -left['y']
    right_circle = iso4138.Circle(100.0, (0.0, -100.0))
    right = iso4138.constant_radius(TimeSeries(mirrored), right_circle, 3.0)
    assert right.fit.understeer_gradient == pytest.approx(0.002, rel=1e-9)
    expected = iso4138.constant_radius(left, CIRCLE, 3.0).steer_rows
    assert [s for _, s in right.steer_rows] == pytest.approx([s for _, s in expected])


def test_car_running_wide_ends_the_steady_part_at_its_limit() -> None:
    # From u^2/R = 8 m/s^2 on the radius grows 10 m per m/s^2 of u^2/R: off the circle by 5 m
    # at u^2/R = 8.5, where ay = 8.1 m/s^2.
    ts = _circle_run(0.002, 3.0, radius_gain=10.0)
    result = iso4138.constant_radius(ts, CIRCLE, 3.0)
    assert result.end_reason == 'path' and result.limit_reached
    off = np.hypot(ts['x'], ts['y'] - 100.0) - 100.0
    end = int(np.argmax(off > 5.0))
    assert result.steady_end == pytest.approx(ts.t[end])
    # ay grows to the end: the largest 0.5 s mean is that of the last 50 samples (10 ms).
    assert result.limit == pytest.approx(float(np.mean(ts['ay'][end - 50 : end])), rel=1e-12)


def test_speed_drop_ends_the_steady_part() -> None:
    ts = _circle_run(0.002, 3.0)
    u = np.array(ts['u'])
    u[6000:] -= 0.8  # the car slid: 0.8 m/s lost (turning radius u/r still within 5 %)
    result = iso4138.constant_radius(TimeSeries({**ts, 'u': u}), CIRCLE, 3.0)
    assert result.end_reason == 'speed' and result.steady_end == pytest.approx(ts.t[6000])


def test_k_of_document_001() -> None:
    # Document 001's validation: steady yaw rate 0.1926813472 rad/s at U = 50 m/s and
    # delta = 0.035 rad (vehicle 1), so L + K U^2 = U delta / r.
    k_document = (50.0 * 0.035 / 0.1926813472 - 3.2) / 50.0**2
    for preset in ('handling_vehicle1', 'handling_vehicle1_linear', 'handling_vehicle1_lt'):
        k = iso4138.analytic_understeer_gradient(load_vehicle(preset))
        assert k == pytest.approx(k_document, rel=1e-6), preset
        assert k == pytest.approx(linear_bicycle.understeer_gradient(linear_bicycle.VEHICLE_1))


@pytest.mark.parametrize('preset', ['handling_vehicle2', 'handling_vehicle2_linear',
                                    'handling_vehicle2_lt'])  # fmt: skip
def test_linear_model_of_vehicle_2_is_the_document_s(preset: str) -> None:
    # Cf, Cr of document 001's table (120, 140 kN/rad) from the tyre models at the static loads
    # (Magic Formula: C_alpha/Fz times Fz; two tyres at Fz/2 with load transfer).
    model = iso4138.linear_model(load_vehicle(preset))
    assert (model.cf, model.cr) == pytest.approx((120e3, 140e3), rel=1e-6)
    assert (model.m, model.a, model.b) == (1150.0, 1.05, 1.15)


@pytest.mark.parametrize(
    ('name', 'vehicle'),
    [('iso4138_v1_linear', linear_bicycle.VEHICLE_1),
     ('iso4138_v2_linear', linear_bicycle.VEHICLE_2)],
)  # fmt: skip
def test_linear_tyre_run_gives_the_analytic_k(
    name: str, vehicle: linear_bicycle.HandlingVehicle
) -> None:
    # Linear tyres on the single-track chassis: delta = L/R + K ay up to terms of second order
    # in the angles (cos delta, atan of the slip, v/u: delta <= 0.045 rad, beta <= 0.03 rad up
    # to 0.4 g, so 0.2 % at most), the ramp adds nothing measurable (K changed by 0.003 % at
    # half the ramp rate): 0.21 % (measured: 0.18 % and 0.19 %).
    result = runner.simulate(name)
    ts = TimeSeries({c: result.column(c) for c in COLUMNS}, name)
    circle = iso4138.circle_of(result.scenario)
    assert circle == CIRCLE
    res = iso4138.constant_radius(ts, circle, vehicle.wheelbase, vehicle=result.vehicle)
    k = linear_bicycle.understeer_gradient(vehicle)
    assert res.k_analytic == pytest.approx(k, rel=1e-9)
    assert res.fit.understeer_gradient == pytest.approx(k, rel=2.1e-3)
    assert abs(res.k_error_pct) < 0.21
    # No friction limit: the car holds the circle to the end, past mu g of a real tyre.
    assert res.end_reason == 'run end' and res.limit > G


@pytest.mark.slow
def test_limit_of_the_magic_formula_car_is_below_mu_g() -> None:
    result = runner.simulate('iso4138_constant_radius')
    ts = TimeSeries({c: result.column(c) for c in COLUMNS}, result.scenario.name)
    mu = friction(result.vehicle)
    assert mu == 1.0
    res = iso4138.constant_radius(ts, CIRCLE, 3.2, vehicle=result.vehicle, mu=mu)
    # Each axle's force is at most mu Fz, so m ay <= mu m g; the rear tyre also carries the
    # drive force (combined slip), so the car leaves the circle (spins) below it.
    assert res.limit_reached and res.friction_bound == pytest.approx(mu * G)
    assert 0.8 * mu * G < res.limit < mu * G
    # At the limit the car is still on its circle: its path and turning radius R' within
    # PATH_TOLERANCE (5 %) of R, so the speed there, sqrt(ay R'), is sqrt(ay R) within
    # sqrt(1.05) - 1 = 2.5 % (measured: 0.5 %).
    assert iso4138.PATH_TOLERANCE == 0.05
    assert res.limit_speed == pytest.approx(math.sqrt(res.limit * CIRCLE.radius), rel=0.025)


def test_circle_of_other_scenarios_is_none() -> None:
    for name in ('iso3888_double_lane_change', 'slowly_increasing_steer_v1',
                 'handling_v1_step_u20'):  # fmt: skip
        assert iso4138.circle_of(load_scenario(name)) is None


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
    result = iso4138.steady_state_circular(t, steer, ay)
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
    left = iso4138.steady_state_circular(t, 0.03 + 0.002 * ay, ay)
    right = iso4138.steady_state_circular(t, -(0.03 + 0.002 * ay), -ay)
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
    fit = iso4138.steady_state_circular(
        c['t'], c['steering_angle'], c['ay'], curvature=c['r'] / c['u'],
        wheelbase=vehicle.wheelbase,
    )  # fmt: skip
    k = linear_bicycle.understeer_gradient(vehicle)
    assert fit.understeer_gradient == pytest.approx(k, rel=5e-3)


def test_curvature_needs_the_wheelbase() -> None:
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(AnalysisError, match='wheelbase'):
        iso4138.steady_state_circular(t, t, 5 * t, curvature=t)
