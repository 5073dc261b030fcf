"""TimeSeries: validation, CSV, resampling and rosbag2 MCAP reading (own and reference writer)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vehicle_sim.analysis import timeseries
from vehicle_sim.analysis.timeseries import TimeSeries, synthetic
from vehicle_sim.errors import AnalysisError, BagError


@pytest.fixture(scope='module')
def run() -> TimeSeries:
    return synthetic(duration=2.0, steer=0.1, t_step=0.5)


def assert_same(a: TimeSeries, b: TimeSeries, tol: float = 0.0) -> None:
    assert list(a) == list(b)
    for name in a:
        np.testing.assert_allclose(a[name], b[name], rtol=0.0, atol=tol, err_msg=name)


@pytest.mark.parametrize(
    ('columns', 'fragment'),
    [
        ({'x': [1.0, 2.0]}, 'no time column t'),
        ({'t': [0.0, 1.0], 'x': [1.0]}, 'differ in length'),
        ({'t': [0.0, 1.0, 1.0]}, 'strictly increasing'),
        ({'t': [0.0, 2.0, 1.0]}, 'strictly increasing'),
        ({'t': [[0.0, 1.0]]}, '1-D'),
        ({'t': []}, 'no samples'),
    ],
)
def test_invalid_series_raise(columns: dict, fragment: str) -> None:
    with pytest.raises(BagError, match=fragment):
        TimeSeries(columns, 'src')


def test_series_is_read_only(run: TimeSeries) -> None:
    with pytest.raises(ValueError):
        run['u'][0] = 1.0


def test_csv_round_trip_is_exact(run: TimeSeries, tmp_path: Path) -> None:
    back = TimeSeries.from_csv(run.to_csv(tmp_path / 'run.csv'))
    assert_same(run, back, tol=0.0)


@pytest.mark.parametrize('body', ['t,x\n0,1\n1,abc\n', 't,x\n0,1\n1\n', ''])
def test_bad_csv_raises(tmp_path: Path, body: str) -> None:
    path = tmp_path / 'bad.csv'
    path.write_text(body)
    with pytest.raises(BagError, match='bad.csv'):
        TimeSeries.from_csv(path)


def test_resample_linear_signal_is_exact() -> None:
    t = np.array([0.0, 0.3, 0.35, 1.0, 2.0])
    ts = TimeSeries({'t': t, 'y': 3.0 * t - 1.0})
    out = ts.resample(0.01)
    assert out.n_samples == 201
    assert out.t[-1] == pytest.approx(2.0)
    np.testing.assert_allclose(out['y'], 3.0 * out.t - 1.0, atol=1e-12)


def test_resample_1ms_base_hits_every_step() -> None:
    out = synthetic(duration=10.0).resample(0.001)
    assert out.n_samples == 10001
    np.testing.assert_allclose(np.diff(out.t), 0.001, atol=1e-12)


# -- non-finite samples (a diverged run) ---------------------------------------------------------


def with_bad(cells: dict[str, tuple[int, float]]) -> TimeSeries:
    """The 2 s synthetic run with ``column: (row, value)`` set from that row on."""
    data = {name: np.array(values) for name, values in synthetic(duration=2.0).items()}
    for name, (row, value) in cells.items():
        data[name][row:] = value
    return TimeSeries(data, 'bad')


@pytest.mark.parametrize(
    ('cells', 'expected'),
    [
        ({}, None),
        ({'mz_rear': (700, math.nan), 'u': (900, math.inf)}, (700, 'mz_rear')),
        ({'mz_rear': (700, math.nan), 'v': (700, -math.inf)}, (700, 'v')),  # column order
    ],
    ids=['finite', 'earliest-row', 'same-row-first-column'],
)
def test_first_non_finite(
    cells: dict[str, tuple[int, float]], expected: tuple[int, str] | None
) -> None:
    assert with_bad(cells).first_non_finite() == expected


def test_until_non_finite_cuts_before_the_first_bad_row() -> None:
    ts = with_bad({'ay': (700, math.nan), 'x': (701, math.inf)})
    head, note = timeseries.until_non_finite(ts)
    assert head.n_samples == 700 and head.first_non_finite() is None
    for name in ts:
        np.testing.assert_array_equal(head[name], ts[name][:700])
    assert note == 'bad: non-finite from t = 0.7 s on (ay = nan); using t = 0 .. 0.699 s only'


def test_until_non_finite_keeps_a_finite_series() -> None:
    ts = synthetic(duration=1.0)
    assert timeseries.until_non_finite(ts) == (ts, None)


def test_until_non_finite_refuses_a_bad_first_sample() -> None:
    with pytest.raises(
        AnalysisError, match=r'^bad: non-finite from t = 0 s on \(fy_front = inf\)'
    ):
        timeseries.until_non_finite(with_bad({'fy_front': (0, math.inf)}))


# -- holes (samples lost in a recovery, a recorder gap, CSV rows missing) -------------------------


def with_holes(*cut: range) -> TimeSeries:
    """The 2 s synthetic run (1 ms steps) without the rows of ``cut``."""
    ts = synthetic(duration=2.0)
    keep = np.ones(ts.n_samples, dtype=bool)
    for rows in cut:
        keep[rows.start : rows.stop] = False
    return TimeSeries({name: values[keep] for name, values in ts.items()}, 'holed')


def test_longest_intact_keeps_the_longest_piece_and_names_the_holes() -> None:
    ts = with_holes(range(551, 1104), range(1500, 1501))
    piece, note = timeseries.longest_intact(ts)
    # pieces: 0 .. 0.55 (551 rows), 1.104 .. 1.499 (396), 1.501 .. 2.0 (500)
    assert (piece.t[0], piece.t[-1], piece.n_samples) == (0.0, 0.55, 551)
    for name in ts:
        np.testing.assert_array_equal(piece[name], ts[name][:551])
    assert note == (
        'holed: no samples between t = 0.55 .. 1.104 s, 1.499 .. 1.501 s (spacing 0.001 s); '
        'not interpolated across: using t = 0 .. 0.55 s only, the longest of 3 intact pieces'
    )


def test_longest_intact_keeps_a_whole_series() -> None:
    ts = synthetic(duration=1.0)
    assert timeseries.longest_intact(ts) == (ts, None)
