"""The cheap PNG path (vehicle_sim/analysis/render.py): decimation to pixel columns against the
raw data, the fixed layout against the drawn texts, and the file written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.backends.backend_agg import RendererAgg
from matplotlib.figure import Figure
from matplotlib.image import imread

from vehicle_sim.analysis import plots, render
from vehicle_sim.analysis.timeseries import synthetic
from vehicle_sim.errors import OutputError


def _columns(n: int, columns: int) -> list[slice]:
    """The runs of samples minmax_decimate treats as one column each (its definition)."""
    edges = np.linspace(0, n, columns + 1).astype(int)
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True)]


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_every_column_keeps_its_extremes_and_ends(seed: int) -> None:
    """Noise with spikes, 10,001 samples over 640 columns: within each column the kept points'
    min, max, first and last are the raw column's; nothing but raw samples, in order."""
    rng = np.random.default_rng(seed)
    t = np.arange(10_001) * 1e-3
    y = np.cumsum(rng.normal(size=t.size))
    y[rng.integers(0, t.size, 20)] += rng.normal(scale=50.0, size=20)  # single-sample peaks
    xs, ys = render.minmax_decimate(t, y, 640)
    assert ys.size < y.size / 3
    index = np.searchsorted(t, xs)
    np.testing.assert_array_equal(t[index], xs)  # raw samples ...
    np.testing.assert_array_equal(y[index], ys)
    assert np.all(np.diff(index) > 0)  # ... in their order, each once
    for column in _columns(t.size, 640):
        kept = ys[(index >= column.start) & (index < column.stop)]
        raw = y[column]
        assert kept.min() == raw.min() and kept.max() == raw.max()
        assert kept[0] == raw[0] and kept[-1] == raw[-1]
    assert (xs[0], xs[-1]) == (t[0], t[-1])


def test_a_short_series_is_drawn_as_it_is() -> None:
    t = np.arange(2560.0)
    xs, ys = render.minmax_decimate(t, np.sin(t), 640)  # 4 points per column: nothing to gain
    assert xs is t and ys.size == t.size


def test_nan_samples_stay_and_do_not_hide_the_extremes() -> None:
    t = np.arange(1000.0)
    y = np.sin(t / 50.0)
    y[100:140] = np.nan  # a gap the line breaks at
    xs, ys = render.minmax_decimate(t, y, 10)
    assert np.isnan(ys).sum() == 40
    for column in _columns(t.size, 10):
        kept = ys[(xs >= column.start) & (xs < column.stop)]
        assert np.nanmax(kept) == np.nanmax(y[column])
        assert np.nanmin(kept) == np.nanmin(y[column])


def test_mismatched_input_is_refused() -> None:
    with pytest.raises(ValueError, match=r'x \(3\) and y \(2\) must match'):
        render.minmax_decimate(np.zeros(3), np.zeros(2), 1)
    with pytest.raises(ValueError, match=r'columns \(0\) be >= 1'):
        render.minmax_decimate(np.zeros(3), np.zeros(3), 0)


def _three_panels() -> Figure:
    """Three stacked panels with wide tick labels, an offset text and a legend."""
    fig = render.new_figure(8.0, 7.8, 100, 'A title')
    axes = fig.subplots(3, 1, sharex=True)
    t = np.linspace(0.0, 250.0, 50)
    for ax, y, label in zip(axes, (-12345.0 * t, 1e-6 * t + 1.0, np.sin(t)), 'abc', strict=True):
        ax.plot(t, y, label=label)
        ax.set_ylabel(f'{label} [unit]')
        ax.legend()
    axes[-1].set_xlabel('t [s]')
    return fig


def assert_fits(fig: Figure) -> None:
    """Every axes' decoration (tick labels, labels, offset text) and the suptitle, as drawn, lie
    inside the figure, top to bottom without overlapping, and the left margin wastes nothing."""
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    page = fig.bbox
    boxes = []
    for ax in sorted(fig.axes, key=lambda a: -a.get_position().y1):
        box = ax.get_tightbbox(renderer, bbox_extra_artists=[])
        assert box is not None
        inside = page.x0 <= box.x0 and box.x1 <= page.x1 + 1.0 and page.y0 <= box.y0
        assert inside, (ax.get_ylabel(), box, page)
        boxes.append(box)
    assert min(box.x0 for box in boxes) <= page.x0 + render.PAD_PX + 1.0
    title = fig._suptitle
    tops = [title.get_window_extent(renderer)] if title is not None else []
    assert all(t.y1 <= page.y1 for t in tops) and boxes[0].y1 <= page.y1
    stack = [*tops, *boxes]
    for upper, lower in zip(stack, stack[1:], strict=False):
        assert upper.y0 >= lower.y1, (upper, lower)


def test_arranged_decorations_fit_in_the_figure_without_overlapping(tmp_path: Path) -> None:
    fig = _three_panels()
    render.write_png(fig, tmp_path / 'f.png')
    assert_fits(fig)


def test_write_png_writes_the_figure_size(tmp_path: Path) -> None:
    fig = _three_panels()
    path = render.write_png(fig, tmp_path / 'sub' / 'no_suffix')
    assert path == tmp_path / 'sub' / 'no_suffix'
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert imread(path, format='png').shape[:2] == (780, 800)


def test_an_unwritable_path_is_an_output_error(tmp_path: Path) -> None:
    (tmp_path / 'file').write_text('')
    with pytest.raises(OutputError, match='file/f.png: cannot write figure'):
        render.write_png(_three_panels(), tmp_path / 'file' / 'f.png')


def test_the_shared_renderer_draws_as_matplotlibs_own(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every figure of a run drawn on render's renderer (a font's height metrics read once,
    then given to Text) is the bytes of the figure drawn on matplotlib's RendererAgg."""
    run = synthetic(duration=3.0, steer=0.02)
    render._Renderer._heights.clear()
    ours = plots.plot_all(run, tmp_path / 'ours')
    assert render._Renderer._heights  # Text asked it for them
    monkeypatch.setattr(render, '_Renderer', RendererAgg)
    monkeypatch.setattr(render._SharedCanvas, '_shared', {})  # new renderers of that class
    monkeypatch.setattr(plots, '_PAGES', {})
    stock = plots.plot_all(run, tmp_path / 'stock')
    assert len(ours) == len(plots.FIGURES) + 2
    assert [p.read_bytes() for p in ours] == [p.read_bytes() for p in stock]
