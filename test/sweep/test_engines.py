from __future__ import annotations

import sys
import types
from collections.abc import Iterator, Sequence
from pathlib import Path

import pytest

from sweep.conftest import write_spec
from vehicle_sim import runner
from vehicle_sim.errors import SimulationError
from vehicle_sim.params import VehicleParams
from vehicle_sim.scenario import Scenario
from vehicle_sim.sweep import batch_engine, inprocess_engine
from vehicle_sim.sweep.engines import FAILED, LOST, OK, Block, lost_rows, metric_column, run_block
from vehicle_sim.sweep.spec import SweepSpec, load_spec


def _block(spec: SweepSpec, engine: str) -> Block:
    return Block(engine, spec.base, tuple(spec.cases()))


def test_a_case_that_fails_is_a_row_with_the_error(mixed_spec: SweepSpec) -> None:
    rows = run_block(_block(mixed_spec, 'inprocess'))
    assert [r['case_id'] for r in rows] == list(range(6))
    status = {(r['chassis.mass'], r['chassis.izz']): r['status'] for r in rows}
    assert status == {
        (1200.0, 1500.0): OK, (1400.0, 1500.0): OK, (-5.0, 1500.0): FAILED,
        (1200.0, 1e-6): FAILED, (1400.0, 1e-6): FAILED, (-5.0, 1e-6): FAILED,
    }  # fmt: skip
    bad_mass, diverged = rows[4], rows[1]
    assert 'chassis.mass = -5.0: must be a finite number > 0' in bad_mass['error']
    assert diverged['error'].startswith('the simulation diverged at step ')
    assert 'yaw_gain' not in diverged
    assert rows[0]['error'] == '' and rows[0]['yaw_gain'] > 0.0


def test_an_ok_rows_metrics_are_the_runs(mixed_spec: SweepSpec) -> None:
    """The row of the first case holds the metrics of the runner's result."""
    [first] = inprocess_engine.run_block(
        Block('inprocess', mixed_spec.base, (mixed_spec.cases()[0],))
    )
    from vehicle_sim.sweep import cases, measure

    built = cases.build(mixed_spec.base, mixed_spec.cases()[0])
    expected = measure.of_result(runner.run(built.scenario, built.vehicle), built.run_info)
    assert {n: first[n] for n, _, _ in expected} == {n: v for n, v, _ in expected}


class FakeBatch:
    """A stand-in of vehicle_sim.physics.batch.iter_batch: the scalar runner per case."""

    def __init__(self) -> None:
        self.calls: list[int] = []

    def iter_batch(
        self, scenarios: Sequence[Scenario], *, vehicles: Sequence[VehicleParams] | None = None
    ) -> Iterator[tuple[int, runner.SimResult | SimulationError]]:
        assert vehicles is not None and len(vehicles) == len(scenarios)
        self.calls.append(len(scenarios))
        for i, (scenario, vehicle) in enumerate(zip(scenarios, vehicles, strict=True)):
            try:
                yield i, runner.run(scenario, vehicle)
            except SimulationError as err:
                yield i, err


@pytest.fixture
def fake_batch(monkeypatch: pytest.MonkeyPatch) -> FakeBatch:
    fake = FakeBatch()
    module = types.ModuleType(batch_engine.BATCH_MODULE)
    module.iter_batch = fake.iter_batch  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, batch_engine.BATCH_MODULE, module)
    return fake


def test_the_batch_engine_gives_the_inprocess_rows(
    mixed_spec: SweepSpec, fake_batch: FakeBatch
) -> None:
    """The cases that build go to one batch (the others are failed rows before it)."""
    rows = run_block(_block(mixed_spec, 'batch'))
    assert fake_batch.calls == [4]  # the two of mass -5 never reach the batch
    assert rows == run_block(_block(mixed_spec, 'inprocess'))


def test_the_real_batch_engine_gives_the_inprocess_rows(mixed_spec: SweepSpec) -> None:
    """vehicle_sim.physics.batch itself (not a stand-in): every row as the scalar runner's,
    metrics within the batch engine's 1e-12 agreement (they are bit-equal on these cases)."""
    batch, scalar = (run_block(_block(mixed_spec, engine)) for engine in ('batch', 'inprocess'))
    assert [r['status'] for r in batch] == [r['status'] for r in scalar]
    assert [r['error'] for r in batch] == [r['error'] for r in scalar]
    for got, want in zip(batch, scalar, strict=True):
        assert got.keys() == want.keys()
        for key, value in want.items():
            if isinstance(value, float):
                assert got[key] == pytest.approx(value, rel=1e-12, abs=1e-300, nan_ok=True), key
            else:
                assert got[key] == value, key


def test_a_batch_that_raises_fails_each_of_its_cases(
    mixed_spec: SweepSpec, monkeypatch: pytest.MonkeyPatch
) -> None:
    module = types.ModuleType(batch_engine.BATCH_MODULE)

    def broken(scenarios: Sequence[Scenario], *, vehicles: object = None) -> Iterator[object]:
        raise MemoryError('no room for the arrays')

    module.iter_batch = broken  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, batch_engine.BATCH_MODULE, module)
    rows = run_block(_block(mixed_spec, 'batch'))
    assert {r['status'] for r in rows} == {FAILED}
    assert sum(r['error'] == 'MemoryError: no room for the arrays' for r in rows) == 4


def test_a_metric_named_as_a_swept_key_gets_its_own_column(tmp_path: Path) -> None:
    spec = load_spec(write_spec(tmp_path, {'grid': {'duration': [0.2]}}))
    [r] = run_block(_block(spec, 'inprocess'))
    assert r['duration'] == 0.2  # what was asked
    assert r['metric.duration'] == pytest.approx(0.2, rel=1e-12)  # what the run measured
    assert metric_column('yaw_gain', {'duration'}) == 'yaw_gain'


def test_a_block_lost_with_its_worker_is_a_lost_row_per_case(mixed_spec: SweepSpec) -> None:
    rows = lost_rows(_block(mixed_spec, 'inprocess'), OSError('worker killed'))
    assert [r['status'] for r in rows] == [LOST] * 6
    assert rows[0]['error'] == 'the worker running it failed: OSError: worker killed'


def test_a_closed_loop_case_runs_its_controllers(tmp_path: Path) -> None:
    """The double lane change's path follower and speed controller drive each case: the car
    enters at the scenario's 65 km/h and the lane change's own rows are in the row."""
    spec = load_spec(
        write_spec(
            tmp_path,
            {'scenario': 'iso3888_double_lane_change', 'grid': {'chassis.mass': [1300.0]}},
        )
    )
    [r] = run_block(_block(spec, 'inprocess'))
    assert r['status'] == OK, r['error']
    assert r['dlc_entry_speed'] == pytest.approx(65.0, abs=0.01)
    assert r['dlc_pass'] is True
