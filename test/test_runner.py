"""In-process runner and the ``vehicle-sim simulate`` CLI: CSV layout, exit codes."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from vehicle_sim.cli.main import main
from vehicle_sim.runner import simulate

REQUIRED = (
    't', 'u', 'v', 'r', 'ax', 'ay', 'x', 'y', 'yaw',
    'alpha_front', 'alpha_rear', 'kappa_front', 'kappa_rear', 'omega_front', 'omega_rear',
    'fx_front', 'fy_front', 'fz_front', 'mz_front', 'fx_rear', 'fy_rear', 'fz_rear', 'mz_rear',
    'steering_angle', 'drive_torque', 'brake_torque',
)  # fmt: skip


@pytest.fixture(scope='module')
def csv_rows(tmp_path_factory: pytest.TempPathFactory) -> list[list[str]]:
    out = tmp_path_factory.mktemp('sim') / 'sub' / 'steer.csv'
    assert main(['simulate', 'ex4_step_steer_small', '--csv', str(out)]) == 0
    with out.open(newline='') as fh:
        return list(csv.reader(fh))


def test_csv_header_has_the_required_columns_first(csv_rows: list[list[str]]) -> None:
    header = csv_rows[0]
    assert tuple(header[: len(REQUIRED)]) == REQUIRED
    assert len(set(header)) == len(header)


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


def test_bad_scenario_name_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(['simulate', 'ex4_no_such_scenario']) == 1
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith('error: ')
    assert 'ex4_no_such_scenario' in lines[0]


def test_bad_vehicle_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(['simulate', 'ex4_step_steer_small', '--vehicle', 'no_such_car']) == 1
    assert capsys.readouterr().err.startswith('error: ')


def test_result_columns() -> None:
    result = simulate('ex4_braking')
    assert result.data.shape == (10001, len(result.columns))
    assert np.array_equal(result.column('brake_torque'), result.columns['brake_torque'])
    assert result.scenario.name == 'ex4_braking'
