"""``vehicle-sim compare``: overlaid figures and the max-difference table."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pytest

from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries, synthetic
from vehicle_sim.cli import compare


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    compare.add_arguments(parser)
    return parser.parse_args(list(argv))


@pytest.fixture(scope='module')
def bags(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp('bags')
    synthetic(duration=2.0, steer=0.02).to_bag(root / 'small')
    synthetic(duration=2.0, steer=0.1).to_bag(root / 'large')
    return root / 'small', root / 'large'


def table(text: str) -> dict[str, float]:
    rows = {}
    for line in text.splitlines():
        fields = line.split()
        if fields and fields[0] in COLUMNS:
            rows[fields[0]] = float(fields[1])
    return rows


def test_compare_with_itself_is_all_zero(
    bags: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    small, _ = bags
    assert compare.main(parse(str(small), str(small), '--out', str(tmp_path / 'c'))) == 0
    rows = table(capsys.readouterr().out)
    assert set(rows) == set(COLUMNS) - {'t'}
    assert all(value == 0.0 for value in rows.values())
    pngs = list((tmp_path / 'c').glob('*.png'))
    assert pngs
    assert all(p.stat().st_size > 1000 for p in pngs)


def test_compare_reports_the_steer_difference(
    bags: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    small, large = bags
    assert compare.main(parse(str(small), str(large), '--out', str(tmp_path / 'c'))) == 0
    rows = table(capsys.readouterr().out)
    assert rows['steering_angle'] == pytest.approx(0.08, rel=1e-5)
    assert rows['u'] == 0.0


def test_common_base_is_the_overlap_at_the_coarser_step() -> None:
    a = synthetic(duration=3.0, dt=0.001)
    t = np.round(np.arange(0.5, 4.0 + 1e-9, 0.01), 12)
    b = TimeSeries({n: np.interp(t, a.t, a[n]) for n in a} | {'t': t})
    ra, rb = compare.common_base(a, b)
    assert ra.t[0] == pytest.approx(0.5)
    assert ra.t[-1] == pytest.approx(3.0)
    assert ra.dt == pytest.approx(0.01)
    np.testing.assert_array_equal(ra.t, rb.t)


@pytest.mark.parametrize('broken', ['a', 'b'])
def test_corrupt_input_exits_1(
    bags: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str], broken: str
) -> None:
    junk = tmp_path / 'junk.mcap'
    junk.write_bytes(b'not an mcap')
    small, _ = bags
    argv = [str(junk), str(small)] if broken == 'a' else [str(small), str(junk)]
    assert compare.main(parse(*argv, '--out', str(tmp_path / 'c'))) == 1
    err = capsys.readouterr().err
    assert err.startswith('error: ')
    assert 'junk.mcap' in err


def test_disjoint_runs_exit_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = synthetic(duration=1.0)
    b = TimeSeries({**a, 't': a.t + 5.0})
    a.to_csv(tmp_path / 'a.csv')
    b.to_csv(tmp_path / 'b.csv')
    assert compare.main(parse(str(tmp_path / 'a.csv'), str(tmp_path / 'b.csv'))) == 1
    assert 'do not overlap' in capsys.readouterr().err
