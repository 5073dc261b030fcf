"""The data the figures draw: every line's x and y and label as handed to matplotlib."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vehicle_sim.analysis import plots
from vehicle_sim.analysis.timeseries import TimeSeries, synthetic
from vehicle_sim.errors import OutputError

from .test_render import assert_fits

Line = tuple[list[float], list[float], str]
Drawn = dict[str, list[list[Line]]]


@pytest.fixture
def drawn(monkeypatch: pytest.MonkeyPatch) -> Drawn:
    """Per saved figure (by file stem), per panel, its lines as (x, y, label)."""
    figures: dict[str, list[list[Line]]] = {}
    original = plots.save

    def record(fig: plots.Figure, path: Path) -> Path:
        figures[path.stem] = [
            [(np.asarray(line.get_xdata(), float).tolist(),
              np.asarray(line.get_ydata(), float).tolist(), line.get_label())
             for line in ax.get_lines()]
            for ax in fig.axes
        ]  # fmt: skip
        return original(fig, path)

    monkeypatch.setattr(plots, 'save', record)
    return figures


def test_yaw_rate_figure_draws_the_curves(drawn: Drawn, tmp_path: Path) -> None:
    curve = plots.YawCurve(
        '2', 'C1', 0.035, np.array([10.0, 20.0]), np.array([0.1, 0.2]), [15.0], [0.15], 44.9
    )
    plots.yaw_rate_figure([curve], tmp_path / 'y.png')
    assert drawn == {'y': [[
        ([10.0, 20.0], [0.1, 0.2], 'vehicle 2 analytic (delta = 0.035 rad)'),
        ([15.0], [0.15], 'vehicle 2 simulated'),
        ([44.9, 44.9], [0.0, 1.0], 'vehicle 2 u_char = 44.9 m/s'),
    ]]}  # fmt: skip


def test_overlay_figure_draws_each_run(drawn: Drawn, tmp_path: Path) -> None:
    t = np.array([0.0, 1.0, 2.0])
    runs = [(TimeSeries({'t': t, 'u': t, 'd': 3 * t}, 'a'), 'A'),
            (TimeSeries({'t': t, 'u': -t, 'd': t}, 'b'), 'B')]  # fmt: skip
    path = plots.overlay_figure(runs, [('u', 'u'), ('d', 'd')], 'title', tmp_path / 'o.png',
                                ylims={'d': (0.0, 9.0)})  # fmt: skip
    assert path.is_file()
    assert drawn == {
        'o': [
            [([0.0, 1.0, 2.0], [0.0, 1.0, 2.0], 'A'), ([0.0, 1.0, 2.0], [0.0, -1.0, -2.0], 'B')],
            [([0.0, 1.0, 2.0], [0.0, 3.0, 6.0], 'A'), ([0.0, 1.0, 2.0], [0.0, 1.0, 2.0], 'B')],
        ]
    }


def test_plot_all_draws_the_series(drawn: Drawn, tmp_path: Path) -> None:
    # Step steer 0.02 rad at 1 s, first-order yaw lag tau = 0.15 s to 5 * 0.02 = 0.1 rad/s;
    # 3001 samples, more than 4 per pixel column: decimated, every point drawn a sample.
    ts = synthetic(duration=3.0)
    paths = plots.plot_all(ts, tmp_path)
    assert {p.stem for p in paths} == set(drawn)
    ((x, y, _),) = drawn['yaw_rate'][0]
    t = np.arange(3001) * 0.001
    expected = np.where(t >= 1.0, 0.1 * (1.0 - np.exp(-(t - 1.0) / 0.15)), 0.0)
    assert 2 * plots.COLUMNS <= len(x) <= 4 * plots.COLUMNS < t.size
    index = np.searchsorted(t, np.asarray(x) - 1e-9)
    np.testing.assert_allclose(x, t[index], rtol=0, atol=1e-12)
    np.testing.assert_allclose(y, expected[index], rtol=0, atol=1e-12)
    assert (index[0], index[-1]) == (0, t.size - 1)
    (front, rear) = drawn['normal_load'][0]
    assert (front[2], rear[2]) == ('front', 'rear')


def test_unwritable_figure_is_an_output_error(tmp_path: Path) -> None:
    blocker = tmp_path / 'file'
    blocker.write_text('in the way')
    with pytest.raises(OutputError, match=r'file: cannot create output directory'):
        plots.plot_all(synthetic(duration=0.1), blocker)
    t = np.array([0.0, 1.0])
    with pytest.raises(OutputError, match=r'file/o.png: cannot write figure'):
        plots.overlay_figure([(TimeSeries({'t': t, 'u': t}), '')], [('u', 'u')], '',
                             blocker / 'o.png')  # fmt: skip


def test_bode_figure_draws_the_rows(drawn: Drawn, tmp_path: Path) -> None:
    f = np.array([0.1, 1.0])
    row = plots.BodeRow(
        'r/delta', '1/s', f, np.array([5.0, 4.0]), np.array([-1.0, -45.0]),
        np.array([1.0, 0.99]), np.array([0.1, 0.5, 1.0]), np.array([5.1, 4.5, 4.1]),
        np.array([0.0, -20.0, -44.0]),
    )  # fmt: skip
    plots.bode_figure([row], 'title', tmp_path / 'b.png', 'linear')
    assert drawn == {'b': [
        [([0.1, 1.0], [5.0, 4.0], 'simulated (H1)'), ([0.1, 0.5, 1.0], [5.1, 4.5, 4.1], 'linear')],
        [([0.1, 1.0], [-1.0, -45.0], 'simulated (H1)'),
         ([0.1, 0.5, 1.0], [0.0, -20.0, -44.0], 'linear')],
        [([0.1, 1.0], [1.0, 0.99], 'r/delta')],
    ]}  # fmt: skip


def test_steer_figure_draws_the_curve(drawn: Drawn, tmp_path: Path) -> None:
    curve = plots.SteerCurve(
        np.array([1.0, 2.0]), np.array([0.03, 0.035]), np.array([0.0, 3.0]),
        np.array([0.028, 0.04]), np.array([0.029, 0.041]), (1.0, 4.0), 2.5,
    )  # fmt: skip
    plots.steer_figure(curve, 'title', tmp_path / 's.png')
    assert drawn == {'s': [[
        ([1.0, 2.0], [0.03, 0.035], 'simulated'),
        ([0.0, 3.0], [0.028, 0.04], 'fit'),
        ([0.0, 3.0], [0.029, 0.041], 'linear model'),
        ([2.5, 2.5], [0.0, 1.0], 'limit'),
    ]]}  # fmt: skip


@pytest.fixture
def saved(monkeypatch: pytest.MonkeyPatch) -> dict[str, plots.Figure]:
    """Every figure :func:`plots.save` writes, by file stem, kept for a look after drawing."""
    kept: dict[str, plots.Figure] = {}
    original = plots.save

    def keep(fig: plots.Figure, path: Path) -> Path:
        kept[path.stem] = fig
        return original(fig, path)

    monkeypatch.setattr(plots, 'save', keep)
    return kept


def test_path_figure_has_equal_axis_scales(saved: dict[str, plots.Figure], tmp_path: Path) -> None:
    """A metre is as long along y as along x once drawn, for a path far longer than wide
    (3 s at 20 m/s: 60 m, and 3.4 m of lateral offset): unequal scales would stretch y."""
    ts = synthetic(duration=3.0)
    plots.plot_all(ts, tmp_path)
    fig = saved[plots.PATH_FIGURE]
    fig.canvas.draw()  # the aspect is applied at draw time
    (ax,) = fig.axes
    assert ax.get_aspect() == 1.0
    origin, along_x, along_y = ax.transData.transform([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)])
    px_per_m_x = along_x[0] - origin[0]
    px_per_m_y = along_y[1] - origin[1]
    assert px_per_m_x > 0
    assert px_per_m_y == pytest.approx(px_per_m_x, rel=1e-9)
    x_span, y_span = np.ptp(ts['x']), np.ptp(ts['y'])
    assert x_span > 10 * y_span  # the case unequal scales would hide
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    assert x0 <= ts['x'].min() and x1 >= ts['x'].max()  # the whole path is shown
    assert y0 <= ts['y'].min() and y1 >= ts['y'].max()


def test_every_figure_fits_its_page(saved: dict[str, plots.Figure], tmp_path: Path) -> None:
    """The fixed layout of each figure kind, as drawn: tick labels (a log axis' 10^k among
    them), labels, offset texts and titles inside the page, panels not overlapping."""
    ts = synthetic(duration=3.0)
    plots.plot_compare(ts, ts, ['A', 'B'], tmp_path)
    f = np.geomspace(0.1, 4.0, 30)
    plots.bode_figure(
        [plots.BodeRow('r/delta', '1/s', f, 5.0 / (1 + f), -40.0 * f, 0.99 + 0 * f, f,
                       5.0 / (1 + f), -40.0 * f)] * 2, 'Bode', tmp_path / 'bode.png', 'linear',
    )  # fmt: skip
    ay = np.linspace(0.0, 8.0, 5000)
    plots.steer_figure(plots.SteerCurve(ay, 1e-5 * ay + 0.03, ay[:2], ay[:2], None, (1.0, 4.0),
                                        7.5), 'Steer', tmp_path / 'steer.png')  # fmt: skip
    assert len(saved) == len(plots.FIGURES) + 4
    for name, fig in saved.items():
        assert fig.get_layout_engine() is None, name
        assert_fits(fig)


def test_a_page_built_before_its_data_draws_the_same_bytes(tmp_path: Path) -> None:
    """plots.build then draw(page=...) (the pool's first worker builds pages while the run is
    read) writes the bytes of a figure drawn at once, for every figure of a run."""
    ts = synthetic(duration=3.0)
    names = plots.names([ts])
    pages = {name: plots.build(name) for name in names}  # all first, as the worker does
    for folder in ('later', 'at_once'):
        (tmp_path / folder).mkdir()
    for name in names:
        later = plots.draw([(ts, '')], name, tmp_path / 'later', page=pages[name])
        at_once = plots.draw([(ts, '')], name, tmp_path / 'at_once')
        assert later.read_bytes() == at_once.read_bytes(), name
    assert len(names) == len(plots.FIGURES) + 2


def test_a_reused_page_draws_the_bytes_of_a_new_one(tmp_path: Path) -> None:
    """Every figure of run A drawn on this process' page of it (plots.reused_page) after two
    other runs were (ten times the ranges, twice the duration, a legend of runs) writes the
    bytes of A drawn on a new page: nothing of the runs before stays on it."""
    a = synthetic(duration=3.0)
    b = TimeSeries({c: 2.0 * a.t if c == 't' else -10.0 * a[c] + 1.0 for c in a}, 'b')
    names = plots.names([a])
    for folder in ('new', 'before', 'reused'):
        (tmp_path / folder).mkdir()
    for name in names:
        new = plots.draw([(a, '')], name, tmp_path / 'new', page=plots.build(name))
        plots.draw([(b, 'B'), (a, 'A')], name, tmp_path / 'before')
        page = plots.reused_page(name)
        reused = plots.draw([(a, '')], name, tmp_path / 'reused')
        assert plots.reused_page(name) is page  # the same Figure, drawn on again
        assert reused.read_bytes() == new.read_bytes(), name


def test_figures_of_one_layout_share_a_page_and_its_bytes_are_those_of_a_new_one(
    tmp_path: Path,
) -> None:
    """Every figure drawn on this process' page of its layout (plots.reused_page) right after
    each other figure of that layout was drawn on it, with another run (ten times the ranges,
    a legend of runs), writes the bytes of the figure on a new page: the texts are its own."""
    a = synthetic(duration=3.0)
    b = TimeSeries({c: 2.0 * a.t if c == 't' else -10.0 * a[c] + 1.0 for c in a}, 'b')
    names = plots.names([a])
    layouts = {plots.layout(name) for name in names}
    assert len(layouts) == 4  # one, two and three panels, and the path's equal axes
    for folder in ('new', 'before', 'reused'):
        (tmp_path / folder).mkdir()
    for name in names:
        new = plots.draw([(a, '')], name, tmp_path / 'new', page=plots.build(name))
        others = [o for o in names if o != name and plots.layout(o) == plots.layout(name)]
        for other in others:
            plots.draw([(b, 'B'), (a, 'A')], other, tmp_path / 'before')
        page = plots.reused_page(name)
        assert all(plots.reused_page(o) is page for o in others)  # one page for the layout
        reused = plots.draw([(a, '')], name, tmp_path / 'reused')
        assert reused.read_bytes() == new.read_bytes(), name
