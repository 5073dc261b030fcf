"""``vehicle-sim dlc-sweep``: the table and CSV are the library's sweep; bad options exit 2."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

from vehicle_sim.cli.dlc_sweep import speeds
from vehicle_sim.cli.main import main
from vehicle_sim.studies import dlc_sweep


def test_the_table_and_csv_are_the_sweep_s(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out_csv = tmp_path / 'out' / 'dlc.csv'
    argv = ['dlc-sweep', '--vehicle', 'ex4_car', '--from', '60', '--to', '100', '--step', '40']
    assert main([*argv, '--csv', str(out_csv)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == list(dlc_sweep.DLC_COLUMNS)
    assert out[1].split()[:5] == ['ex4_car', '1.8', '60', 'pass', '-']
    assert out[2].split()[:5] == ['ex4_car', '1.8', '100', 'FAIL', 'offset']
    assert out[3] == 'ex4_car: highest passing speed 60 km/h'
    with out_csv.open(newline='') as fh:
        rows = list(csv.reader(fh))
    points = dlc_sweep.dlc_sweep(['ex4_car'], [60.0, 100.0])
    assert rows[0] == list(dlc_sweep.DLC_COLUMNS)
    assert rows[1:] == [[str(v) for v in dlc_sweep.dlc_row(p)] for p in points]


def test_speeds_include_the_last_one_within_rounding() -> None:
    assert speeds(60.0, 100.0, 5.0) == list(dlc_sweep.DLC_SPEEDS_KMH)
    assert speeds(60.0, 60.3, 0.1) == [60.0, 60.1, 60.2, 60.3]
    assert speeds(70.0, 70.0, 5.0) == [70.0]


@pytest.mark.parametrize(
    ('options', 'message'),
    [
        (['--from', '0'], r'error: --from = 0: must be in \[5, 250\] km/h'),
        (['--to', 'nan'], r'error: --to = nan: must be in \[5, 250\] km/h'),
        (['--to', '300'], r'error: --to = 300: must be in \[5, 250\] km/h'),
        (['--from', '90', '--to', '80'], r'error: --from = 90 must not exceed --to = 80'),
        (['--step', '-5'], r'error: --step = -5: must be > 0 km/h and give at most 100 speeds'),
        (['--to', '100', '--step', '0.1'], r'error: --step = 0.1: must be > 0 km/h and give at'),
        (['--vehicle', 'nope'], r"error: vehicle preset 'nope' not found"),
        (['--scenario', 'ex4_braking'], r'error: .*ex4_braking.yaml: no path follower on an'),
    ],
)
def test_bad_options_are_one_error_line_and_exit_2(
    options: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(['dlc-sweep', '--to', '60', *options]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1
    assert re.match(message, err), err
