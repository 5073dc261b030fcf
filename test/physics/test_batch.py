"""The batch engine answers every case as the scalar runner does, bit for bit.

The reference is :func:`vehicle_sim.runner.run` (which the graph equals bit for bit). The
agreement norm, per case and per signal (column): max_k |batch - scalar| / max(max_k |scalar|,
FLOOR), at most TOLERANCE (the issue's bound). FLOOR = 1e-9 (SI units: a nanometre,
nanoradian, nanonewton) only matters for a column that is identically zero in the scalar run
(no drive torque, no lateral load transfer): there it asks the batch for |error| <= 1e-21, that
is zero as well. Beyond the tolerance every column is checked bit for bit: the compiled kernel
does the scalar step's float operations in its order with the same C library functions.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from vehicle_sim.params import VehicleParams
from vehicle_sim.physics import batch, batch_kernel
from vehicle_sim.physics.batch import batchable, iter_batch, run_batch
from vehicle_sim.physics.step import COLUMNS
from vehicle_sim.runner import DivergedRun, SimResult, run
from vehicle_sim.scenario import Scenario, load_scenario, scenario_names

TOLERANCE = 1e-12
FLOOR = 1e-9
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
    assert got.data.tobytes() == want.data.tobytes(), scenario.name


class Paths:
    """Which cases the kernel stepped and which the scalar runner answered."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.kernel = 0
        self.scalar: list[str] = []
        kernel, scalar = batch_kernel.run_block, batch.scalar

        def counted(*args: Any) -> None:
            self.kernel += len(args[3])  # rows: one per case
            kernel(*args)

        def recorded(scenario: Scenario, params: VehicleParams) -> Any:
            self.scalar.append(scenario.name)
            return scalar(scenario, params)

        monkeypatch.setattr(batch_kernel, 'run_block', counted)
        monkeypatch.setattr(batch, 'scalar', recorded)


@pytest.fixture
def paths(monkeypatch: pytest.MonkeyPatch) -> Iterator[Paths]:
    yield Paths(monkeypatch)


def _low_speed() -> list[Scenario]:
    """Exercise-4 cases near standstill (the regularised slip, the bounded force of a large
    wheel-speed change): a launch from 0.2 m/s at 3000 N m, and braking at 3000 N m from 3 m/s
    until the car stands."""
    launch = dataclasses.replace(load_scenario('ex4_rwd_3000'), name='ex4_launch', initial_u=0.2)
    braking = load_scenario('ex4_braking')
    brake = dataclasses.replace(braking.events[1], value=3000.0, start_step=100)
    stop = dataclasses.replace(braking, name='ex4_stop', initial_u=3.0, duration=3.0,
                               events=(braking.events[0], brake))  # fmt: skip
    return [launch, stop]


@pytest.fixture(scope='module')
def ex4() -> list[Scenario]:
    scenarios = [load_scenario(name) for name in EX4] + _low_speed()
    assert all(not sc.controllers for sc in scenarios)  # open loop, every one
    return scenarios


def test_every_exercise_4_case_agrees_with_the_scalar_runner(
    ex4: list[Scenario], paths: Paths
) -> None:
    got = run_batch(ex4)
    assert paths.kernel == len(ex4) and paths.scalar == []  # all through the compiled kernel
    for scenario, result in zip(ex4, got, strict=True):
        vehicle = scenario.load_vehicle()
        assert batchable(scenario, vehicle.build())
        assert_agrees(result, scenario, vehicle)


def _branches(scenario: Scenario) -> dict[str, int]:
    """Steps of the scalar run where a tyre is regularised, slides, and whether it spins."""
    vehicle = scenario.load_vehicle()
    c, ch = run(scenario, vehicle).columns, vehicle.chassis
    vy1, delta = c['v'] + ch.a * c['r'], c['steering_angle']
    wheel = {
        'front': (c['u'] * np.cos(delta) + vy1 * np.sin(delta),
                  -c['u'] * np.sin(delta) + vy1 * np.cos(delta)),
        'rear': (c['u'], c['v'] - ch.b * c['r']),
    }  # fmt: skip
    out = {'regularised': 0, 'sliding': 0, 'spin': int(np.abs(c['yaw']).max() > np.pi / 2)}
    for axle, tyre in (('front', vehicle.front_tyre), ('rear', vehicle.rear_tyre)):
        (vx, vsy), b = wheel[axle], tyre.brush
        vr, fz = b.radius * c[f'omega_{axle}'], c[f'fz_{axle}']
        sigma = np.hypot(vx - vr, vsy) / np.maximum(np.abs(vr), b.v_eps)
        rho = np.minimum(fz / b.c_z, b.radius)
        lam = 2.0 * b.c_p * rho * (2.0 * b.radius - rho) / (3.0 * b.mu * fz) * sigma
        out['regularised'] += int(np.sum(np.abs(vr) < b.v_eps))
        out['sliding'] += int(np.sum(lam >= 1.0))
    return out


def test_the_exercise_4_cases_include_sliding_spin_and_the_low_speed_branch(
    ex4: list[Scenario],
) -> None:
    # Without these the agreement above would not cover those branches: the large step steer
    # saturates both axles and spins the car (yaw past a quarter turn); the launch and the stop
    # take the regularised slip near a standing wheel.
    seen = {sc.name: _branches(sc) for sc in ex4}
    assert seen['ex4_step_steer_large']['spin'] and seen['ex4_step_steer_large']['sliding']
    assert seen['ex4_launch']['regularised'] > 0 and seen['ex4_stop']['regularised'] > 0
    assert sum(s['sliding'] > 0 for s in seen.values()) >= 3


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
        ('ex4_braking', 10, 2.0),
        ('ex4_rwd_3000', 10, 2.0),
    ],
)
def test_random_variants_agree_with_the_scalar_runner(
    base_name: str, count: int, duration: float, paths: Paths
) -> None:
    base = dataclasses.replace(load_scenario(base_name), duration=duration)
    car = base.load_vehicle()
    rng = np.random.default_rng(22)
    cases = [_variant(rng, base, car) for _ in range(count)]
    got = run_batch([sc for sc, _ in cases], vehicles=[v for _, v in cases])
    assert paths.kernel == count and paths.scalar == []
    for (scenario, vehicle), result in zip(cases, got, strict=True):
        assert batchable(scenario, vehicle.build())
        assert_agrees(result, scenario, vehicle)


def test_a_diverging_case_gives_the_scalar_divergence_and_leaves_the_others_alone(
    paths: Paths,
) -> None:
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
    assert paths.kernel == 3 and paths.scalar == [scenario.name]  # stepped, then run again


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


def test_iterated_blocks_reuse_one_array_and_give_each_case_its_rows() -> None:
    base = dataclasses.replace(load_scenario('ex4_rwd_3000'), duration=0.2)
    car = base.load_vehicle()
    rng = np.random.default_rng(6)
    cases = [_variant(rng, base, car) for _ in range(5)]
    scenarios, vehicles = [sc for sc, _ in cases], [v for _, v in cases]
    kept = run_batch(scenarios, vehicles=vehicles)
    seen: list[np.ndarray] = []
    for i, got in iter_batch(scenarios, vehicles=vehicles, block_cases=2):
        assert isinstance(got, SimResult) and isinstance(kept[i], SimResult)
        assert got.data.tobytes() == kept[i].data.tobytes()  # type: ignore[union-attr]
        seen.append(got.data)
    assert np.shares_memory(seen[0], seen[2])  # the second block's rows where the first's were
    assert not np.shares_memory(kept[0].data, kept[2].data)  # type: ignore[union-attr]
    with pytest.raises(ValueError, match='block_cases 0: at least 1'):
        next(iter_batch(scenarios, vehicles=vehicles, block_cases=0))


def test_one_vehicle_per_scenario_or_an_error() -> None:
    scenario = load_scenario('ex4_braking')
    with pytest.raises(ValueError, match='1 vehicles for 2 scenarios'):
        run_batch([scenario, scenario], vehicles=[scenario.load_vehicle()])
    assert run_batch([]) == []
