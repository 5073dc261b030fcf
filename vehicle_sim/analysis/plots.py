"""PNG figures of a run (matplotlib Agg, no pyplot state): the exercise's four groups plus the
signals that explain them. SI units on every axis, sim time [s] on the x axis.

Drawn the cheap way of :mod:`vehicle_sim.analysis.render`: no layout engine, and series longer
than four points per pixel column decimated for drawing only, keeping each column's first,
minimum, maximum and last sample, so the line looks as the whole series would.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from vehicle_sim.analysis import render
from vehicle_sim.analysis.figure_specs import FIGURES as FIGURES  # re-exported: plots.FIGURES
from vehicle_sim.analysis.figure_specs import (
    PATH_FIGURE,
    SIDE_SLIP_FIGURE,
    SPECS,
    FigureSpec,
    layout,
    make_out_dir,
    names,
    texts,
)
from vehicle_sim.analysis.figure_specs import Panel as Panel  # re-exported
from vehicle_sim.analysis.timeseries import TimeSeries

MAX_POINTS = 4000  # of a path (x, y) figure: every k-th sample beyond it
DPI = 100
SIZE_IN = (8.0, 4.5)
COLUMNS = int(SIZE_IN[0] * DPI * 0.8)  # pixel columns of a time axis' data span


def decimate(
    x: NDArray[np.float64], y: NDArray[np.float64], columns: int = COLUMNS
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(x, y) for drawing over ``columns`` pixel columns: each column's first, minimum, maximum
    and last sample (:func:`vehicle_sim.analysis.render.minmax_decimate`).

    Args:
        x: Abscissa, increasing.
        y: Ordinate.
        columns: Pixel columns the line spans.

    Returns:
        The decimated (x, y)."""
    return render.minmax_decimate(x, y, columns)


def _new_figure(rows: int, title: str) -> Figure:
    height = SIZE_IN[1] if rows == 1 else 2.4 * rows + 0.6
    return render.new_figure(SIZE_IN[0], height, DPI, title)


def save(fig: Figure, path: Path) -> Path:
    """Write ``fig`` as PNG to ``path`` (creating its directory; laid out by
    :func:`vehicle_sim.analysis.render.arrange` unless it has a layout engine); OutputError if
    it cannot."""
    return render.write_png(fig, path)


# Tick artists made with a page (in the pool's first worker while the run is read, see
# figure_pool): a 10 s axis draws 6 to 8; the draw makes more if it needs them.
PAGE_TICKS = 8


def _label(fig: Figure, name: str) -> Figure:
    """``fig``, a page of ``name``'s layout, with ``name``'s title and axis labels."""
    title, ylabels, xlabel = texts(name)
    fig.suptitle(title)
    for ax, ylabel in zip(fig.axes, ylabels, strict=True):
        ax.set_ylabel(ylabel)
    fig.axes[-1].set_xlabel(xlabel)
    return fig


def _empty_page(panels: int, *, equal: bool) -> Figure:
    """A page of ``panels`` axes (shared time axis) without texts or data: their grid, and
    :data:`PAGE_TICKS` tick artists per axis."""
    fig = _new_figure(panels, '')
    axes = fig.subplots(panels, 1, sharex=True, squeeze=False)[:, 0]
    for ax in axes:
        if equal:
            ax.set_aspect('equal', adjustable='datalim')
        ax.grid(visible=True, alpha=0.3)
        ax.xaxis.get_major_ticks(PAGE_TICKS)
        ax.yaxis.get_major_ticks(PAGE_TICKS)
    return fig


def build(name: str) -> Figure:
    """The page of figure ``name`` without its data: title, axes, their labels and grid, and
    :data:`PAGE_TICKS` tick artists per axis. :func:`draw` fills it.

    Args:
        name: The figure's file stem (:func:`vehicle_sim.analysis.figure_specs.names`).

    Returns:
        The figure."""
    panels, equal = layout(name)
    return _label(_empty_page(panels, equal=equal), name)


def _time_lines(fig: Figure, runs: Sequence[tuple[TimeSeries, str]], spec: FigureSpec) -> None:
    styles = ('-', '--', ':', '-.')
    for ax, panel in zip(fig.axes, spec.panels, strict=True):
        for k, (ts, run_label) in enumerate(runs):
            for j, (column, label) in enumerate(panel.lines):
                if column not in ts:
                    continue
                x, y = decimate(ts.t, ts[column])
                name = label if not run_label else f'{label} ({run_label})'
                ax.plot(x, y, styles[k % len(styles)], color=f'C{j}', lw=1.2, label=name)
        if len(panel.lines) > 1 or len(runs) > 1:
            ax.legend(loc='best', fontsize='small')


def _side_slip_lines(fig: Figure, runs: Sequence[tuple[TimeSeries, str]]) -> None:
    (ax,) = fig.axes
    for k, (ts, run_label) in enumerate(runs):
        x, y = decimate(ts.t, np.arctan2(ts['v'], ts['u']))
        ax.plot(x, y, ('-', '--')[k % 2], lw=1.2, label=run_label or 'beta')
    if len(runs) > 1:
        ax.legend(loc='best', fontsize='small')


def _path_lines(fig: Figure, runs: Sequence[tuple[TimeSeries, str]]) -> None:
    (ax,) = fig.axes
    for k, (ts, run_label) in enumerate(runs):
        step = max(1, ts.n_samples // MAX_POINTS)
        ax.plot(
            ts['x'][::step], ts['y'][::step], ('-', '--')[k % 2], lw=1.2, label=run_label or None
        )
        ax.plot(ts['x'][0], ts['y'][0], 'o', color=f'C{k}', ms=4)
    if len(runs) > 1:
        ax.legend(loc='best', fontsize='small')


_PAGES: dict[tuple[int, bool], Figure] = {}
"""This process' page of each :func:`layout`, drawn on again for the next figure of that
layout (cleared by :func:`vehicle_sim.analysis.render.clear`, then given the figure's texts):
a new Figure's axes and Tick artists cost about a third of a figure. One thread draws on them
(the report's Dask workers have one each)."""


def reused_page(name: str) -> Figure:
    """This process' page of figure ``name``'s layout (:func:`build`, on first use), without
    data, with ``name``'s texts."""
    fig = _PAGES.get(layout(name))
    if fig is None:
        fig = _PAGES[layout(name)] = build(name)
    else:
        render.clear(fig)
        _label(fig, name)
    return fig


def draw(
    runs: Sequence[tuple[TimeSeries, str]], name: str, out_dir: Path, *, page: Figure | None = None
) -> Path:
    """Write figure ``name`` (a stem of :func:`vehicle_sim.analysis.figure_specs.names`) of
    ``runs`` as ``<out_dir>/<name>.png``; returns its path.

    Args:
        runs: (series, legend label) of each run ('': one run, no legend of runs).
        name: The figure's file stem.
        out_dir: An existing directory.
        page: Its page from :func:`build`, not yet drawn on (None: this process' page of
            ``name``, :func:`reused_page`).

    Returns:
        The PNG's path."""
    fig = page if page is not None else reused_page(name)
    if name == SIDE_SLIP_FIGURE:
        _side_slip_lines(fig, runs)
    elif name == PATH_FIGURE:
        _path_lines(fig, runs)
    else:
        _time_lines(fig, runs, SPECS[name])
    return save(fig, out_dir / f'{name}.png')


def _plot_runs(runs: Sequence[tuple[TimeSeries, str]], out_dir: str | Path) -> list[Path]:
    out = make_out_dir(out_dir)
    return [draw(runs, name, out) for name in names([ts for ts, _ in runs])]


def plot_all(ts: TimeSeries, out_dir: str | Path) -> list[Path]:
    """Write every figure of one run as ``<out_dir>/<name>.png``; returns the paths."""
    return _plot_runs([(ts, '')], out_dir)


def plot_compare(
    ts_a: TimeSeries, ts_b: TimeSeries, labels: Sequence[str], out_dir: str | Path
) -> list[Path]:
    """Write every figure with both runs overlaid (A solid, B dashed); ``labels`` names them.

    Args:
        ts_a: Run A.
        ts_b: Run B, on A's time base.
        labels: The two runs' legend names.
        out_dir: Directory for the PNG files.

    Returns:
        The paths written.

    Raises:
        ValueError: Not two labels."""
    if len(labels) != 2:
        raise ValueError(f'labels must name the two runs, got {list(labels)!r}')
    return _plot_runs([(ts_a, labels[0]), (ts_b, labels[1])], out_dir)


def overlay_figure(
    runs: Sequence[tuple[TimeSeries, str]],
    columns: Sequence[tuple[str, str]],
    title: str,
    path: Path,
    *,
    x: str = 't',
    xlabel: str = 't [s]',
    ylims: dict[str, tuple[float, float]] | None = None,
) -> Path:
    """One panel per (column, ylabel), every run overlaid, against ``x``; ``ylims`` fixes the
    y range of the named columns.

    Args:
        runs: (series, legend label) of each run.
        columns: (column, y-axis label) of each panel.
        title: Figure title.
        path: PNG file to write.
        x: Column of the abscissa.
        xlabel: Abscissa label.
        ylims: Fixed (low, high) y range by column name.

    Returns:
        ``path``."""
    fig = _new_figure(len(columns), title)
    axes = fig.subplots(len(columns), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (column, ylabel) in zip(axes, columns, strict=True):
        for k, (ts, label) in enumerate(runs):
            xs, ys = decimate(ts[x] if x != 't' else ts.t, ts[column])
            ax.plot(xs, ys, ('-', '--', ':', '-.')[k % 4], color=f'C{k}', lw=1.2, label=label)
        ax.set_ylabel(ylabel)
        if ylims and column in ylims:
            ax.set_ylim(*ylims[column])
        ax.grid(visible=True, alpha=0.3)
        ax.legend(loc='best', fontsize='small')
    axes[-1].set_xlabel(xlabel)
    return save(fig, path)


class YawCurve(NamedTuple):
    """One vehicle of the yaw-rate figure: its label, steer angle [rad], the analytic steady yaw
    rate [rad/s] (NaN where undefined) at ``speeds`` [m/s], the simulated points and the
    characteristic speed [m/s] (None: not understeering); ``color`` a matplotlib colour."""

    label: str
    color: str
    steer: float
    speeds: NDArray[np.float64]
    analytic: NDArray[np.float64]
    sim_speeds: Sequence[float]
    sim_yaw_rates: Sequence[float]
    u_char: float | None


def yaw_rate_figure(curves: Sequence[YawCurve], path: Path) -> Path:
    """Steady yaw rate against speed: simulation (markers) and analytic curve (lines) per
    vehicle."""
    fig = _new_figure(1, 'Steady-state yaw rate against speed (step steer)')
    ax = fig.subplots()
    for c in curves:
        ax.plot(
            c.speeds,
            c.analytic,
            '-',
            color=c.color,
            lw=1.2,
            label=f'vehicle {c.label} analytic (delta = {c.steer:.3f} rad)',
        )
        ax.plot(
            c.sim_speeds, c.sim_yaw_rates, 'o', color=c.color, label=f'vehicle {c.label} simulated'
        )
        if c.u_char is not None:
            ax.axvline(
                c.u_char,
                color=c.color,
                ls=':',
                lw=1.0,
                label=f'vehicle {c.label} u_char = {c.u_char:.1f} m/s',
            )
    ax.set_xlabel('u [m/s]')
    ax.set_ylabel('steady yaw rate r [rad/s]')
    ax.grid(visible=True, alpha=0.3)
    ax.legend(loc='best', fontsize='small')
    return save(fig, path)


class BodeRow(NamedTuple):
    """One transfer function of a Bode figure: its label (e.g. 'r/delta') and gain unit, the
    estimate's f [Hz], gain, phase [deg] and coherence [-], and the reference (analytic) curve."""

    label: str
    unit: str
    f: NDArray[np.float64]
    gain: NDArray[np.float64]
    phase_deg: NDArray[np.float64]
    coherence: NDArray[np.float64]
    f_ref: NDArray[np.float64]
    gain_ref: NDArray[np.float64]
    phase_ref_deg: NDArray[np.float64]


def bode_figure(rows: Sequence[BodeRow], title: str, path: Path, ref_label: str) -> Path:
    """Gain and phase panels per row (estimate solid, reference dashed) and one coherence panel,
    against frequency on a log axis.

    Args:
        rows: The responses (frequency [Hz], gain, phase [deg], coherence and the reference).
        title: Figure title.
        path: PNG file to write.
        ref_label: Legend name of the reference.

    Returns:
        ``path``."""
    fig = _new_figure(2 * len(rows) + 1, title)
    axes = fig.subplots(2 * len(rows) + 1, 1, sharex=True, squeeze=False)[:, 0]
    for k, row in enumerate(rows):
        gain_ax, phase_ax = axes[2 * k], axes[2 * k + 1]
        gain_ax.plot(row.f, row.gain, '-', color='C0', lw=1.2, label='simulated (H1)')
        gain_ax.plot(row.f_ref, row.gain_ref, '--', color='C1', lw=1.2, label=ref_label)
        gain_ax.set_ylabel(f'|{row.label}| [{row.unit}]')
        phase_ax.plot(row.f, row.phase_deg, '-', color='C0', lw=1.2, label='simulated (H1)')
        phase_ax.plot(row.f_ref, row.phase_ref_deg, '--', color='C1', lw=1.2, label=ref_label)
        phase_ax.set_ylabel(f'phase {row.label} [deg]')
        gain_ax.legend(loc='best', fontsize='small')
    for k, row in enumerate(rows):
        axes[-1].plot(row.f, row.coherence, '-', color=f'C{k + 2}', lw=1.2, label=row.label)
    axes[-1].set_ylabel('coherence [-]')
    axes[-1].set_ylim(0.0, 1.05)
    axes[-1].legend(loc='best', fontsize='small')
    for ax in axes:
        ax.set_xscale('log')
        ax.grid(visible=True, which='both', alpha=0.3)
    axes[-1].set_xlabel('f [Hz]')
    return save(fig, path)


class SteerCurve(NamedTuple):
    """The data of a steer against lateral acceleration figure (ISO 4138): the measured steer
    [rad] at ``ay`` [m/s^2], the fitted and the analytic line (None: no model) at ``ay_line``
    [m/s^2], the fit range [m/s^2] and the limit lateral acceleration [m/s^2] (None: not
    reached in the run)."""

    ay: NDArray[np.float64]
    steer: NDArray[np.float64]
    ay_line: NDArray[np.float64]
    fit: NDArray[np.float64]
    analytic: NDArray[np.float64] | None
    fit_range: tuple[float, float]
    limit: float | None


def steer_figure(curve: SteerCurve, title: str, path: Path) -> Path:
    """Steer against lateral acceleration: the run (solid), its fit (dashed) and the linear
    model (dotted); the fit range shaded, the limit as a vertical line.

    Args:
        curve: Steer [rad] against ay [m/s^2]: the run, its fit, the model, range and limit.
        title: Figure title.
        path: PNG file to write.

    Returns:
        ``path``."""
    fig = _new_figure(1, title)
    ax = fig.subplots()
    x, y = decimate(curve.ay, curve.steer)
    ax.plot(x, y, '-', color='C0', lw=1.0, label='simulated')
    ax.plot(curve.ay_line, curve.fit, '--', color='C1', lw=1.2, label='fit')
    if curve.analytic is not None:
        ax.plot(curve.ay_line, curve.analytic, ':', color='C2', lw=1.5, label='linear model')
    ax.axvspan(*curve.fit_range, color='C1', alpha=0.12, label='fit range')
    if curve.limit is not None:
        ax.axvline(curve.limit, color='C3', ls='-.', lw=1.0, label='limit')
    ax.set_xlabel('ay [m/s^2]')
    ax.set_ylabel('steer at the nominal radius [rad]')
    ax.grid(visible=True, alpha=0.3)
    ax.legend(loc='best', fontsize='small')
    return save(fig, path)
