"""In-process runner and the ``vehicle-sim simulate`` CLI: CSV layout, exit codes."""

from __future__ import annotations

import csv
import dataclasses
import math
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from vehicle_sim import runner
from vehicle_sim.cli.main import main
from vehicle_sim.graph import fields
from vehicle_sim.physics import fused
from vehicle_sim.physics.step import COLUMNS, initial_state, step
from vehicle_sim.runner import DivergedRun, run, simulate, write_csv
from vehicle_sim.scenario import load_scenario, resolve_scenario

Row = tuple[float, ...]


@pytest.fixture(scope='module')
def csv_rows(tmp_path_factory: pytest.TempPathFactory) -> list[list[str]]:
    out = tmp_path_factory.mktemp('sim') / 'sub' / 'steer.csv'
    assert main(['simulate', 'ex4_step_steer_small', '--csv', str(out)]) == 0
    with out.open(newline='') as fh:
        return list(csv.reader(fh))


def test_csv_header_is_the_step_row(csv_rows: list[list[str]]) -> None:
    assert tuple(csv_rows[0]) == COLUMNS
    assert len(set(COLUMNS)) == len(COLUMNS)


def test_csv_columns_are_the_topic_table_columns(csv_rows: list[list[str]]) -> None:
    """Every CSV column is carried by a topic field (so a bag has the same columns)."""
    assert set(csv_rows[0]) == set(fields.units())


def test_csv_has_one_row_per_step(csv_rows: list[list[str]]) -> None:
    body = csv_rows[1:]
    assert len(body) == 10001
    assert all(len(row) == len(csv_rows[0]) for row in body)


def test_csv_values_round_trip_exactly(csv_rows: list[list[str]]) -> None:
    data = np.array([[float(x) for x in row] for row in csv_rows[1:]])
    assert np.array_equal(data, simulate('ex4_step_steer_small').data)


def test_simulate_prints_a_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(['simulate', 'ex4_step_steer_small']) == 0
    out = capsys.readouterr().out
    assert out.startswith('ex4_step_steer_small: 10 s sim')


def test_bad_scenario_name_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(['simulate', 'ex4_no_such_scenario']) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith('error: ')
    assert 'ex4_no_such_scenario' in lines[0]


def test_bad_vehicle_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(['simulate', 'ex4_step_steer_small', '--vehicle', 'no_such_car']) == 2
    assert capsys.readouterr().err.startswith('error: ')


def test_result_columns() -> None:
    result = simulate('ex4_braking')
    assert result.data.shape == (10001, len(result.columns))
    assert np.array_equal(result.column('brake_torque'), result.columns['brake_torque'])
    assert result.scenario.name == 'ex4_braking'


# -- a diverging run, memory ---------------------------------------------------------------------

DIVERGE_STEP = 1034  # izz = 1e-6 kg m^2: the yaw equation explodes soon after the 1 s steer step


def diverging_scenario(folder: Path, duration: float = 2.0) -> Path:
    """ex4_step_steer_small with an absurdly small yaw inertia, which diverges at step 1034."""
    data = yaml.safe_load(resolve_scenario('ex4_step_steer_small').read_text())
    data.update(name='diverging', duration=duration, parameters={'chassis.izz': 1.0e-6})
    path = folder / 'diverging.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def test_diverging_run_stops_at_the_first_non_finite_row(tmp_path: Path) -> None:
    scenario = load_scenario(diverging_scenario(tmp_path))
    with pytest.raises(DivergedRun) as info:
        run(scenario)
    assert str(info.value).startswith(
        f'the simulation diverged at step {DIVERGE_STEP} (t = 1.034 s): ax = nan, the first '
        'non-finite quantity (also '
    )
    kept = info.value.result.data
    assert kept.shape == (DIVERGE_STEP, len(COLUMNS))
    assert np.isfinite(kept).all()
    # the same rows as the unchecked step function produces
    model = scenario.load_vehicle().build()
    state = initial_state(model, scenario.initial_u)
    dt, commands = scenario.dt, scenario.command_list()
    for k in range(DIVERGE_STEP + 1):
        state, out = step(model, state, commands[k], k * dt, dt)
        if k < DIVERGE_STEP:
            assert kept[k].tolist() == list(out)
    assert not all(math.isfinite(x) for x in out)


@pytest.fixture(scope='module')
def steer_small() -> np.ndarray:
    return simulate('ex4_step_steer_small').data


def edit_rows(monkeypatch: pytest.MonkeyPatch, edit: Callable[[Row], Row]) -> None:
    """Every row ``edit``-ed on both paths of the runner: the fused loop's and the reference
    step's (which steps a chunk again whose rows are not all finite)."""
    fused_chunk = fused.run_chunk

    def chunk(*args: Any) -> object:
        state = fused_chunk(*args)
        rows = args[-1]  # the rows the loop packed
        for i, row in enumerate(rows.tolist()):
            rows[i] = edit(tuple(row))
        return state

    def one(*args: Any) -> tuple[object, Row]:
        state, out = step(*args)
        return state, edit(out)

    monkeypatch.setattr(fused, 'run_chunk', chunk)
    monkeypatch.setattr(runner, 'step', one)


@pytest.mark.parametrize('bad_step', [0, 999, 1000, 10000])  # chunk edges, the last row
def test_a_nan_in_any_column_stops_the_run(
    bad_step: int, steer_small: np.ndarray, monkeypatch: pytest.MonkeyPatch
) -> None:
    edit_rows(
        monkeypatch, lambda out: (*out[:-1], math.nan) if out[0] == bad_step * 0.001 else out
    )
    with pytest.raises(DivergedRun, match=rf'at step {bad_step} .*: {COLUMNS[-1]} = nan,') as info:
        simulate('ex4_step_steer_small')
    assert np.array_equal(info.value.result.data, steer_small[:bad_step])


def test_a_sum_that_only_overflows_is_no_divergence(monkeypatch: pytest.MonkeyPatch) -> None:
    """Two finite rows' values summing past the largest float do not stop the run."""
    edit_rows(monkeypatch, lambda out: (out[0], 1e308, 1e308, *out[3:]))
    result = simulate('ex4_step_steer_small')
    assert result.data.shape == (10001, len(COLUMNS))
    assert (result.column('u') == 1e308).all()


@pytest.mark.slow
def test_run_keeps_bytes_per_step_only() -> None:
    """Peak allocation of a 30 s run stays near BYTES_PER_STEP (240 B) per step: the rows live
    in one preallocated float64 array, not as Python tuples (about 1 kB each)."""
    scenario = load_scenario('ex4_step_steer_small')
    scenario = dataclasses.replace(scenario, duration=30.0)
    vehicle = scenario.load_vehicle()
    tracemalloc.start()
    try:
        result = run(scenario, vehicle)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert result.data.dtype == np.float64 and result.data.shape == (30001, len(COLUMNS))
    assert runner.BYTES_PER_STEP == result.data.itemsize * len(COLUMNS) == 224
    # slack: one chunk of Python rows (CHUNK_ROWS of ~1 kB) and the command list
    assert peak < runner.BYTES_PER_STEP * 30001 + 2_000_000


def test_csv_writing_is_chunked(tmp_path: Path) -> None:
    """Writing the CSV never converts every row to Python floats at once."""
    data = np.random.default_rng(1).standard_normal((30001, len(COLUMNS)))
    tracemalloc.start()
    try:
        write_csv(tmp_path / 'big.csv', data)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 3_000_000  # all rows as lists of floats: about 30 MB
    back = np.loadtxt(tmp_path / 'big.csv', delimiter=',', skiprows=1)
    assert np.array_equal(back, data)


def test_a_constant_speed_spin_warns_once_at_the_recorded_beta_crossing(tmp_path: Path) -> None:
    from spinning import beta_crossing, warned, write_spin

    result = run(load_scenario(write_spin(tmp_path)))
    (text,) = result.warnings
    t_cross, beta = beta_crossing(result.column('t'), result.column('u'), result.column('v'))
    assert warned(text) == [(pytest.approx(t_cross, abs=5e-4), pytest.approx(beta, abs=0.05))]
    assert 0.5 < t_cross < 3.0  # after the steer step, within the run


@pytest.mark.parametrize(
    'name',
    [
        'handling_v1_step_u50',  # held u, |beta| <= 6.3 deg: inside the range
        'ex4_step_steer_large',  # spins (37 deg) but drives: u is not held
    ],
)
def test_runs_inside_the_range_or_driven_do_not_warn(name: str) -> None:
    result = simulate(name)
    beta = np.degrees(np.abs(np.arctan2(result.column('v'), result.column('u'))))
    assert bool(np.max(beta) < 10.0) is result.vehicle.chassis.holds_speed  # its case
    assert result.warnings == []
