"""Property tests: every physics function returns finite numbers for any finite input.

Ranges are physically broad on purpose: zero and negative loads, standing and reversing wheels,
slip far beyond full sliding, steps across the allowed dt range.
"""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from vehicle_sim.params import AxleParams, VehicleParams
from vehicle_sim.physics.brush import BrushParams, BrushTyre
from vehicle_sim.physics.chassis import (
    ChassisParams,
    ChassisState,
    Commands,
    axle_inputs,
    chassis_step,
)
from vehicle_sim.physics.step import SimState, step
from vehicle_sim.physics.tyre_types import TyreForces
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

TYRE = BrushTyre(BrushParams())
AXLE = Axle(TYRE, tyres=1, inertia=2.0)
AXLE2 = Axle(TYRE, tyres=2, inertia=2.0, rolling_resistance_offset=0.01)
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


@settings(max_examples=500, deadline=None)
@given(speed, speed, load, wheel_speed)
def test_brush_is_finite(vx: float, vsy: float, fz: float, omega: float) -> None:
    f = TYRE.evaluate(vx, vsy, fz, omega)
    assert all_finite(f)
    # |F| <= mu Fz up to rounding; the absolute slack covers subnormal loads.
    assert math.hypot(f.fx, f.fy) <= 1.2 * max(fz, 0.0) * (1.0 + 1e-12) + 1e-300


@settings(max_examples=300, deadline=None)
@given(wheel_speed, force, finite(-1e8, 1e8), torque, resist, finite(0.01, 100.0), step_size)
def test_wheel_step_is_finite(
    omega: float, fx: float, dfx: float, drive: float, res: float, inertia: float, dt: float
) -> None:
    upd = wheel_step(omega, fx, dfx, drive, res, inertia, 0.3, dt)
    assert all_finite(upd)


@settings(max_examples=300, deadline=None)
@given(speed, speed, load, finite(-2e4, 2e4), torque, resist, wheel_speed, step_size)
def test_axle_step_is_finite(
    vx: float,
    vsy: float,
    fz: float,
    dfz: float,
    drive: float,
    brake: float,
    omega: float,
    dt: float,
) -> None:
    inp = AxleInput(vx, vsy, fz, dfz, drive, brake)
    for axle in (AXLE, AXLE2):
        f, upd = axle.step(inp, omega, dt)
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
