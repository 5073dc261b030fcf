"""``vehicle-sim compare``: overlaid figures and the max-difference table."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from vehicle_sim.analysis import bag_io, plots
from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries, synthetic
from vehicle_sim.bag.scan import MAGIC
from vehicle_sim.cli import compare
from vehicle_sim.cli.main import main
from vehicle_sim.runner import simulate, write_csv

from .conftest import RecordedRun, assert_drawn


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    compare.add_arguments(parser)
    return parser.parse_args(list(argv))


@pytest.fixture(scope='module')
def bags(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp('bags')
    bag_io.write_bag(synthetic(duration=2.0, steer=0.02), root / 'small')
    bag_io.write_bag(synthetic(duration=2.0, steer=0.1), root / 'large')
    return root / 'small', root / 'large'


def table(text: str) -> dict[str, float]:
    rows = {}
    for line in text.splitlines():
        fields = line.split()
        if fields and fields[0] in COLUMNS:
            rows[fields[0]] = float(fields[1])
    return rows


def test_compare_with_itself_is_all_zero(
    bags: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    saved_figures: dict[Path, Figure],
) -> None:
    small, _ = bags
    out = tmp_path / 'c'
    assert compare.main(parse(str(small), str(small), '--out', str(out))) == 0
    rows = table(capsys.readouterr().out)
    assert set(rows) == set(COLUMNS) - {'t'}
    assert all(value == 0.0 for value in rows.values())
    names = [spec.name for spec in plots.FIGURES] + [plots.SIDE_SLIP_FIGURE, plots.PATH_FIGURE]
    expected = sorted(out / f'{name}.png' for name in names)
    assert sorted(out.glob('*.png')) == sorted(saved_figures) == expected
    for path, fig in saved_figures.items():
        assert_drawn(path, fig)
    # The yaw rate as drawn, A solid and B dashed: synthetic()'s first-order lag to
    # yaw_gain * steer = 5 * 0.02 rad/s from t = 1 s (tau 0.15 s), as written to the bag.
    (ax,) = saved_figures[out / 'yaw_rate.png'].axes
    a, b = ax.get_lines()
    assert [(line.get_label(), line.get_linestyle()) for line in (a, b)] == [
        ('r (A)', '-'),
        ('r (B)', '--'),
    ]
    t = a.get_xdata()
    r = np.where(t >= 1.0, 0.1 * (1.0 - np.exp(-(t - 1.0) / 0.15)), 0.0)
    np.testing.assert_allclose(a.get_ydata(), r, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(b.get_ydata(), a.get_ydata())
    assert t[0] == 0.0 and t[-1] == 2.0


def test_compare_reports_the_steer_difference(
    bags: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    small, large = bags
    assert compare.main(parse(str(small), str(large), '--out', str(tmp_path / 'c'))) == 0
    rows = table(capsys.readouterr().out)
    assert rows['steering_angle'] == pytest.approx(0.08, rel=1e-5)
    assert rows['u'] == 0.0


@pytest.fixture(params=[False, True], ids=['quiet', 'progress'])
def progress(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> bool:
    """Whether reading a bag shows its progress line, as a slow read does after 2 s."""
    if request.param:
        monkeypatch.setattr(bag_io, '_PROGRESS_AFTER_S', -1.0)
    return bool(request.param)


@pytest.mark.parametrize('content', [b'not an mcap', MAGIC + b'\x01' + b'\xff' * 8 + b'x'])
@pytest.mark.parametrize('broken', ['a', 'b'])
def test_corrupt_input_exits_2(
    bags: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    broken: str,
    content: bytes,
    progress: bool,
) -> None:
    junk = tmp_path / 'junk.mcap'
    junk.write_bytes(content)
    small, _ = bags
    argv = [str(junk), str(small)] if broken == 'a' else [str(small), str(junk)]
    assert main(['compare', *argv, '--out', str(tmp_path / 'c')]) == 2
    err = capsys.readouterr().err
    lines = err.splitlines()  # also splits the progress line's \r redraws
    # Progress lines (reading the good bag first) may come before it; the error comes last.
    assert lines[-1].startswith('error: ') and 'junk.mcap' in lines[-1]
    assert err.count('error:') == 1
    others = [line for line in lines[:-1] if line]
    assert all(line.startswith('reading bag: ') for line in others)
    if progress and broken == 'b':
        assert others


def test_disjoint_runs_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = synthetic(duration=1.0)
    b = TimeSeries({**a, 't': a.t + 5.0})
    a.to_csv(tmp_path / 'a.csv')
    b.to_csv(tmp_path / 'b.csv')
    assert main(['compare', str(tmp_path / 'a.csv'), str(tmp_path / 'b.csv')]) == 2
    assert 'do not overlap' in capsys.readouterr().err


STEPS = 3000  # 3 s of the run, the steer step at 1 s included


@pytest.fixture(scope='module')
def same_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, TimeSeries]:
    """One in-process run twice: the runner's CSV and a bag of its numbers (BagWriter, the
    graph's topics and stamps: what a graph run records, see test/nodes/test_graph.py)."""
    root = tmp_path_factory.mktemp('same')
    result = simulate('ex4_step_steer_small')
    write_csv(root / 'run.csv', result.data[: STEPS + 1])
    run = TimeSeries({n: v[: STEPS + 1] for n, v in result.columns.items()}, 'run')
    bag_io.write_bag(run, root / 'run')
    return root / 'run.csv', root / 'run', run


@pytest.fixture
def no_figures(monkeypatch: pytest.MonkeyPatch) -> None:
    """Skip the figures (tested above; matplotlib takes most of a compare's time)."""
    monkeypatch.setattr(plots, 'plot_compare', lambda *args: [])


def notes(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.startswith('note: ')]


@pytest.mark.parametrize('csv_first', [True, False])
def test_a_runs_csv_and_its_bag_compare_to_exactly_zero(
    no_figures: None,
    same_run: tuple[Path, Path, TimeSeries],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    csv_first: bool,
) -> None:
    csv, bag, _ = same_run
    argv = [str(csv), str(bag)] if csv_first else [str(bag), str(csv)]
    assert compare.main(parse(*argv, '--out', str(tmp_path / 'c'))) == 0
    out = capsys.readouterr().out
    rows = table(out)
    assert set(rows) == set(COLUMNS) - {'t'}
    assert {name: value for name, value in rows.items() if value != 0.0} == {}
    assert f'{STEPS + 1} common samples' in out
    name = 'A' if csv_first else 'B'
    assert notes(out) == [
        f"note: {name}'s yaw (CSV) taken through the odometry quaternion, as the bag holds it"
    ]


def test_runs_of_different_length_are_named_above_the_table(
    no_figures: None,
    same_run: tuple[Path, Path, TimeSeries],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    _, _, run = same_run
    short = TimeSeries({n: v[:1001] for n, v in run.items()})
    run.to_csv(tmp_path / 'long.csv')
    short.to_csv(tmp_path / 'short.csv')
    argv = [str(tmp_path / 'long.csv'), str(tmp_path / 'short.csv'), '--out', str(tmp_path / 'c')]
    assert compare.main(parse(*argv)) == 0
    out = capsys.readouterr().out
    assert notes(out) == [
        f'note: the runs differ in time span: A 0 .. 3 s ({STEPS + 1} samples), '
        'B 0 .. 1 s (1001 samples); compared over 0 .. 1 s'
    ]
    assert all(value == 0.0 for value in table(out).values())


def test_runs_of_different_sample_spacing_compare_at_the_coarser_samples(
    no_figures: None,
    same_run: tuple[Path, Path, TimeSeries],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    _, _, run = same_run
    coarse = TimeSeries({n: v[::10] for n, v in run.items()})
    run.to_csv(tmp_path / 'fine.csv')
    coarse.to_csv(tmp_path / 'coarse.csv')
    argv = [str(tmp_path / 'coarse.csv'), str(tmp_path / 'fine.csv'), '--out', str(tmp_path / 'c')]
    assert compare.main(parse(*argv)) == 0
    out = capsys.readouterr().out
    assert notes(out) == [
        'note: the runs differ in sample spacing: A 10 ms, B 1 ms; compared at the samples of A'
    ]
    assert f'{STEPS // 10 + 1} common samples' in out
    assert all(value == 0.0 for value in table(out).values())


def test_runs_with_shifted_stamps_are_interpolated_and_say_so(
    no_figures: None,
    same_run: tuple[Path, Path, TimeSeries],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    _, _, run = same_run
    shifted = TimeSeries({**run, 't': run.t + 0.0005})
    run.to_csv(tmp_path / 'a.csv')
    shifted.to_csv(tmp_path / 'b.csv')
    argv = [str(tmp_path / 'a.csv'), str(tmp_path / 'b.csv'), '--out', str(tmp_path / 'c')]
    assert compare.main(parse(*argv)) == 0
    out = capsys.readouterr().out
    assert notes(out) == [
        'note: the runs differ in time span: A 0 .. 3 s (3001 samples), '
        'B 0.0005 .. 3.0005 s (3001 samples); compared over 0.0005 .. 2.9995 s',
        'note: the time stamps of A and B do not coincide: both interpolated at 1 ms '
        '(the differences include interpolation error)',
    ]


@pytest.mark.graph
def test_runs_of_other_vehicles_or_scenarios_are_named_above_the_table(
    no_figures: None,
    handling_v2_run: RecordedRun,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The recorded bag against simulate's CSVs (their sidecars): of the same run, of the same
    scenario with another vehicle, of another scenario."""
    assert handling_v2_run.code == 0, handling_v2_run.err
    scenario = str(handling_v2_run.scenario)
    csvs = {
        'same': ['simulate', scenario],
        'v1': ['simulate', scenario, '--vehicle', 'handling_vehicle1'],
        'braking': ['simulate', 'ex4_braking'],
    }
    for name, argv in csvs.items():
        assert main([*argv, '--csv', str(tmp_path / f'{name}.csv')]) == 0
    capsys.readouterr()

    def compared(name: str) -> list[str]:
        argv = [str(handling_v2_run.bag), str(tmp_path / f'{name}.csv')]
        assert compare.main(parse(*argv, '--out', str(tmp_path / 'c'))) == 0
        return notes(capsys.readouterr().out)

    same = compared('same')
    assert not [n for n in same if 'scenario' in n or 'vehicle' in n], same
    v1 = compared('v1')
    assert v1[0].startswith(
        'note: the runs differ in vehicle: chassis.mass (A 1150.0, B 2000.0), '
        'chassis.izz (A 1200.0, B 3650.0), chassis.a (A 1.05, B 1.35)'
    ), v1
    assert compared('braking')[:2] == [
        'note: the runs differ in scenario: A v2_step, B ex4_braking',
        'note: the runs differ in vehicle: chassis.mass (A 1150.0, B 1500.0), chassis.izz (A '
        '1200.0, B 2700.0), chassis.a (A 1.05, B 1.5), chassis.b (A 1.15, B 1.5), ... (16 '
        'parameters)',
    ]
