"""Property tests: every physics function returns finite numbers for any finite input, and
every registered tyre model has the properties a tyre must have.

Ranges are physically broad on purpose: zero and negative loads, standing and reversing wheels,
slip far beyond full sliding, steps across the allowed dt range.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vehicle_sim.params import AxleParams, VehicleParams
from vehicle_sim.physics.chassis import (
    ChassisParams,
    ChassisState,
    Commands,
    axle_inputs,
    chassis_step,
)
from vehicle_sim.physics.magic_formula import SURFACES
from vehicle_sim.physics.step import SimState, step
from vehicle_sim.physics.tyre_models import TYRE_MODELS
from vehicle_sim.physics.tyre_types import TyreForces, TyreModel
from vehicle_sim.physics.wheel import Axle, AxleInput, wheel_step


def finite(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False)


speed = finite(-200.0, 200.0)  # [m/s]
load = finite(-1e5, 1e6)  # [N]
wheel_speed = finite(-3000.0, 3000.0)  # [rad/s]
torque = finite(-1e5, 1e5)  # [N m]
resist = finite(0.0, 1e5)  # [N m]
step_size = finite(1e-5, 0.01)  # [s]
force = finite(-1e6, 1e6)  # [N]
rate = finite(-20.0, 20.0)  # [rad/s]
accel = finite(-100.0, 100.0)  # [m/s^2]
steer = finite(-0.6, 0.6)  # [rad]

CHASSIS = ChassisParams(lateral_load_transfer=True, drag_coefficient=0.4, grade=0.05)
VEHICLES = [
    VehicleParams().build(),
    VehicleParams(
        chassis=CHASSIS,
        front_tyre=AxleParams(tyres=2, rolling_resistance_offset=0.01),
        rear_tyre=AxleParams(tyres=2),
    ).build(),
]


def all_finite(values) -> bool:
    return all(math.isfinite(x) for x in values)


tyre_forces = st.builds(TyreForces, force, force, finite(-1e5, 1e5), speed, rate, force)
chassis_state = st.builds(
    ChassisState, speed, speed, rate, finite(-1e5, 1e5), finite(-1e5, 1e5), rate, accel, accel
)
commands = st.builds(Commands, steer, torque, resist)


def tyre_case(name: str, label: str = '', **changes: Any) -> Any:
    """A pytest param (tyre, friction limit mu or None) of a registered model's parameters."""
    spec = TYRE_MODELS[name]
    params = dataclasses.replace(spec.params(), **changes)
    return pytest.param(spec.build(params), spec.friction(params), id=label or name)


# Every registered model with its default block (collected from the registry, so a model
# registered in tyre_models.py is tested without an edit here), and variants whose limit differs:
# the default linear tyre is unsaturated (mu = 0), so only its saturated variant has a limit.
TYRES = [
    *(tyre_case(name) for name in TYRE_MODELS),
    tyre_case('linear', 'linear_mu_0.9', mu=0.9),
    tyre_case('magic_formula', 'magic_formula_ice', surface=SURFACES['ice']),
    tyre_case('brush', 'brush_mu_0.3', mu=0.3),
]
LIMITED = [case for case in TYRES if case.values[1] is not None]
AXLES = [
    pytest.param(
        Axle(TYRE_MODELS[name].build(TYRE_MODELS[name].params()), tyres, 2.0, offset), id=name
    )
    for name in TYRE_MODELS
    for tyres, offset in ((1, 0.0), (2, 0.01))
]
on_ground = finite(1.0, 1e6)  # [N]
# Below this sliding speed a slip may round to a zero force (subnormal slips), which is no
# sign error; at 0.01 m/s and 1 N every shipped model gives at least 1e-6 N.
CLEAR_SLIDING = 0.01  # [m/s]


@pytest.mark.parametrize(('tyre', 'mu'), TYRES)
@settings(max_examples=300, deadline=None)
@given(speed, speed, load, wheel_speed)
def test_tyre_is_finite(
    tyre: TyreModel, mu: float | None, vx: float, vsy: float, fz: float, omega: float
) -> None:
    assert all_finite(tyre.evaluate(vx, vsy, fz, omega))


@pytest.mark.parametrize(('tyre', 'mu'), TYRES)
@settings(max_examples=100, deadline=None)
@given(speed, speed, finite(-1e5, 0.0), wheel_speed)
def test_no_force_off_the_ground(
    tyre: TyreModel, mu: float | None, vx: float, vsy: float, fz: float, omega: float
) -> None:
    f = tyre.evaluate(vx, vsy, fz, omega)
    assert (f.fx, f.fy, f.mz, f.dfx_domega) == (0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize(('tyre', 'mu'), TYRES)
@settings(max_examples=300, deadline=None)
@given(speed, speed, on_ground, wheel_speed)
def test_force_opposes_slip(
    tyre: TyreModel, mu: float | None, vx: float, vsy: float, fz: float, omega: float
) -> None:
    # Each force component opposes the contact's sliding velocity V_s = (vx - omega r, vsy),
    # in drive and braking, forwards and reversing; a clear slip gives a force (a tyre that
    # returned zero would pass a sign test alone).
    f = tyre.evaluate(vx, vsy, fz, omega)
    vsx = vx - omega * tyre.radius
    assert f.fx * vsx <= 0.0 and f.fy * vsy <= 0.0
    if abs(vsx) >= CLEAR_SLIDING:
        assert f.fx * vsx < 0.0
    if abs(vsy) >= CLEAR_SLIDING:
        assert f.fy * vsy < 0.0


@pytest.mark.parametrize(('tyre', 'mu'), LIMITED)
@settings(max_examples=300, deadline=None)
@given(speed, speed, finite(0.0, 1e6), wheel_speed)
def test_force_within_friction_limit(
    tyre: TyreModel, mu: float, vx: float, vsy: float, fz: float, omega: float
) -> None:
    # |F| <= mu Fz: the brush model's 3 lambda (1 - lambda + lambda^2 / 3) = 1 - (1 - lambda)^3
    # <= 1; the Magic Formula's resultant Fz hypot(fx0 kappa, fy0 alpha) / s <= Fz max(fx0, fy0)
    # <= D Fz (sin <= 1, load sensitivity off); the saturated linear tyre is scaled to mu Fz.
    # Each takes a few roundings, so 1e-12 relative (thousands of ulps) covers them; the 1e-300
    # covers subnormal loads. The unsaturated linear tyre has no limit: it is not in LIMITED.
    f = tyre.evaluate(vx, vsy, fz, omega)
    assert math.hypot(f.fx, f.fy) <= mu * fz * (1.0 + 1e-12) + 1e-300


@pytest.mark.parametrize(('tyre', 'mu'), TYRES)
@settings(max_examples=300, deadline=None)
@given(speed, speed, load, wheel_speed)
def test_odd_in_slip_angle(
    tyre: TyreModel, mu: float | None, vx: float, vsy: float, fz: float, omega: float
) -> None:
    # The mirrored lateral velocity mirrors alpha, fy and mz and keeps fx and kappa. The shipped
    # models are exactly symmetric (negation is exact, atan2(-y, x) = -atan2(y, x), hypot is
    # even); 1e-12 of the larger value leaves room for a model whose two sides round apart.
    f = tyre.evaluate(vx, vsy, fz, omega)
    m = tyre.evaluate(vx, -vsy, fz, omega)
    for odd, a, b in (
        (False, f.fx, m.fx),
        (True, f.fy, m.fy),
        (True, f.mz, m.mz),
        (False, f.kappa, m.kappa),
        (True, f.alpha, m.alpha),
        (False, f.dfx_domega, m.dfx_domega),
    ):
        assert abs(a + b if odd else a - b) <= 1e-12 * max(abs(a), abs(b))


@settings(max_examples=300, deadline=None)
@given(wheel_speed, force, finite(-1e8, 1e8), torque, resist, finite(0.01, 100.0), step_size)
def test_wheel_step_is_finite(
    omega: float, fx: float, dfx: float, drive: float, res: float, inertia: float, dt: float
) -> None:
    upd = wheel_step(omega, fx, dfx, drive, res, inertia, 0.3, dt)
    assert all_finite(upd)


@pytest.mark.parametrize('axle', AXLES)
@settings(max_examples=300, deadline=None)
@given(speed, speed, load, finite(-2e4, 2e4), torque, resist, wheel_speed, step_size)
def test_axle_step_is_finite(
    axle: Axle,
    vx: float,
    vsy: float,
    fz: float,
    dfz: float,
    drive: float,
    brake: float,
    omega: float,
    dt: float,
) -> None:
    f, upd = axle.step(AxleInput(vx, vsy, fz, dfz, drive, brake), omega, dt)
    assert all_finite(f) and all_finite(upd)


@settings(max_examples=300, deadline=None)
@given(chassis_state, commands, tyre_forces, tyre_forces, step_size)
def test_chassis_is_finite(
    state: ChassisState, cmd: Commands, front: TyreForces, rear: TyreForces, dt: float
) -> None:
    for p in (ChassisParams(), CHASSIS, ChassisParams(model='linear')):
        fin, rin = axle_inputs(state, cmd, p)
        assert all_finite(fin) and all_finite(rin)
        assert all_finite(chassis_step(state, cmd, front, rear, p, dt))


@settings(max_examples=300, deadline=None)
@given(chassis_state, wheel_speed, wheel_speed, commands, step_size)
def test_vehicle_step_is_finite(
    state: ChassisState, omega_f: float, omega_r: float, cmd: Commands, dt: float
) -> None:
    for vehicle in VEHICLES:
        nxt, row = step(vehicle, SimState(state, omega_f, omega_r), cmd, 0.0, dt)
        assert all_finite(row)
        assert all_finite(nxt.chassis) and math.isfinite(nxt.omega_front)
        assert math.isfinite(nxt.omega_rear)
