"""The cheap way to a PNG: a matplotlib Figure on its own Agg canvas (no pyplot state), laid out
once from its texts' font metrics instead of by a layout engine, lines decimated to the
axes' pixel columns, and written with fast PNG compression.

A layout engine (``constrained``, ``tight_layout``, ``bbox_inches='tight'``) draws a figure
once more before the real draw, and ``constrained`` measures every text of it twice: most of
the cost of a figure. :func:`arrange` measures only the texts that set the margins (the
suptitle, the y axes' tick labels, labels and offset texts, the bottom axes' x tick labels and
label), as the locators and formatters will give them, and places the axes in one step. All
sizes in display pixels at the figure's dpi unless they say otherwise.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from matplotlib import rcParams
from matplotlib import text as text_module
from matplotlib.axes import Axes
from matplotlib.axis import Axis, XAxis
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.cbook import is_math_text
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties, fontManager, get_font
from matplotlib.text import Text
from numpy.typing import NDArray

from vehicle_sim.errors import OutputError

# matplotlib's cache of Text's metrics (private; None: measured without it, the same numbers)
_CACHED_METRICS = getattr(text_module, '_get_text_metrics_with_cache', None)
PAD_PX = 6.0  # space between a decoration and the figure's edge or the next axes
# zlib level of the PNG (Pillow's default 6 spends about twice the time for ~10 % smaller files).
PNG_COMPRESS_LEVEL = 1


# the vertical metrics of a font at a size, as Text._get_layout reads them from its sfnt tables
_HEIGHT_TABLES = (
    ('OS/2', 'sTypoLineGap', 'sTypoAscender', 'sTypoDescender'),
    ('hhea', 'lineGap', 'ascent', 'descent'),
)
Heights = tuple[float, float, float] | tuple[None, None, None]


class _Renderer(RendererAgg):
    """RendererAgg that reads a font's height metrics once per font, size and dpi.

    matplotlib's Text reads them from the font's OS/2 (or hhea) and head tables each time it
    lays a text out (a tick label or title: twice per text per draw, and again for its
    measure), unless the renderer gives them (``_get_font_height_metrics``, which matplotlib
    asks for first); here they are computed as Text computes them, from the same tables, once:
    the same numbers, so the same pixels. A twentieth of the drawing's CPU (measured)."""

    _heights: ClassVar[dict[tuple[object, ...], Heights]] = {}

    def _get_font_height_metrics(self, prop: FontProperties) -> Heights:
        """(min ascent, min descent, line gap) [px] of ``prop``'s font at this dpi, as
        Text._get_layout computes them; (None, None, None): the font has neither table."""
        key = (tuple(prop.get_family()), prop.get_slant(), prop.get_variant(),
               prop.get_weight(), prop.get_stretch(), prop.get_size(), prop.get_file(),
               prop.get_math_fontfamily(), self.dpi)  # fmt: skip
        heights = self._heights.get(key)
        if heights is None:
            heights = self._heights[key] = _font_heights(prop, self.dpi)
        return heights


def _font_heights(prop: FontProperties, dpi: float) -> Heights:
    font: Any = get_font(fontManager._find_fonts_by_props(prop))  # as Text finds it
    for table_name, linegap_key, ascent_key, descent_key in _HEIGHT_TABLES:
        table = font.get_sfnt_table(table_name)
        if table is None:
            continue
        fontsize = prop.get_size_in_points()
        units_per_em = font.get_sfnt_table('head')['unitsPerEm']
        scale = 1 / units_per_em * fontsize * dpi / 72  # Text's operations, in its order
        return table[ascent_key] * scale, -table[descent_key] * scale, table[linegap_key] * scale
    return None, None, None


class _SharedCanvas(FigureCanvasAgg):
    """An Agg canvas whose renderer (the pixel buffer, cleared before each draw, and the key
    of matplotlib's text-metrics cache) is shared by every figure of its pixel size and dpi in
    this process: the tick labels and titles of one figure are measured once for all, not
    again for each figure."""

    _shared: dict[tuple[int, int, float], RendererAgg] = {}

    def get_renderer(self) -> RendererAgg:
        """The renderer of this size and dpi, made on first use."""
        w, h = self.get_width_height(physical=True)
        key = (w, h, float(self.figure.dpi))
        renderer = self._shared.get(key)
        if renderer is None:
            renderer = _Renderer(w, h, self.figure.dpi)  # type: ignore[no-untyped-call]
            self._shared[key] = renderer
        self.renderer = renderer
        self._lastKey = key
        return renderer


def new_figure(width_in: float, height_in: float, dpi: float, title: str = '') -> Figure:
    """A Figure on an Agg canvas without a layout engine (:func:`arrange` places its axes).

    Args:
        width_in: Width [in].
        height_in: Height [in].
        dpi: Pixels per inch.
        title: Its suptitle ('': none).

    Returns:
        The figure."""
    fig = Figure(figsize=(width_in, height_in), dpi=dpi)
    _SharedCanvas(fig)
    if title:
        fig.suptitle(title)
    return fig


def clear(fig: Figure) -> None:
    """Take the data off ``fig`` for its next use, as it was made: every axes' lines,
    collections, patches, texts and legend removed, its colour cycle restarted, its data
    limits emptied and autoscaled again, and the subplot parameters back to rcParams' (which
    :func:`arrange` changed), so what is drawn next on it is drawn as on a new figure of the
    same axes (its title, labels, grid and Tick artists are kept: what reuse saves)."""
    for ax in fig.axes:
        for artist in (*ax.lines, *ax.collections, *ax.patches, *ax.texts):
            artist.remove()
        if ax.legend_ is not None:
            ax.legend_.remove()
        ax.set_prop_cycle(None)
        ax.relim()
        ax.set_autoscale_on(True)
    fig.subplots_adjust(
        left=rcParams['figure.subplot.left'], right=rcParams['figure.subplot.right'],
        bottom=rcParams['figure.subplot.bottom'], top=rcParams['figure.subplot.top'],
        wspace=rcParams['figure.subplot.wspace'], hspace=rcParams['figure.subplot.hspace'],
    )  # fmt: skip


def _grid_axes(fig: Figure) -> list[Axes]:
    """The figure's axes, top to bottom (one column, as ``fig.subplots(n, 1)`` makes them)."""
    return sorted(fig.axes, key=lambda ax: -ax.get_position().y1)


class _Metrics:
    """Text extents [px] on ``fig``'s renderer, as matplotlib's Text measures them (a line is
    at least as tall as 'lp' in its font)."""

    def __init__(self, fig: Figure) -> None:
        self.renderer: RendererAgg = fig.canvas.get_renderer()  # type: ignore[attr-defined]
        self.pt = fig.dpi / 72.0  # px per point

    def size(self, text: str, prop: FontProperties) -> tuple[float, float]:
        """(width, height) of one line of ``text`` in ``prop``."""
        math = 'TeX' if rcParams['text.usetex'] else is_math_text(text)
        width, height, _ = self._measure(text, prop, math=math)
        _, line, _ = self._measure('lp', prop, math=False)
        return float(width), float(max(height, line))

    def _measure(self, text: str, prop: FontProperties, *, math: bool | str) -> tuple[float, ...]:
        """(width, height, descent) as Text measures it: through matplotlib's cache of text
        metrics of this renderer, so the draw does not measure it again."""
        if _CACHED_METRICS is not None:
            return tuple(_CACHED_METRICS(self.renderer, text, prop, math, self.renderer.dpi))
        measure = self.renderer.get_text_width_height_descent
        return tuple(measure(text, prop, ismath=math))  # type: ignore[no-untyped-call]


def _tick_labels(axis: Axis) -> tuple[list[str], str]:
    """The labels ``axis`` will draw at its major ticks inside the view, and its offset text:
    the locator and formatter as the draw calls them, without making Tick artists."""
    locs = axis.get_majorticklocs()
    labels = axis.get_major_formatter().format_ticks(list(locs))
    low, high = sorted(axis.get_view_interval())
    span = 1e-10 * max(high - low, 1e-300)
    shown = [t for loc, t in zip(locs, labels, strict=True) if low - span <= loc <= high + span]
    return [t for t in shown if t], axis.get_major_formatter().get_offset()


def _tick_rc(axis: Axis) -> tuple[float, float, FontProperties]:
    """The tick length and pad [pt] and the tick labels' font of ``axis`` (rcParams)."""
    if isinstance(axis, XAxis):
        size, pad, font = (rcParams['xtick.major.size'], rcParams['xtick.major.pad'],
                           rcParams['xtick.labelsize'])  # fmt: skip
    else:
        size, pad, font = (rcParams['ytick.major.size'], rcParams['ytick.major.pad'],
                           rcParams['ytick.labelsize'])  # fmt: skip
    return float(size), float(pad), FontProperties(size=font)


def _label_prop(axis: Axis) -> FontProperties:
    return _tick_rc(axis)[2]


def _reach(axis: Axis, metrics: _Metrics, *, across: bool) -> float:
    """How far ``axis``' decoration reaches out of the axes [px]: tick, pad, the tick labels'
    widest (``across``: y, their width) or tallest (x, their height) one, label pad and label."""
    size, pad, font = _tick_rc(axis)
    labels, _ = _tick_labels(axis)
    sizes = [metrics.size(t, font) for t in labels]
    extent = max((w if across else h for w, h in sizes), default=0.0)
    reach = (size + pad) * metrics.pt + extent
    text = axis.label.get_text()
    if text and axis.label.get_visible():
        reach += (
            axis.labelpad * metrics.pt + metrics.size(text, axis.label.get_fontproperties())[1]
        )
    return reach


def _offset_reach(axis: Axis, metrics: _Metrics) -> float:
    """How far the y axis' offset text (e.g. '1e-5') reaches above the axes [px] (0: none)."""
    _, offset = _tick_labels(axis)
    if not offset:
        return 0.0
    return axis.OFFSETTEXTPAD * metrics.pt + metrics.size(offset, _label_prop(axis))[1]


def _right_reach(ax: Axes, metrics: _Metrics) -> float:
    """How far the last x tick label reaches right of the axes [px] (its half width beyond its
    tick)."""
    labels, _ = _tick_labels(ax.xaxis)
    if not labels:
        return 0.0
    low, high = ax.get_xlim()
    locs = [loc for loc in ax.xaxis.get_majorticklocs() if min(low, high) <= loc <= max(low, high)]
    if not locs or ax.get_xscale() != 'linear':
        return metrics.size(labels[-1], _label_prop(ax.xaxis))[0] / 2.0
    inside = (high - locs[-1]) / (high - low) * ax.bbox.width
    return max(0.0, metrics.size(labels[-1], _label_prop(ax.xaxis))[0] / 2.0 - inside)


def arrange(fig: Figure) -> None:
    """Place the axes of ``fig`` (one column of subplots; below the bottom one only, x tick
    labels) so that every tick label, axis label, offset text and the suptitle fit, from the
    texts' font metrics: no layout engine, no Tick artists made for it.

    The vertical margins are set first (they fix the axes' heights and so their y ticks), then
    the left margin from the widest y decoration and the right from the x tick labels'
    overhang."""
    axes = _grid_axes(fig)
    if not axes:
        return
    metrics = _Metrics(fig)
    width, height = fig.bbox.width, fig.bbox.height
    title: Text | None = getattr(fig, '_suptitle', None)  # its one handle to the suptitle
    title_px = 0.0
    if title is not None and title.get_text():
        title_px = (1.0 - title.get_position()[1]) * height
        title_px += metrics.size(title.get_text(), title.get_fontproperties())[1]
    bottom_px = _reach(axes[-1].xaxis, metrics, across=False) + PAD_PX
    over = [_offset_reach(ax.yaxis, metrics) for ax in axes]
    top_px = title_px + over[0] + PAD_PX
    gap_px = 2.0 * PAD_PX + max(over[1:], default=0.0)
    panel_px = (height - top_px - bottom_px - gap_px * (len(axes) - 1)) / len(axes)
    fig.subplots_adjust(
        top=1.0 - top_px / height, bottom=bottom_px / height, hspace=gap_px / max(panel_px, 1.0)
    )
    left_px = max(_reach(ax.yaxis, metrics, across=True) for ax in axes) + PAD_PX
    fig.subplots_adjust(left=left_px / width)
    right_px = max(_right_reach(ax, metrics) for ax in axes) + PAD_PX
    fig.subplots_adjust(right=1.0 - right_px / width)


def write_png(fig: Figure, path: Path) -> Path:
    """Write ``fig`` as PNG exactly at ``path`` (creating its directory), arranged by
    :func:`arrange` unless it has a layout engine; OutputError if it cannot be written."""
    if fig.get_layout_engine() is None:
        arrange(fig)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        # format: exactly at path (without it, 'x' became 'x.png')
        fig.savefig(path, format='png', pil_kwargs={'compress_level': PNG_COMPRESS_LEVEL})
    except OSError as err:
        raise OutputError(f'{path}: cannot write figure: {err}') from err
    return path


def minmax_decimate(
    x: NDArray[np.float64], y: NDArray[np.float64], columns: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(x, y) with, of each of ``columns`` equal runs of samples, only its first, its minimum,
    its maximum and its last sample (in their order): a line drawn through them covers every
    pixel column as the whole series does. Series of at most 4 ``columns`` are returned as
    they are; NaN samples are kept.

    Args:
        x: Abscissa (e.g. t [s], uniform), same length as ``y``.
        y: Ordinate.
        columns: Pixel columns the series spans (> 0).

    Returns:
        The kept samples' (x, y), a subsequence of the input.

    Raises:
        ValueError: ``x`` and ``y`` differ in length, or ``columns`` < 1."""
    n = y.size
    if x.size != n or columns < 1:
        raise ValueError(f'x ({x.size}) and y ({n}) must match and columns ({columns}) be >= 1')
    if n <= 4 * columns:
        return x, y
    edges = np.linspace(0, n, columns + 1).astype(np.int64)
    starts, stops = edges[:-1], edges[1:] - 1
    lows = np.fmin.reduceat(y, starts)  # fmin/fmax: NaN samples ignored
    highs = np.fmax.reduceat(y, starts)
    bucket = np.repeat(np.arange(columns), np.diff(edges))
    # the first index of each bucket at its minimum and at its maximum
    at_low = np.flatnonzero(y == lows[bucket])
    at_high = np.flatnonzero(y == highs[bucket])
    i_low = at_low[np.unique(bucket[at_low], return_index=True)[1]]
    i_high = at_high[np.unique(bucket[at_high], return_index=True)[1]]
    keep = np.unique(np.concatenate((starts, stops, i_low, i_high, np.flatnonzero(np.isnan(y)))))
    return x[keep], y[keep]
