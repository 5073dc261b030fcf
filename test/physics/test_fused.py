"""The fused step of the in-process runner equals the reference step bit for bit.

The reference is :func:`vehicle_sim.physics.step.step` (and, per axle, ``Axle.step``), the
functions the graph's nodes call; equal bytes (NaN, -0.0 and all) on random states, commands and
axle inputs, for every preset and for variants with every chassis option on.
"""

from __future__ import annotations

import dataclasses
import math
import struct
from collections.abc import Sequence

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vehicle_sim.catalogue import scenario_names
from vehicle_sim.params import AxleParams, VehicleParams, load_vehicle, preset_names
from vehicle_sim.physics import fused
from vehicle_sim.physics.chassis import ChassisParams, ChassisState, Commands
from vehicle_sim.physics.step import COLUMNS, SimState, VehicleModel, initial_state, step
from vehicle_sim.runner import run
from vehicle_sim.scenario import load_scenario

DT = 1e-3


def finite(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False)


def bits(values: Sequence[float]) -> bytes:
    """The values' float64 bytes: equal only if every value is the same float."""
    return struct.pack(f'{len(values)}d', *values)


def variants() -> dict[str, VehicleParams]:
    """Every preset, and the exercise car with each chassis option and two tyres per axle."""
    out = {name: load_vehicle(name) for name in preset_names()}
    ex4 = out['ex4_car']
    every = dataclasses.replace(
        ex4.chassis,
        lateral_load_transfer=True,
        drag_coefficient=0.4,
        grade=0.05,
        drive_split_front=0.3,
    )
    out['ex4_every_option'] = dataclasses.replace(
        ex4,
        chassis=every,
        front_tyre=dataclasses.replace(ex4.front_tyre, rolling_resistance_offset=0.01),
    )
    out['ex4_constant_speed'] = dataclasses.replace(
        ex4, chassis=dataclasses.replace(ex4.chassis, constant_speed=True)
    )
    out['ex4_no_transfer'] = dataclasses.replace(
        ex4, chassis=dataclasses.replace(ex4.chassis, longitudinal_load_transfer=False)
    )
    out['ex4_linear_chassis'] = dataclasses.replace(
        ex4, chassis=dataclasses.replace(ex4.chassis, model='linear')
    )
    out['brush_two_tyres'] = VehicleParams(
        chassis=ChassisParams(lateral_load_transfer=True),
        front_tyre=AxleParams(tyres=2),
        rear_tyre=AxleParams(tyres=2),
    )
    return out


VEHICLES = {name: params.build() for name, params in variants().items()}

speed = finite(-60.0, 60.0)  # [m/s]
lateral = finite(-15.0, 15.0)  # [m/s]
rate = finite(-3.0, 3.0)  # [rad/s]
accel = finite(-15.0, 15.0)  # [m/s^2]
position = finite(-1e4, 1e4)  # [m]
chassis_state = st.builds(
    ChassisState, speed, lateral, rate, position, position, finite(-10.0, 10.0), accel, accel
)
wheel_speed = finite(-250.0, 250.0)  # [rad/s]
commands = st.builds(
    Commands, finite(-0.6, 0.6), finite(-4000.0, 4000.0), finite(0.0, 4000.0)
)  # steer [rad], drive, brake [N m]


def fused_step(
    model: VehicleModel, state: SimState, cmd: Commands, k: int
) -> tuple[SimState, list[float]]:
    row = np.full((1, len(COLUMNS)), np.nan)  # a column the loop left unwritten stays NaN
    nxt = fused.run_chunk(fused.plan(model, DT), state, [cmd] * (k + 1), range(k, k + 1), row)
    return nxt, row[0].tolist()


@pytest.mark.parametrize('name', sorted(VEHICLES))
@settings(max_examples=150, deadline=None)
@given(
    state=chassis_state,
    omega_f=wheel_speed,
    omega_r=wheel_speed,
    cmd=commands,
    k=st.integers(0, 9),
)
def test_a_fused_step_is_the_reference_step(
    name: str, state: ChassisState, omega_f: float, omega_r: float, cmd: Commands, k: int
) -> None:
    model = VEHICLES[name]
    start = SimState(state, omega_f, omega_r)
    ref_next, ref_row = step(model, start, cmd, k * DT, DT)
    nxt, values = fused_step(model, start, cmd, k)
    assert len(values) == len(COLUMNS)
    assert bits(values) == bits(ref_row)
    assert bits((*nxt.chassis, nxt.omega_front, nxt.omega_rear)) == bits(
        (*ref_next.chassis, ref_next.omega_front, ref_next.omega_rear)
    )


# Axle inputs as the chassis hands them: wheel-frame speeds, loads from lifted to heavy.
axle_input = st.tuples(
    speed, lateral, finite(-500.0, 20000.0), finite(-2000.0, 2000.0), finite(-3000.0, 3000.0),
    finite(0.0, 3000.0), wheel_speed,
)  # fmt: skip
# ... and the common case the brush kernel inlines: rolling near free rolling, loaded.
rolling = st.builds(
    lambda vx, vsy, fz, drive, brake, slip: (
        vx, vx * vsy, fz, 0.0, drive, brake, vx * (1.0 + slip) / 0.3
    ),
    finite(2.0, 50.0), finite(-0.08, 0.08), finite(1000.0, 10000.0), finite(-500.0, 500.0),
    st.sampled_from([0.0, 100.0]), finite(-0.08, 0.08),
)  # fmt: skip
BRUSH = VEHICLES['ex4_car'].front


@settings(max_examples=2000, deadline=None)
@given(inputs=st.one_of(axle_input, rolling))
def test_the_brush_kernel_is_the_reference_axle_step(
    inputs: tuple[float, float, float, float, float, float, float],
) -> None:
    kernel = fused.brush_kernel(BRUSH, DT)
    reference = fused.reference_kernel(BRUSH, DT)
    assert bits(kernel(*inputs)) == bits(reference(*inputs))


def test_the_brush_kernel_inlines_the_rolling_case(monkeypatch: pytest.MonkeyPatch) -> None:
    """A loaded wheel rolling with a little slip takes no reference step (the fast path is
    used, not only correct)."""

    def refuse(axle: object, dt: float) -> object:
        return lambda *args: pytest.fail(f'the reference was called with {args}')

    monkeypatch.setattr(fused, 'reference_kernel', refuse)
    kernel = fused.brush_kernel(BRUSH, DT)
    fx, fy, mz, kappa, alpha, omega_next = kernel(20.0, -0.2, 7000.0, 0.0, 300.0, 0.0, 66.8)
    assert kappa == pytest.approx(0.3 * 66.8 / 20.0 - 1.0)
    assert alpha == math.atan2(0.2, 20.0)
    assert fx > 0.0 and fy > 0.0 and mz < 0.0


def test_other_axles_take_the_reference_step() -> None:
    """Two tyres per axle, the Magic Formula and the linear tyre have no inlined kernel."""
    for name in ('brush_two_tyres', 'handling_vehicle1', 'handling_vehicle1_linear'):
        model = VEHICLES[name]
        assert fused.axle_kernel(model.front, DT).__qualname__.startswith('reference_kernel')


# Past the 5 s brake and drive steps: lock-up and wheel spin, the brush kernel's other cases.
LONGER_S = {'ex4_braking': 6.0, 'ex4_fwd_3000': 6.0, 'ex4_rwd_3000': 6.0}


@pytest.mark.parametrize('name', scenario_names())
def test_a_run_is_the_reference_loop(name: str) -> None:
    """Every shipped scenario's vehicle and commands: the runner's rows over the first 2 s (or
    LONGER_S; launch, steps, chirps, two tyres, each chassis and tyre model) equal the reference
    step's, one step at a time (what the graph's nodes compute), byte for byte. A closed-loop
    scenario runs open loop here: its controllers would take the runner off the fused path."""
    shipped = load_scenario(name)
    duration = min(shipped.duration, LONGER_S.get(name, 2.0))
    scenario = dataclasses.replace(shipped, duration=duration, controllers=())
    vehicle = scenario.load_vehicle()
    model = vehicle.build()
    cmds, dt = scenario.command_list(), scenario.dt
    u, v, r = scenario.initial_u, scenario.initial_v, scenario.initial_r
    state = initial_state(model, u, v, r, cmds[0].steering_angle)
    rows = []
    for k, cmd in enumerate(cmds):
        state, row = step(model, state, cmd, k * dt, dt)
        rows.append(row)
    assert run(scenario, vehicle).data.tobytes() == np.array(rows).tobytes()
