"""The batch engine answers every case as the scalar runner does.

The reference is :func:`vehicle_sim.runner.run` (which the graph equals bit for bit). The
agreement norm, per case and per signal (column): max_k |batch - scalar| / max(max_k |scalar|,
FLOOR), at most TOLERANCE. FLOOR = 1e-9 (SI units: a nanometre, nanoradian, nanonewton) only
matters for a column that is identically zero in the scalar run (no drive torque, no lateral
load transfer): there it asks the batch for |error| <= 1e-21, that is zero as well, while every
physical signal of a run is many orders above it. Beyond the tolerance, the dynamics' columns
are checked bit for bit: only x, y, yaw (np.cos/np.sin of the yaw) and alpha (np.arctan2) are
computed by other functions than the scalar step's and may differ in the last bit.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vehicle_sim.params import VehicleParams
from vehicle_sim.physics.batch import batchable, run_batch
from vehicle_sim.physics.step import COLUMNS
from vehicle_sim.runner import DivergedRun, SimResult, run
from vehicle_sim.scenario import Scenario, load_scenario, scenario_names

TOLERANCE = 1e-12
FLOOR = 1e-9
#: The columns computed through NumPy's own transcendental functions (outputs only).
LAST_BIT = ('x', 'y', 'yaw', 'alpha_front', 'alpha_rear')
EXACT = [i for i, name in enumerate(COLUMNS) if name not in LAST_BIT]
EX4 = sorted(name for name in scenario_names() if name.startswith('ex4_'))


def deviation(batch: np.ndarray, scalar: np.ndarray) -> np.ndarray:
    """Per column: max |batch - scalar| / max(max |scalar|, FLOOR)."""
    scale = np.maximum(np.abs(scalar).max(axis=0), FLOOR)
    out: np.ndarray = np.abs(batch - scalar).max(axis=0) / scale
    return out


def assert_agrees(got: SimResult | Exception, scenario: Scenario, vehicle: VehicleParams) -> None:
    want = run(scenario, vehicle)
    assert isinstance(got, SimResult), got
    assert got.data.shape == want.data.shape
    worst = deviation(got.data, want.data)
    bad = {COLUMNS[i]: float(worst[i]) for i in np.flatnonzero(worst > TOLERANCE)}
    assert not bad, f'{scenario.name}: {bad}'
    assert np.array_equal(got.data[:, EXACT], want.data[:, EXACT]), scenario.name


@pytest.fixture(scope='module')
def ex4() -> list[tuple[Scenario, VehicleParams, SimResult | Exception]]:
    scenarios = [load_scenario(name) for name in EX4]
    assert all(not sc.controllers for sc in scenarios)  # open loop, every one
    vehicles = [sc.load_vehicle() for sc in scenarios]
    return list(zip(scenarios, vehicles, run_batch(scenarios), strict=True))


@pytest.mark.slow  # the seven 10 s runs, batch and scalar: about 15 s
@pytest.mark.parametrize('index', range(len(EX4)), ids=EX4)
def test_every_exercise_4_case_agrees_with_the_scalar_runner(
    ex4: list[tuple[Scenario, VehicleParams, SimResult | Exception]], index: int
) -> None:
    scenario, vehicle, got = ex4[index]
    assert batchable(scenario, vehicle.build())
    assert_agrees(got, scenario, vehicle)


def test_the_exercise_4_cases_include_sliding_and_spin() -> None:
    # The large step steer saturates the rear axle (full sliding) and the car spins: yaw passes
    # a quarter turn. Without it the agreement above would not cover those branches.
    result = run(load_scenario('ex4_step_steer_large'))
    assert np.abs(result.column('yaw')).max() > np.pi / 2


def _variant(
    rng: np.random.Generator, base: Scenario, car: VehicleParams
) -> tuple[Scenario, VehicleParams]:
    """A random variant: vehicle, tyre and chassis-mode parameters, initial state, events."""
    chassis = dataclasses.replace(
        car.chassis,
        mass=float(rng.uniform(900.0, 2500.0)),
        izz=float(rng.uniform(1500.0, 4000.0)),
        a=float(rng.uniform(1.0, 1.8)),
        b=float(rng.uniform(1.0, 1.8)),
        h=float(rng.uniform(0.3, 0.8)),
        drag_coefficient=float(rng.choice([0.0, 0.4])),
        grade=float(rng.uniform(-0.05, 0.05)),
        drive_split_front=float(rng.choice([0.0, 0.5, 1.0])),
        brake_bias_front=float(rng.uniform(0.5, 0.8)),
        constant_speed=bool(rng.random() < 0.2),
        longitudinal_load_transfer=bool(rng.random() < 0.8),
        lateral_load_transfer=bool(rng.random() < 0.2),
        model=str(rng.choice(['single_track', 'single_track', 'linear'])),
    )
    axles = []
    for axle in (car.front_tyre, car.rear_tyre):
        brush = dataclasses.replace(
            axle.brush,
            mu=float(rng.uniform(0.3, 1.3)),
            c_p=float(rng.uniform(5e6, 1.2e7)),
            c_z=float(rng.uniform(1.5e5, 3.5e5)),
            v_eps=float(rng.uniform(0.2, 1.0)),
        )
        axles.append(dataclasses.replace(
            axle,
            blocks={**axle.blocks, 'brush': brush},
            inertia=float(rng.uniform(0.8, 3.0)),
            rolling_resistance_offset=float(rng.choice([0.0, 0.01])),
        ))  # fmt: skip
    steer, torque = base.events
    events = (
        dataclasses.replace(steer, value=float(rng.uniform(-0.2, 0.2)),
                            start_step=int(rng.integers(0, base.steps // 3))),
        dataclasses.replace(torque, value=float(rng.uniform(0.0, 4000.0)),
                            start_step=int(rng.integers(0, base.steps))),
    )  # fmt: skip
    scenario = dataclasses.replace(
        base,
        name=f'{base.name}_variant',
        initial_u=float(rng.uniform(0.0, 35.0)),
        initial_v=float(rng.uniform(-1.0, 1.0)),
        initial_r=float(rng.uniform(-0.2, 0.2)),
        events=events,
    )
    return scenario, VehicleParams(chassis, *axles)


@pytest.mark.parametrize(
    ('base_name', 'count', 'duration'),
    [
        ('ex4_braking', 4, 0.6),
        pytest.param('ex4_braking', 10, 2.0, marks=pytest.mark.slow),
        pytest.param('ex4_rwd_3000', 10, 2.0, marks=pytest.mark.slow),
    ],
)
def test_random_variants_agree_with_the_scalar_runner(
    base_name: str, count: int, duration: float
) -> None:
    base = dataclasses.replace(load_scenario(base_name), duration=duration)
    car = base.load_vehicle()
    rng = np.random.default_rng(22)
    cases = [_variant(rng, base, car) for _ in range(count)]
    got = run_batch([sc for sc, _ in cases], vehicles=[v for _, v in cases])
    for (scenario, vehicle), result in zip(cases, got, strict=True):
        assert batchable(scenario, vehicle.build())
        assert_agrees(result, scenario, vehicle)


def test_a_diverging_case_gives_the_scalar_divergence_and_leaves_the_others_alone() -> None:
    scenario = dataclasses.replace(load_scenario('ex4_rwd_3000'), duration=2.0)
    car = scenario.load_vehicle()
    # A yaw inertia of 1e-9 kg m^2 makes the yaw rate explode once the steer is in.
    bad = dataclasses.replace(car, chassis=dataclasses.replace(car.chassis, mass=1e-3, izz=1e-9))
    with pytest.raises(DivergedRun) as scalar:
        run(scenario, bad)
    got = run_batch([scenario, scenario, scenario], vehicles=[car, bad, car])
    diverged = got[1]
    assert isinstance(diverged, DivergedRun)
    assert str(diverged) == str(scalar.value)
    assert np.array_equal(diverged.result.data, scalar.value.result.data)
    assert 0 < len(diverged.result.data) < scenario.steps + 1
    for result in (got[0], got[2]):
        assert_agrees(result, scenario, car)


def test_cases_of_different_durations_each_get_their_own_rows() -> None:
    base = load_scenario('ex4_step_steer_large')
    car = base.load_vehicle()
    scenarios = [dataclasses.replace(base, duration=d) for d in (1.5, 0.25, 1.0005, 0.0)]
    got = run_batch(scenarios, vehicles=[car] * len(scenarios))
    for scenario, result in zip(scenarios, got, strict=True):
        assert isinstance(result, SimResult)
        assert len(result.data) == scenario.steps + 1
        assert_agrees(result, scenario, car)


def test_cases_the_arrays_cannot_step_run_through_the_scalar_runner() -> None:
    step_steer = load_scenario('ex4_step_steer_small')
    car = step_steer.load_vehicle()
    linear_front = dataclasses.replace(
        car, front_tyre=dataclasses.replace(car.front_tyre, model='linear')
    )
    closed = dataclasses.replace(load_scenario('iso3888_double_lane_change'), duration=0.5)
    closed_car = closed.load_vehicle()
    assert closed.controllers
    assert not batchable(step_steer, linear_front.build())
    assert not batchable(closed, closed_car.build())
    short = dataclasses.replace(step_steer, duration=1.5)
    got = run_batch([short, closed, short], vehicles=[linear_front, closed_car, car])
    for scenario, vehicle, result in zip(
        (short, closed, short), (linear_front, closed_car, car), got, strict=True
    ):
        assert isinstance(result, SimResult)
        assert np.array_equal(result.data, run(scenario, vehicle).data) or vehicle is car
        assert_agrees(result, scenario, vehicle)


def test_the_scenarios_own_vehicles_are_loaded_when_none_are_given() -> None:
    scenario = dataclasses.replace(load_scenario('ex4_braking'), duration=0.5)
    (got,) = run_batch([scenario])
    assert_agrees(got, scenario, scenario.load_vehicle())


def test_cases_stepped_in_blocks_give_the_rows_of_one_block() -> None:
    base = dataclasses.replace(load_scenario('ex4_rwd_3000'), duration=0.3)
    car = base.load_vehicle()
    rng = np.random.default_rng(5)
    cases = [_variant(rng, base, car) for _ in range(5)]
    scenarios, vehicles = [sc for sc, _ in cases], [v for _, v in cases]
    whole = run_batch(scenarios, vehicles=vehicles)
    blocks = run_batch(scenarios, vehicles=vehicles, max_cases=2)
    for a, b in zip(whole, blocks, strict=True):
        assert isinstance(a, SimResult) and isinstance(b, SimResult)
        assert a.data.tobytes() == b.data.tobytes()
    with pytest.raises(ValueError, match='max_cases 0: at least 1'):
        run_batch(scenarios, vehicles=vehicles, max_cases=0)


def test_one_vehicle_per_scenario_or_an_error() -> None:
    scenario = load_scenario('ex4_braking')
    with pytest.raises(ValueError, match='1 vehicles for 2 scenarios'):
        run_batch([scenario, scenario], vehicles=[scenario.load_vehicle()])
    assert run_batch([]) == []
