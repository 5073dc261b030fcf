"""Single-track chassis: kinematics, loads with the ax memory, and the exercise-4 runs."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from vehicle_sim.physics.chassis import (
    ChassisParams,
    ChassisState,
    Commands,
    axle_inputs,
    axle_loads,
    chassis_step,
)
from vehicle_sim.physics.step import COLUMNS
from vehicle_sim.physics.tyre_types import TyreForces
from vehicle_sim.runner import SimResult, simulate
from vehicle_sim.scenario import scenario_names

M, G, H, L, B = 1500.0, 9.81, 0.6, 3.0, 1.5
RADIUS, IP = 0.3, 2.0
DT = 1e-3
DELTA = 0.02


@functools.cache
def result(name: str) -> SimResult:
    return simulate(name)


def rows(t0: float, t1: float) -> slice:
    return slice(round(t0 / DT), round(t1 / DT) + 1)


def neutral_yaw_rate(u: np.ndarray, delta: float = DELTA) -> np.ndarray:
    """Kinematic (neutral-steer) yaw rate u delta / L [rad/s]."""
    return u * delta / L


@pytest.mark.parametrize(('a', 'b'), [(1.5, 1.5), (1.2, 1.8), (1.0, 2.0), (2.0, 1.0)])
@pytest.mark.parametrize('u', [0.0, 20.0])
def test_loads_at_rest_of_ax_sum_to_the_weight(a: float, b: float, u: float) -> None:
    p = ChassisParams(a=a, b=b)
    fz1, fz2 = axle_loads(ChassisState(u, 0.0, 0.0), p)
    assert fz1 + fz2 == p.mass * p.g
    assert fz1 == pytest.approx(p.mass * p.g * b / (a + b), rel=1e-15)


@pytest.mark.parametrize('ax', [-8.0, -3.2, 2.0, 6.4])
def test_loads_transfer_with_ax(ax: float) -> None:
    p = ChassisParams()
    fz1, fz2 = axle_loads(ChassisState(20.0, 0.0, 0.0, ax=ax), p)
    assert fz1 == pytest.approx(M * G * B / L - M * ax * H / L, rel=1e-12)
    assert fz1 + fz2 == pytest.approx(M * G, rel=1e-15)


def test_axle_kinematics() -> None:
    p = ChassisParams()
    state = ChassisState(20.0, 0.4, 0.3)
    delta = 0.05
    front, rear = axle_inputs(state, Commands(delta, 1000.0, 800.0), p)
    vy1 = 0.4 + 1.5 * 0.3
    assert front.vx == pytest.approx(20.0 * math.cos(delta) + vy1 * math.sin(delta), rel=1e-15)
    assert front.vsy == pytest.approx(-20.0 * math.sin(delta) + vy1 * math.cos(delta), rel=1e-15)
    assert (rear.vx, rear.vsy) == (20.0, pytest.approx(0.4 - 1.5 * 0.3, rel=1e-15))
    # RWD default; 75 / 25 brake split.
    assert (front.drive_torque, rear.drive_torque) == (0.0, 1000.0)
    assert (front.brake_torque, rear.brake_torque) == (600.0, 200.0)


def test_chassis_equations_of_motion() -> None:
    p = ChassisParams()
    state = ChassisState(20.0, 0.1, 0.05, yaw=0.3)
    delta = 0.04
    front = TyreForces(-500.0, 2000.0, -30.0, 0.0, 0.0, 0.0)
    rear = TyreForces(300.0, 1800.0, -25.0, 0.0, 0.0, 0.0)
    nxt = chassis_step(state, Commands(delta), front, rear, p, DT)
    fx1 = -500.0 * math.cos(delta) - 2000.0 * math.sin(delta)
    fy1 = -500.0 * math.sin(delta) + 2000.0 * math.cos(delta)
    ax = (fx1 + 300.0) / M
    ay = (fy1 + 1800.0) / M
    assert nxt.ax == pytest.approx(ax, rel=1e-12)
    assert nxt.ay == pytest.approx(ay, rel=1e-12)
    assert nxt.u == pytest.approx(20.0 + DT * (ax + 0.1 * 0.05), rel=1e-12)
    assert nxt.v == pytest.approx(0.1 + DT * (ay - 20.0 * 0.05), rel=1e-12)
    r_dot = (1.5 * fy1 - 1.5 * 1800.0 - 55.0) / 2700.0
    assert nxt.r == pytest.approx(0.05 + DT * r_dot, rel=1e-12)
    assert nxt.yaw == pytest.approx(0.3 + DT * 0.05, rel=1e-15)
    assert nxt.x == pytest.approx(DT * (20.0 * math.cos(0.3) - 0.1 * math.sin(0.3)), rel=1e-12)


def test_step_steer_small_is_near_neutral() -> None:
    c = result('ex4_step_steer_small').columns
    last = rows(9.0, 10.0)
    r_ss = c['r'][last].mean()
    neutral = neutral_yaw_rate(c['u'][last]).mean()
    # a = b and equal tyres: neutral in the linear bicycle model. The aligning moments (trail
    # a/3 on both axles acting against the yaw) and the degressive, load-dependent cornering
    # stiffness make it slightly understeer: ~2 % below u delta / L; 5 % bounds that.
    assert r_ss == pytest.approx(neutral, rel=0.05)
    assert r_ss < neutral


def test_braking_deceleration() -> None:
    c = result('ex4_braking').columns
    braking = rows(5.1, 10.0)
    # The wheels' spin inertia adds sum(Ip)/r^2 to the mass. Remaining terms: the steered front
    # tyre's lateral force Fy1 sin(delta) / m ~ 0.025 m/s^2 (0.8 %) and the slow drift of the
    # slip with speed; the first 0.1 s after the step is the slip build-up (tau ~ 10 ms).
    expected = (1500.0 / RADIUS) / (M + 2.0 * IP / RADIUS**2)
    np.testing.assert_allclose(-c['ax'][braking], expected, rtol=0.01)


@pytest.mark.parametrize('t', [0.0, 0.5, 4.0, 5.0, 5.001, 5.01, 6.0, 9.999, 10.0])
def test_braking_loads_use_the_previous_ax(t: float) -> None:
    c = result('ex4_braking').columns
    k = round(t / DT)
    ax_prev = c['ax'][k - 1] if k > 0 else 0.0
    # The same arithmetic up to operation order: 1e-9 is many orders above rounding.
    assert c['fz_front'][k] == pytest.approx(M * G * B / L - M * ax_prev * H / L, rel=1e-9)
    assert c['fz_rear'][k] == pytest.approx(M * G * (L - B) / L + M * ax_prev * H / L, rel=1e-9)
    if t > 5.0:
        assert c['fz_front'][k] > M * G * B / L > c['fz_rear'][k]


def test_braking_split_shows_in_the_wheel_torques() -> None:
    c = result('ex4_braking').columns
    braking = rows(5.0, 10.0)
    assert np.all(c['brake_torque'][braking] == 1500.0)
    # Per wheel Ip omega_dot = -M_b - r Fx exactly (semi-implicit update with the same Fx); the
    # wheels keep turning, so the brake acts fully: 75 % front, 25 % rear.
    front = -(IP * np.diff(c['omega_front']) / DT + RADIUS * c['fx_front'][:-1])[braking]
    rear = -(IP * np.diff(c['omega_rear']) / DT + RADIUS * c['fx_rear'][:-1])[braking]
    np.testing.assert_allclose(front, 0.75 * 1500.0, rtol=1e-9)
    np.testing.assert_allclose(rear, 0.25 * 1500.0, rtol=1e-9)
    assert np.all(c['omega_front'][braking] > 0.0)


def test_rwd_3000_spins() -> None:
    c = result('ex4_rwd_3000').columns
    after = rows(5.0, 10.0)
    beta = np.arctan2(c['v'][after], c['u'][after])
    # Exercise 4 d): the rear tyre saturates under drive + side force and the car spins out.
    assert np.max(np.abs(beta)) > 0.5 or np.max(c['kappa_rear'][after]) > 0.2
    assert np.max(c['kappa_rear'][after]) > 0.2
    assert np.max(np.abs(c['r'][after])) > 3.0 * DELTA * 20.0 / L


def test_fwd_3000_understeers() -> None:
    c = result('ex4_fwd_3000').columns
    after = rows(6.0, 10.0)
    # Exercise 4 e): the front wheel spins up, its side force collapses: the car runs straight.
    assert np.min(c['kappa_front'][after]) > 0.2
    last = rows(9.0, 10.0)
    assert c['r'][last].mean() < 0.5 * neutral_yaw_rate(c['u'][last]).mean()


@pytest.mark.parametrize('name', ['ex4_rwd_1000', 'ex4_fwd_1000'])
def test_1000_drive_keeps_grip(name: str) -> None:
    c = result(name).columns
    after = rows(5.1, 10.0)
    assert np.max(np.abs(c['kappa_front'][after])) < 0.05
    assert np.max(np.abs(c['kappa_rear'][after])) < 0.05


# The constant-radius runs on non-linear tyres: 10-25 s each.
SLOW_RUNS = {'iso4138_constant_radius', 'iso4138_v2', 'iso4138_v1_lt', 'iso4138_v2_lt'}


@pytest.mark.parametrize(
    'name',
    [pytest.param(n, marks=pytest.mark.slow) if n in SLOW_RUNS else n for n in scenario_names()],
)
def test_every_column_is_finite(name: str) -> None:
    res = result(name)
    data = res.data
    assert data.shape == (res.scenario.steps + 1, len(COLUMNS))
    assert np.all(np.isfinite(data))
