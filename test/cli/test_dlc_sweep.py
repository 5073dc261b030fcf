"""``vehicle-sim dlc-sweep``: the table and CSV are the library's sweep; bad options exit 2."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

from vehicle_sim.cli.dlc_sweep import speeds
from vehicle_sim.cli.main import main
from vehicle_sim.params import VehicleParams, load_vehicle
from vehicle_sim.studies import dlc_summary, dlc_sweep
from vehicle_sim.studies.dlc_bound import dlc_bound


def test_the_table_and_csv_are_the_sweep_s(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out_csv = tmp_path / 'out' / 'dlc.csv'
    argv = ['dlc-sweep', '--vehicle', 'ex4_car', '--from', '60', '--to', '100', '--step', '40']
    options = ['--driver', 'pursuit', '--refine', '0', '--csv', str(out_csv), '--jobs', '1']
    assert main([*argv, *options]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == list(dlc_sweep.DLC_COLUMNS)
    assert out[1].split()[:6] == ['ex4_car', 'pursuit', '1.8', '60', 'pass', '-']
    assert out[2].split()[:6] == ['ex4_car', 'pursuit', '1.8', '100', 'FAIL', 'offset']
    assert out[4].split() == dlc_summary.summary_columns(['pursuit'])
    vehicle = load_vehicle('ex4_car', {'chassis.constant_speed': False})
    full = dlc_bound(vehicle, 1.8)
    bound, plain = full.speed_kmh, full.no_slip_kmh
    assert bound is not None and plain is not None
    assert out[5].split() == ['ex4_car', '1.200', f'{bound_kappa(vehicle):.3f}', f'{bound:.1f}',
                              f'{plain:.1f}', '60.0', f'{60.0 / bound:.3f}']  # fmt: skip
    with out_csv.open(newline='') as fh:
        rows = list(csv.reader(fh))
    points = dlc_sweep.dlc_sweep(['ex4_car'], [60.0, 100.0], drivers=['pursuit'])
    assert rows[0] == list(dlc_sweep.DLC_COLUMNS)
    assert rows[1:] == [[str(v) for v in dlc_sweep.dlc_row(p)] for p in points]


def bound_kappa(vehicle: VehicleParams) -> float:
    return dlc_bound(vehicle, 1.8).kappa_max


def test_the_summary_lists_both_drivers_beside_the_bound_and_their_ratios(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The default --driver both: per vehicle the bound, each driver's highest passing speed of
    the sweep (--refine 0) and its ratio to the bound; 'none' where a driver passed nothing."""
    argv = ['dlc-sweep', '--vehicle', 'handling_vehicle2', '--from', '60', '--to', '65']
    assert main([*argv, '--step', '5', '--refine', '0', '--jobs', '1']) == 0
    out = capsys.readouterr().out.splitlines()
    runs = [line.split()[:5] for line in out[1:5]]
    assert runs == [
        ['handling_vehicle2', driver, '2.2', kmh, result]
        for driver, results in (('pursuit', ('pass', 'FAIL')), ('preview', ('pass', 'pass')))
        for kmh, result in zip(('60', '65'), results, strict=True)
    ]
    header, row = out[6].split(), out[7].split()
    assert header == [
        'vehicle', 'mu', 'kappa_max_1pm', 'bound_kmh', 'no_slip_kmh',
        'pursuit_kmh', 'pursuit_ratio', 'preview_kmh', 'preview_ratio',
    ]  # fmt: skip
    vehicle = load_vehicle('handling_vehicle2', {'chassis.constant_speed': False})
    bound = dlc_bound(vehicle, 2.2).speed_kmh
    assert bound is not None
    assert row[3] == f'{bound:.1f}'
    assert row[5:] == ['60.0', f'{60.0 / bound:.3f}', '65.0', f'{65.0 / bound:.3f}']


@pytest.mark.slow
def test_two_workers_print_and_write_what_one_process_does(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The default --driver both and a refinement: the runs as tasks, the bisection one task."""
    argv = ['dlc-sweep', '--vehicle', 'handling_vehicle2', '--from', '60', '--to', '65']
    outputs = []
    for jobs in ('1', '2'):
        out_csv = tmp_path / f'{jobs}.csv'
        assert main([*argv, '--refine', '2.5', '--csv', str(out_csv), '--jobs', jobs]) == 0
        printed = capsys.readouterr().out.replace(str(out_csv), 'CSV')
        outputs.append((printed, out_csv.read_bytes()))
    assert outputs[0] == outputs[1]
    assert len(outputs[0][0].splitlines()) == 10  # 4 runs, the summary, the note, 'wrote'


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
        (['--refine', '-1'], r'error: --refine = -1: must be in \[0, 50\] km/h'),
        (['--refine', 'nan'], r'error: --refine = nan: must be in \[0, 50\] km/h'),
        (['--jobs', '-1'], r'error: --jobs -1: must be >= 0 \(0: one per CPU, 1: no cluster\)'),
        (['--scheduler', 'nope:'], r"error: --scheduler 'nope:': .*; give tcp://HOST:PORT"),
    ],
)
def test_bad_options_are_one_error_line_and_exit_2(
    options: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(['dlc-sweep', '--to', '60', *options]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1
    assert re.match(message, err), err
