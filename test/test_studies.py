"""Document 001 handling study and document 002 drag race through the in-process runner."""

from __future__ import annotations

import functools
import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from vehicle_sim import studies
from vehicle_sim.control.spec import PathSpec
from vehicle_sim.control.speed import SpeedProfile
from vehicle_sim.manoeuvres.lane_change import LaneChange, scenario_track
from vehicle_sim.params import VehicleParams, load_vehicle
from vehicle_sim.physics.linear_bicycle import (
    VEHICLE_1,
    VEHICLE_2,
    HandlingVehicle,
    steady_state_yaw_gain,
)
from vehicle_sim.physics.magic_formula import SURFACES
from vehicle_sim.physics.wheel import AxleInput
from vehicle_sim.runner import simulate
from vehicle_sim.scenario import Scenario, load_scenario

STEER = 0.035  # [rad] document 001's df
VEHICLES = {1: VEHICLE_1, 2: VEHICLE_2}
STEP_CASES = [(n, u) for n in VEHICLES for u in studies.HANDLING_SPEEDS]
SURFACE_KEYS = {'dry': 'dry_asphalt', 'wet': 'wet_asphalt', 'ice': 'ice'}
# Forced response after 6 s of settling (slowest mode of vehicle 1 at 50 m/s: 1/|Re| = 0.52 s,
# i.e. 11.5 time constants): the measured residual against the exact fixed point is 5.6e-7.
SETTLE_REL = 1e-5
PRESETS = [(f'handling_vehicle{n}{s}', n) for n in VEHICLES for s in ('_linear', '', '_lt')]


@pytest.fixture(scope='module')
def run() -> studies.Simulate:
    """``simulate`` with each scenario run once per module."""
    return functools.cache(simulate)


def linear_axle_slip_angles(vehicle: HandlingVehicle, u: float) -> tuple[float, float]:
    """Steady slip angles [rad] of the linear bicycle: Fy = m ay (b, a)/L over (Cf, Cr)."""
    axle_force = vehicle.m * u * steady_state_yaw_gain(vehicle, u) * STEER / vehicle.wheelbase
    return axle_force * vehicle.b / vehicle.cf, axle_force * vehicle.a / vehicle.cr


def atan2_steady_yaw_rate(vehicle: HandlingVehicle, u: float) -> float:
    """Exact steady r [rad/s] of the simulated linear chassis, whose tyres use atan2 slip angles.

    Fy = C atan(x) with x the small-angle slip, so x = tan(Fy/C); with the steady axle forces
    Fyf = m u r b/L, Fyr = m u r a/L the kinematics x_f - x_r = delta - L r/u give
    delta = L r/u + tan(kf r) - tan(kr r), solved for r.
    """
    lw = vehicle.wheelbase
    kf = vehicle.m * u * vehicle.b / (lw * vehicle.cf)
    kr = vehicle.m * u * vehicle.a / (lw * vehicle.cr)
    guess = steady_state_yaw_gain(vehicle, u) * STEER
    return brentq(
        lambda r: lw * r / u + math.tan(kf * r) - math.tan(kr * r) - STEER,
        0.5 * guess,
        1.5 * guess,
        xtol=1e-15,
    )


@pytest.mark.parametrize(('preset', 'number'), PRESETS)
def test_presets_carry_the_linear_bicycle_numbers(preset: str, number: int) -> None:
    c = load_vehicle(preset).chassis
    v = VEHICLES[number]
    got = (c.mass, c.izz, c.a, c.b, c.h, c.track)
    assert got == (v.m, v.izz, v.a, v.b, v.h, v.track)


@pytest.mark.parametrize('end', ['front', 'rear'])
@pytest.mark.parametrize(('preset', 'number'), PRESETS)
def test_axle_cornering_stiffness_at_static_load_is_cf_cr(
    preset: str, number: int, end: str
) -> None:
    params = load_vehicle(preset)
    axle = getattr(params.build(), end)
    c = params.chassis
    fz = c.mass * c.g * (c.b if end == 'front' else c.a) / c.wheelbase
    v = VEHICLES[number]
    # alpha = 1e-6 rad: the Magic Formula's cubic term is (B_y alpha)^2 ~ 1e-9 relative.
    alpha, u = 1e-6, 20.0
    f = axle.forces(AxleInput(u, -u * alpha, fz, 0.0, 0.0, 0.0), u / axle.radius)
    assert f.fy / alpha == pytest.approx(v.cf if end == 'front' else v.cr, rel=1e-8)


@pytest.mark.parametrize(('number', 'u'), STEP_CASES)
def test_step_steer_settles_on_the_analytic_yaw_rate(
    run: studies.Simulate, number: int, u: int
) -> None:
    """Tolerance: forward Euler has the continuous steady state as its fixed point, so the only
    model difference is the tyre's atan2 slip angle, Fy = C atan(x) instead of C x. To first
    order it shifts delta by (alpha_f^3 - alpha_r^3)/3, i.e. r by -(af^3 - ar^3)/(3 delta):
    2e-7 at 5 m/s, 9.3e-3 for vehicle 1 at 50 m/s (alpha_f = 0.131 rad). That estimate bounds
    the measured error (it overestimates by ~2 %) and settling adds < SETTLE_REL."""
    vehicle = VEHICLES[number]
    result = run(studies.step_scenario_name(number, u))
    r_sim = studies.steady_state_yaw_rate(result)
    r_lin = steady_state_yaw_gain(vehicle, u) * STEER
    af, ar = linear_axle_slip_angles(vehicle, u)
    rel = (af**3 - ar**3) / (3.0 * STEER)
    assert r_sim == pytest.approx(r_lin, rel=rel + SETTLE_REL)
    assert r_sim <= r_lin  # tan grows faster than its argument: the atan2 tyre gives less r


@pytest.mark.parametrize(('number', 'u'), STEP_CASES)
def test_step_steer_settles_on_the_atan2_fixed_point(
    run: studies.Simulate, number: int, u: int
) -> None:
    """Without the small-angle difference only settling remains (see SETTLE_REL)."""
    result = run(studies.step_scenario_name(number, u))
    expected = atan2_steady_yaw_rate(VEHICLES[number], u)
    assert studies.steady_state_yaw_rate(result) == pytest.approx(expected, rel=SETTLE_REL)


def test_vehicle1_at_50_reproduces_the_hand_calculation(run: studies.Simulate) -> None:
    """Document 001's validation: Rss = 0.1926813472 rad/s (11.03 deg/s) at U = 50 m/s.

    The analytic gain reproduces it to its 10 digits; the simulation is 0.91 % lower from the
    atan2 slip angles (alpha_f = 0.13 rad, see the step-steer tolerance), inside 1 %.
    """
    assert steady_state_yaw_gain(VEHICLE_1, 50.0) * STEER == pytest.approx(0.1926813472, rel=1e-9)
    r_sim = studies.steady_state_yaw_rate(run('handling_v1_step_u50'))
    assert r_sim == pytest.approx(0.1927, rel=1e-2)
    assert math.degrees(r_sim) == pytest.approx(11.03, rel=1e-2)


@pytest.mark.parametrize('number', list(VEHICLES))
def test_handling_sweep_covers_the_ten_speeds(run: studies.Simulate, number: int) -> None:
    rows = studies.handling_sweep(number, run)
    assert [u for u, _, _ in rows] == [float(u) for u in studies.HANDLING_SPEEDS]
    for u, r_sim, r_an in rows:
        assert r_an == pytest.approx(steady_state_yaw_gain(VEHICLES[number], u) * STEER, rel=1e-12)
        # Widest case of the step-steer tolerance: 9.3e-3 (vehicle 1, 50 m/s).
        assert r_sim == pytest.approx(r_an, rel=1e-2)


CHIRPS = [
    f'handling_v{n}_chirp_u{u}{lt}' for n in VEHICLES for u in (20, 50) for lt in ('', '_lt')
]


@pytest.mark.parametrize('name', CHIRPS)
def test_chirp_runs_are_finite_and_reach_the_amplitude(run: studies.Simulate, name: str) -> None:
    result = run(name)
    assert np.all(np.isfinite(result.data))
    steer = result.column('steering_angle')
    assert np.max(np.abs(steer)) == pytest.approx(STEER, rel=1e-4)
    assert np.max(np.abs(result.column('ay'))) > 0.0


@pytest.mark.parametrize('number', list(VEHICLES))
def test_load_transfer_does_not_raise_peak_ay_at_50(run: studies.Simulate, number: int) -> None:
    """With Fz/2 +- dfz on the two tyres of an axle the axle grip can only drop for a tyre whose
    force is concave in load. The Magic Formula tyre here is exactly proportional to Fz (D and
    B_y D are per unit load), so the two peaks agree to rounding (see the next test); 1e-12
    relative allows for the different summation order of two half-load tyres."""
    peak = np.max(np.abs(run(f'handling_v{number}_chirp_u50').column('ay')))
    peak_lt = np.max(np.abs(run(f'handling_v{number}_chirp_u50_lt').column('ay')))
    assert peak_lt <= peak * (1.0 + 1e-12)


@pytest.mark.parametrize('dfz_share', [0.0, 0.1, 0.3, 0.5])
def test_axle_pair_loses_grip_with_load_transfer(dfz_share: float) -> None:
    """Analytic: with F = Fz (1 - q (Fz - Fz0)/Fz0) g(slip), two tyres at Fz0 +- d give
    2 Fz0 (1 - q (d/Fz0)^2) g(slip): the axle's force falls with the square of the transfer."""
    params = load_vehicle('handling_vehicle1_lt')
    axle = params.front_tyre.build()
    mf = params.front_tyre.magic_formula
    fz0, q = mf.fz_nominal, mf.load_sensitivity
    d = dfz_share * fz0
    inp = AxleInput(20.0, -1.0, 2.0 * fz0, d, 0.0, 0.0)
    with_lt = axle.forces(inp, 20.0 / axle.radius).fy
    none = axle.forces(inp._replace(dfz=0.0), 20.0 / axle.radius).fy
    assert with_lt == pytest.approx(none * (1.0 - q * (d / fz0) ** 2), rel=1e-12)


@pytest.mark.parametrize('number', VEHICLES)
def test_load_transfer_lowers_peak_ay_at_50(run: studies.Simulate, number: int) -> None:
    """At 50 m/s the sweep saturates the axles; lateral load transfer costs grip (above), so
    the peak lateral acceleration must drop measurably (more than 1 %)."""
    lt = run(f'handling_v{number}_chirp_u50_lt')
    dfz = np.abs(lt.column('dfz_front'))
    assert np.max(dfz) > 0.1 * 0.5 * lt.column('fz_front')[0]
    peak = np.max(np.abs(run(f'handling_v{number}_chirp_u50').column('ay')))
    peak_lt = np.max(np.abs(lt.column('ay')))
    assert peak_lt < 0.99 * peak


@pytest.fixture(scope='module')
def drag_table(run: studies.Simulate) -> dict[tuple[str, str], float | None]:
    return studies.drag_race_table(run)


@pytest.mark.slow
@pytest.mark.parametrize('key', [(d, s) for d in studies.DRIVES for s in studies.SURFACES])
def test_every_drag_race_passes_100_m(
    run: studies.Simulate, drag_table: dict[tuple[str, str], float | None], key: tuple[str, str]
) -> None:
    t100 = drag_table[key]
    result = run(studies.drag_scenario_name(*key))
    assert t100 is not None and 0.0 < t100 < result.scenario.duration
    assert np.all(np.isfinite(result.data))
    x, t = result.column('x'), result.column('t')
    assert float(np.interp(t100, t, x) - x[0]) == pytest.approx(100.0, abs=1e-6)


@pytest.mark.parametrize('drive', studies.DRIVES)
def test_dry_beats_wet_beats_ice(
    drag_table: dict[tuple[str, str], float | None], drive: str
) -> None:
    dry, wet, ice = (drag_table[(drive, s)] for s in studies.SURFACES)
    assert dry is not None and wet is not None and ice is not None
    assert dry < wet < ice


@pytest.mark.parametrize('surface', ['wet', 'ice'])
def test_fwd_beats_rwd_when_grip_limited(
    drag_table: dict[tuple[str, str], float | None], surface: str
) -> None:
    """Document 002's verdict (FWD faster), for this 60/40 car: grip-limited accelerations
    mu g 0.6/(1 + mu h/L) (FWD) and mu g 0.4/(1 - mu h/L) (RWD), h/L = 0.206, favour FWD
    for mu < 0.98, i.e. on wet asphalt and ice."""
    fwd, rwd = drag_table[('fwd', surface)], drag_table[('rwd', surface)]
    assert fwd is not None and rwd is not None
    assert fwd < rwd


def surface_peak(vehicle: VehicleParams, end: str) -> float:
    """Peak pure-longitudinal Fx/Fz [-] of the built tyre over traction slip 0..0.99: a 1e-3
    grid, then a bounded Brent search in the cells either side of the best sample."""
    axle = getattr(vehicle.build(), end)
    fz, vx = 4000.0, 10.0

    def fx(kappa: float) -> float:
        omega = vx / (1.0 - kappa) / axle.radius  # kappa = (omega R - vx) / (omega R)
        return axle.forces(AxleInput(vx, 0.0, fz, 0.0, 0.0, 0.0), omega).fx / fz

    grid = np.linspace(0.0, 0.99, 991)
    best = float(grid[int(np.argmax([fx(k) for k in grid]))])
    found = minimize_scalar(
        lambda k: -fx(k),
        bounds=(max(best - 1e-3, 0.0), min(best + 1e-3, 0.99)),
        method='bounded',
        options={'xatol': 1e-10},
    )
    return -float(found.fun)


@pytest.mark.parametrize('end', ['front', 'rear'])
@pytest.mark.parametrize(
    ('drive', 'surface'), [(d, s) for d in studies.DRIVES for s in SURFACE_KEYS]
)
def test_surface_override_sets_the_tyre_peak(drive: str, surface: str, end: str) -> None:
    """Document 002 table values reach both tyres; with C > 1 the curve's peak is exactly D, so
    dry 1.0, wet 0.6, ice 0.1 (search tolerance 1e-10 in slip on a flat top: < 1e-9)."""
    vehicle = load_scenario(studies.drag_scenario_name(drive, surface)).load_vehicle()
    table = SURFACES[SURFACE_KEYS[surface]]
    assert getattr(vehicle, f'{end}_tyre').magic_formula.surface == table
    assert surface_peak(vehicle, end) == pytest.approx(table.d, rel=1e-9)


@pytest.fixture(scope='module')
def dlc_base() -> Scenario:
    return load_scenario(studies.DLC_SCENARIO)


def released_at(scenario: Scenario, release_x: float) -> Scenario:
    """``scenario`` with its speed controller's throttle release at ``release_x`` [m]."""
    follower, speed = scenario.controllers
    params = replace(speed.params, release_x=release_x)
    return replace(scenario, controllers=(follower, replace(speed, params=params)))


@pytest.mark.parametrize(('vehicle', 'width'), [('ex4_car', 1.8), ('handling_vehicle2', 2.2)])
def test_dlc_scenario_lays_the_lanes_out_for_the_vehicle(
    dlc_base: Scenario, vehicle: str, width: float
) -> None:
    s = studies.dlc_scenario(dlc_base, vehicle, 72.0)
    track = scenario_track(s)
    assert track is not None and track.width == pytest.approx(width) and track.start == 30.0
    assert s.initial_u == 20.0 and s.controllers[1].profile == SpeedProfile.constant(20.0)
    assert s.duration == pytest.approx((91.0 + studies.DLC_RUN_OUT_M) / 20.0)
    assert s.load_vehicle().chassis.constant_speed is False


def test_dlc_scenario_keeps_the_base_line_and_margin(dlc_base: Scenario) -> None:
    follower = replace(dlc_base.controllers[0], path=PathSpec('iso3888_2', (
        ('vehicle_width', 1.8), ('start', 30.0), ('line', 'centreline'), ('margin', 0.2),
    )))  # fmt: skip
    base = replace(dlc_base, controllers=(follower, dlc_base.controllers[1]))
    path = studies.dlc_scenario(base, 'handling_vehicle2', 72.0).controllers[0].path
    assert path is not None
    assert dict(path.values) == {
        'vehicle_width': pytest.approx(2.2), 'start': 30.0, 'line': 'centreline', 'margin': 0.2,
    }  # fmt: skip


def test_highest_passing_speed_is_the_fastest_pass() -> None:
    def point(vehicle: str, kmh: float, passed: bool) -> studies.DlcPoint:
        metrics = LaneChange(passed, () if passed else (1,), None, 0.0, 0.0, 0.0, None, 0.0)
        return studies.DlcPoint(vehicle, kmh, 1.8, metrics)

    points = [point('a', 60.0, True), point('a', 65.0, False), point('a', 70.0, True)]
    points += [point('b', 60.0, False)]
    assert studies.highest_passing_speed(points, 'a') == 70.0
    assert studies.highest_passing_speed(points, 'b') is None


def test_sweep_of_the_exercise_car_agrees_with_its_single_runs(dlc_base: Scenario) -> None:
    points = studies.dlc_sweep(['ex4_car'], [60.0, 100.0])
    assert [(p.speed_kmh, p.result.passed) for p in points] == [(60.0, True), (100.0, False)]
    assert studies.highest_passing_speed(points, 'ex4_car') == 60.0
    single = studies.dlc_point(studies.dlc_scenario(dlc_base, 'ex4_car', 100.0)).result
    assert single == points[1].result


def test_vehicle_1_spins_at_55_kmh_only_when_the_speed_is_held(dlc_base: Scenario) -> None:
    """Near its friction limit (ay 9.2-9.4 m/s^2 of mu g = 9.81) handling vehicle 1 misses the
    cones either way; holding 55 km/h puts drive torque on the saturated rear axle and the car
    spins (|beta| 146 deg), coasting from the track's entry it slides (|beta| 7.9 deg)."""
    s = studies.dlc_scenario(dlc_base, 'handling_vehicle1', 55.0)
    held = studies.dlc_point(released_at(s, math.inf)).result
    coasting = studies.dlc_point(s).result
    assert held.peak_body_slip > math.radians(90.0)
    assert coasting.peak_body_slip < math.radians(10.0)
    assert not held.passed and not coasting.passed


def readme_row(point: studies.DlcPoint) -> str:
    """One row of the README's entry-speed table, as it prints a point."""
    vehicle, width, kmh, passed, hit, ay, yaw_rate, beta, deviation, clearance = studies.dlc_row(
        point
    )
    return (
        f'| {vehicle} ({width:g} m) | {kmh:g} | {"pass" if passed else "FAIL"} | {hit} | '
        f'{ay:.2f} | {yaw_rate:.2f} | {beta:.1f} | {deviation:.2f} | {clearance:+.3f} |'
    )


def test_the_readme_sweep_table_is_the_sweep(repo_root: Path) -> None:
    """The README's table (Manoeuvres, entry-speed sweep) is what ``dlc-sweep`` prints now."""
    text = (repo_root / 'README.md').read_text()
    vehicles = '|'.join(studies.DLC_VEHICLES)
    rows = [m.group(1) for m in re.finditer(rf'^  (\| (?:{vehicles}) \(.*\|)$', text, re.M)]
    points = studies.dlc_sweep()
    assert rows == [readme_row(p) for p in points]
