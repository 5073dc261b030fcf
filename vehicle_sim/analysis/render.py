"""The cheap way to a PNG: a matplotlib Figure on its own Agg canvas (no pyplot state), laid out
once by measuring its axes' decorations instead of by a layout engine, lines decimated to the
axes' pixel columns, and written with fast PNG compression.

A layout engine (``constrained``, ``tight_layout``, ``bbox_inches='tight'``) draws a figure
once more before the real draw, and ``constrained`` measures every text of it twice: most of
the cost of a figure. :func:`arrange` measures only what sets the margins (the suptitle, the
y axes' tick labels, labels and offset texts, the bottom axes' x decoration) and places the
axes in one step. All sizes in display pixels at the figure's dpi unless they say otherwise.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.figure import Figure
from numpy.typing import NDArray

from vehicle_sim.errors import OutputError

PAD_PX = 6.0  # space between a decoration and the figure's edge or the next axes
# zlib level of the PNG (Pillow's default 6 spends about twice the time for ~10 % smaller files).
PNG_COMPRESS_LEVEL = 1


def new_figure(width_in: float, height_in: float, dpi: float, title: str = '') -> Figure:
    """A Figure of ``width_in`` x ``height_in`` [in] at ``dpi`` on an Agg canvas, without a
    layout engine (:func:`arrange` places its axes), with ``title`` as its suptitle if any."""
    fig = Figure(figsize=(width_in, height_in), dpi=dpi)
    FigureCanvasAgg(fig)
    if title:
        fig.suptitle(title)
    return fig


def _grid_axes(fig: Figure) -> list[Axes]:
    """The figure's axes, top to bottom (one column, as ``fig.subplots(n, 1)`` makes them)."""
    return sorted(fig.axes, key=lambda ax: -ax.get_position().y1)


def arrange(fig: Figure) -> None:
    """Place the axes of ``fig`` (one column of subplots) so that every tick label, axis
    label, offset text and the suptitle fit: one measurement of those texts, no layout engine.

    The vertical margins are set first (they fix the axes' heights and so their y ticks), then
    the left margin from the widest y decoration and the right from the x tick labels'
    overhang."""
    axes = _grid_axes(fig)
    if not axes:
        return
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    width, height = fig.bbox.width, fig.bbox.height
    title = fig._suptitle  # noqa: SLF001 (the one handle matplotlib gives to the suptitle)
    title_px = 0.0
    if title is not None and title.get_text():
        title_px = (1.0 - title.get_position()[1]) * height
        title_px += title.get_window_extent(renderer).height
    bottom_px = _below(axes[-1], renderer) + PAD_PX
    over = [_y_overhang(ax, renderer) for ax in axes]
    top_px = title_px + over[0] + PAD_PX
    gap_px = 2.0 * PAD_PX + max(over[1:], default=0.0)
    panel_px = (height - top_px - bottom_px - gap_px * (len(axes) - 1)) / len(axes)
    fig.subplots_adjust(
        top=1.0 - top_px / height, bottom=bottom_px / height, hspace=gap_px / max(panel_px, 1.0)
    )
    left_px = max(_left_of(ax, renderer) for ax in axes) + PAD_PX
    right_px = max(_right_overhang(ax, renderer) for ax in axes) + PAD_PX
    fig.subplots_adjust(left=left_px / width, right=1.0 - right_px / width)


def _left_of(ax: Axes, renderer: RendererAgg) -> float:
    """How far the y axis' decoration (tick labels, label) reaches left of the axes [px]."""
    box = ax.yaxis.get_tightbbox(renderer)
    return 0.0 if box is None else max(0.0, ax.bbox.x0 - box.x0)


def _y_overhang(ax: Axes, renderer: RendererAgg) -> float:
    """How far the y axis' decoration (its offset text, a top tick label) reaches above [px]."""
    box = ax.yaxis.get_tightbbox(renderer)
    return 0.0 if box is None else max(0.0, box.y1 - ax.bbox.y1)


def _below(ax: Axes, renderer: RendererAgg) -> float:
    """How far the x axis' decoration (tick labels, label) reaches below the axes [px]."""
    box = ax.xaxis.get_tightbbox(renderer)
    return 0.0 if box is None else max(0.0, ax.bbox.y0 - box.y0)


def _right_overhang(ax: Axes, renderer: RendererAgg) -> float:
    """How far the x tick labels reach right of the axes [px] (the last one's half width)."""
    box = ax.xaxis.get_tightbbox(renderer)
    return 0.0 if box is None else max(0.0, box.x1 - ax.bbox.x1)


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
