"""What the figures of a run are, without drawing them (no matplotlib, no numpy): the time
figures' panels and columns, the names of every figure :func:`names` gives a set of runs, and
how much drawing each one costs. :mod:`vehicle_sim.analysis.plots` draws them;
:mod:`vehicle_sim.analysis.figure_pool` hands them out to its workers by these names.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from pathlib import Path
from typing import NamedTuple

from vehicle_sim.errors import OutputError


class Panel(NamedTuple):
    """One axes of a figure: its y label and the columns it plots."""

    ylabel: str
    lines: tuple[tuple[str, str], ...]  # (column, legend label)


class FigureSpec(NamedTuple):
    """One figure of a run: file stem, title and panels (top to bottom, shared time axis)."""

    name: str  # file stem
    title: str
    panels: tuple[Panel, ...]


def _axles(quantity: str, ylabel: str) -> Panel:
    return Panel(ylabel, ((f'{quantity}_front', 'front'), (f'{quantity}_rear', 'rear')))


FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec('slip_angle', 'Side slip angle', (_axles('alpha', 'alpha [rad]'),)),
    FigureSpec('longitudinal_slip', 'Longitudinal slip', (_axles('kappa', 'kappa [-]'),)),
    FigureSpec(
        'acceleration',
        'Acceleration (base_link)',
        (Panel('ax [m/s^2]', (('ax', 'ax'),)), Panel('ay [m/s^2]', (('ay', 'ay'),))),
    ),
    FigureSpec('yaw_rate', 'Yaw rate', (Panel('r [rad/s]', (('r', 'r'),)),)),
    FigureSpec('lateral_velocity', 'Lateral velocity', (Panel('v [m/s]', (('v', 'v'),)),)),
    FigureSpec(
        'longitudinal_velocity', 'Longitudinal velocity', (Panel('u [m/s]', (('u', 'u'),)),)
    ),
    FigureSpec('wheel_speed', 'Wheel speed', (_axles('omega', 'omega [rad/s]'),)),
    FigureSpec('normal_load', 'Normal load', (_axles('fz', 'Fz [N]'),)),
    FigureSpec(
        'tyre_forces',
        'Tyre forces (wheel frame)',
        (_axles('fx', 'Fx [N]'), _axles('fy', 'Fy [N]'), _axles('mz', 'Mz [N m]')),
    ),
    FigureSpec(
        'commands',
        'Applied commands',
        (
            Panel('steering [rad]', (('steering_angle', 'steering angle'),)),
            Panel('torque [N m]', (('drive_torque', 'drive'), ('brake_torque', 'brake'))),
        ),
    ),
)
PATH_FIGURE = 'path'
SIDE_SLIP_FIGURE = 'body_side_slip'
SPECS = {spec.name: spec for spec in FIGURES}


TITLES = {
    SIDE_SLIP_FIGURE: 'Body side-slip angle beta = atan2(v, u)',
    PATH_FIGURE: 'Path (odom frame)',
}
AXIS_LABELS = {SIDE_SLIP_FIGURE: ('t [s]', 'beta [rad]'), PATH_FIGURE: ('x [m]', 'y [m]')}


def layout(name: str) -> tuple[int, bool]:
    """The page layout of figure ``name``: (panels, equal aspect). Figures of one layout differ
    only in their texts, so one page serves them all
    (:func:`vehicle_sim.analysis.plots.reused_page`)."""
    panels = len(SPECS[name].panels) if name in SPECS else 1
    return panels, name == PATH_FIGURE


def texts(name: str) -> tuple[str, tuple[str, ...], str]:
    """(title, y label of each panel, x label of the bottom panel) of figure ``name``."""
    if name in TITLES:
        xlabel, ylabel = AXIS_LABELS[name]
        return TITLES[name], (ylabel,), xlabel
    spec = SPECS[name]
    return spec.title, tuple(panel.ylabel for panel in spec.panels), 't [s]'


def names(runs_columns: Sequence[Collection[str]]) -> list[str]:
    """The file stems of the figures of runs with these columns, in the order they are drawn
    and returned: every time figure, then the body side slip (with u and v in every run) and
    the path (x and y in every run)."""
    out = [spec.name for spec in FIGURES]
    if all('u' in c and 'v' in c for c in runs_columns):
        out.append(SIDE_SLIP_FIGURE)
    if all('x' in c and 'y' in c for c in runs_columns):
        out.append(PATH_FIGURE)
    return out


def columns(name: str) -> tuple[str, ...]:
    """The series columns figure ``name`` draws (besides t)."""
    if name == SIDE_SLIP_FIGURE:
        return ('u', 'v')
    if name == PATH_FIGURE:
        return ('x', 'y')
    return tuple(column for panel in SPECS[name].panels for column, _ in panel.lines)


def cost(name: str) -> float:
    """The drawing time of figure ``name`` in units of a one-panel figure (measured: a panel
    and its texts cost about as much as the figure's own page and PNG)."""
    panels = len(SPECS[name].panels) if name in SPECS else 1
    return 1.0 + panels


def split(figures: Sequence[str], workers: int) -> list[list[str]]:
    """``figures`` over ``workers`` by :func:`cost`, the costliest first, each to the least
    loaded worker so far (ties: the lowest index): ``workers`` lists, each in drawing order."""
    loads = [0.0] * workers
    shares: list[list[str]] = [[] for _ in range(workers)]
    for name in sorted(figures, key=lambda n: -cost(n)):
        k = min(range(workers), key=lambda i: (loads[i], i))
        loads[k] += cost(name)
        shares[k].append(name)
    order = {name: i for i, name in enumerate(figures)}
    return [sorted(share, key=order.__getitem__) for share in shares]


def make_out_dir(out_dir: str | Path) -> Path:
    """``out_dir`` created (with its parents) as a Path; OutputError if it cannot be."""
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(f'{out}: cannot create output directory: {err}') from err
    return out
