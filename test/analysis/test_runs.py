"""Loading and analysing one run (vehicle_sim/analysis/runs.py)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from vehicle_sim import run_info
from vehicle_sim.analysis import bag_io, plots, runs
from vehicle_sim.analysis.reference import DEFAULT_WHEELBASE_M
from vehicle_sim.analysis.timeseries import TimeSeries, synthetic
from vehicle_sim.bag import metadata
from vehicle_sim.errors import AnalysisError, BagError, OutputError
from vehicle_sim.scenario import load_scenario


@pytest.fixture
def no_figures(monkeypatch: pytest.MonkeyPatch) -> None:
    """Skip drawing (the figures: test_plots.py)."""
    monkeypatch.setattr(plots, 'plot_all', lambda ts, out: [Path(out) / 'x.png'])


def test_is_csv_by_suffix() -> None:
    assert runs.is_csv(Path('a/run.CSV'))
    assert not runs.is_csv(Path('bags/run'))


def test_default_out_dir(tmp_path: Path) -> None:
    assert runs.default_out_dir(tmp_path, 'analysis') == tmp_path / 'analysis'
    assert runs.default_out_dir(tmp_path / 'r.csv', 'analysis') == tmp_path / 'r_analysis'


def test_load_run_hands_the_non_finite_note_to_warn(tmp_path: Path) -> None:
    clean = synthetic(duration=2.0)
    u = np.array(clean['u'])
    u[1000:] = np.nan
    path = TimeSeries({**clean, 'u': u}, 'x').to_csv(tmp_path / 'x.csv')
    notes: list[str] = []
    ts = runs.load_run(path, notes.append)
    assert ts.n_samples == 1000
    assert notes == [f'{path}: non-finite from t = 1 s on (u = nan); using t = 0 .. 0.999 s only']


def test_load_run_of_a_csv_with_missing_rows_keeps_its_longest_intact_piece(
    tmp_path: Path,
) -> None:
    """Rows 0.551 .. 1.103 s missing: the run is not interpolated across them."""
    clean = synthetic(duration=2.0)
    keep = (clean.t < 0.5505) | (clean.t > 1.1035)
    path = TimeSeries({n: v[keep] for n, v in clean.items()}, 'x').to_csv(tmp_path / 'x.csv')
    notes: list[str] = []
    ts = runs.load_run(path, notes.append)
    assert (ts.t[0], ts.t[-1], ts.n_samples) == (1.104, 2.0, 897)
    assert notes == [
        f'{path}: no samples between t = 0.55 .. 1.104 s (spacing 0.001 s); not interpolated '
        'across: using t = 1.104 .. 2 s only, the longest of 2 intact pieces'
    ]


def test_load_run_of_a_csv_missing_columns_is_a_bag_error(tmp_path: Path) -> None:
    path = tmp_path / 'short.csv'
    path.write_text('t,u\n0,20\n0.001,20\n')
    with pytest.raises(BagError, match='short.csv'):
        runs.load_run(path)


def test_analyse_a_csv_without_vehicle_takes_the_flags(no_figures: None, tmp_path: Path) -> None:
    csv = synthetic(duration=3.0).to_csv(tmp_path / 'run.csv')
    result = runs.analyse(csv, wheelbase=2.5, mu=0.9, csv=tmp_path / 'resampled.csv')
    assert result.reference == (2.5, 0.9, '')
    assert result.out == tmp_path / 'run_analysis'
    assert result.figures == [tmp_path / 'run_analysis' / 'x.png']
    assert TimeSeries.from_csv(tmp_path / 'resampled.csv').n_samples == 3001
    # synthetic: yaw rate settles at yaw_gain * steer = 5 * 0.02 = 0.1 rad/s
    assert result.metrics.yaw_rate_steady == pytest.approx(0.1, rel=1e-3)


def test_analyse_without_vehicle_or_flags_says_it_took_the_default(
    no_figures: None, tmp_path: Path
) -> None:
    csv = synthetic(duration=3.0).to_csv(tmp_path / 'run.csv')
    ref = runs.analyse(csv).reference
    assert ref.wheelbase == DEFAULT_WHEELBASE_M and ref.mu is None
    assert 'the run records no vehicle' in ref.note


def _never_read(*args: object, **kwargs: object) -> None:
    raise AssertionError('the run was read before the output directory was checked')


def test_an_out_that_is_a_file_fails_before_the_run_is_read(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A slow bag read printed its progress line before the error (test_main flaked on it under
    load): the output directory is checked first, and nothing is created."""
    taken = tmp_path / 'taken'
    taken.write_text('x', encoding='utf-8')
    monkeypatch.setattr(runs, 'load_run', _never_read)
    with pytest.raises(OutputError, match='cannot create output directory'):
        runs.analyse(tmp_path / 'bag', out=taken / 'figures')
    assert sorted(p.name for p in tmp_path.iterdir()) == ['taken']


def test_analyse_of_a_bag_parses_its_metadata_yaml_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The reader, its file list, the run record and the recorded holes each read it: parsed
    four times before (about 13 ms each for a graph bag's)."""
    scenario = load_scenario('ex4_braking')
    run = run_info.RunInfo.of(scenario, scenario.load_vehicle())
    bag_io.write_bag(synthetic(duration=1.0), tmp_path / 'bag', run)
    monkeypatch.setattr(metadata, '_LAST', {})  # no text read by an earlier test
    parsed: list[str] = []
    parse = metadata.parse
    monkeypatch.setattr(metadata, 'parse', lambda *a: parsed.append(a[1]) or parse(*a))
    result = runs.analyse(tmp_path / 'bag', plot=False)
    assert result.run == run
    assert parsed == [str(tmp_path / 'bag' / metadata.METADATA_FILE)]


def test_the_metrics_are_made_while_the_figures_are_drawn(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """draw hands the figures over; the metrics and the CSV come before the wait for them."""
    csv = synthetic(duration=3.0).to_csv(tmp_path / 'run.csv')
    order: list[str] = []
    compute = runs.metrics.compute
    monkeypatch.setattr(
        runs.metrics, 'compute', lambda *a, **k: order.append('metrics') or compute(*a, **k)
    )

    def draw(ts: TimeSeries, out: Path) -> Callable[[], list[Path]]:
        order.append('handed over')
        return lambda: order.append('waited') or [out / 'x.png']

    result = runs.analyse(csv, draw=draw, csv=tmp_path / 'out.csv')
    assert order == ['handed over', 'metrics', 'waited']
    assert result.figures == [result.out / 'x.png']
    assert (tmp_path / 'out.csv').is_file()


def test_a_figure_error_comes_before_a_metrics_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """As when the figures were drawn before the metrics: the figures' OutputError is raised."""
    csv = synthetic(duration=3.0).to_csv(tmp_path / 'run.csv')

    def broken(*args: object, **kwargs: object) -> None:
        raise AnalysisError('no finite sample')

    def failed() -> list[Path]:
        raise OutputError('x.png: cannot write figure')

    monkeypatch.setattr(runs.metrics, 'compute', broken)
    with pytest.raises(OutputError, match='x.png'):
        runs.analyse(csv, draw=lambda ts, out: failed)
    with pytest.raises(AnalysisError, match='no finite sample'):  # figures fine: the metrics'
        runs.analyse(csv, draw=lambda ts, out: lambda: [out / 'x.png'])
