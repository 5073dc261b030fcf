"""One recorded run analysed: loaded from a bag or a runner CSV, plotted, measured.

The library side of ``vehicle-sim analyse`` (and of ``compare``'s loading).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from vehicle_sim import run_info
from vehicle_sim.analysis import bag_io, metrics
from vehicle_sim.analysis.reference import Reference, reference
from vehicle_sim.analysis.timeseries import (
    COLUMNS,
    TimeSeries,
    longest_intact,
    until_non_finite,
)
from vehicle_sim.errors import OutputError
from vehicle_sim.physics import constant_speed


def warn_on_stderr(text: str) -> None:
    """Print ``text`` as a ``warning:`` line on stderr."""
    print(f'warning: {text}', file=sys.stderr)


Warn = Callable[[str], None]
# Starts drawing every figure of a run into a folder and returns what waits for them and returns
# their paths (FigurePool.start's signature): the metrics are computed while they are drawn.
Draw = Callable[[TimeSeries, Path], Callable[[], list[Path]]]


def draw_here(ts: TimeSeries, out_dir: Path) -> Callable[[], list[Path]]:
    """Every figure of ``ts`` drawn into ``out_dir`` now, in this process
    (:func:`vehicle_sim.analysis.plots.plot_all`): the :data:`Draw` that waits for nothing."""
    from vehicle_sim.analysis import plots  # here: matplotlib only for the figures

    paths = plots.plot_all(ts, out_dir)
    return lambda: paths


def _no_figures() -> list[Path]:
    return []


def is_csv(path: Path) -> bool:
    """Whether :func:`load_run` reads ``path`` as a runner CSV (else as a bag)."""
    return path.suffix.lower() == '.csv'


def load_run(path: Path, warn: Warn = warn_on_stderr) -> TimeSeries:
    """The run at ``path``: a runner CSV (``*.csv``) or a bag, with every analysis column, up
    to its first non-finite sample, and of a run with samples missing (lost in a recovery, a
    recorder gap) its longest intact piece: nothing is interpolated across a hole (``warn``
    gets the sentences naming them)."""
    if is_csv(path):
        ts = TimeSeries.from_csv(path)
        ts.require(COLUMNS)
    else:
        ts = bag_io.read_bag(path, progress=sys.stderr)
    ts, note = until_non_finite(ts)
    if note:
        warn(note)
    ts, note = longest_intact(ts)
    recorded = [] if is_csv(path) else bag_io.recorded_holes(path)
    if note:
        warn('; '.join([note, *(f'the bag records {text}' for text in recorded)]))
    elif recorded:  # no hole inside, yet data lost: a tail cut, a lost first or last chunk
        warn(
            '; '.join(f'{path}: the bag records {text}' for text in recorded)
            + f'; the run read is t = {ts.t[0]:.9g} .. {ts.t[-1]:.9g} s only'
        )
    return ts


def recorded_run(path: Path, warn: Warn = warn_on_stderr) -> run_info.RunInfo | None:
    """The run (scenario, vehicle) ``path`` records (:func:`vehicle_sim.run_info.of_run`);
    ``warn`` is told when a bag's (or a CSV sidecar's) copy has no digest, so it is used
    unchecked."""
    run = run_info.of_run(path)
    if run is not None and run.unchecked:
        key = run_info.SIDECAR_DIGEST if is_csv(path) else run_info.DIGEST_KEY
        warn(
            f'{path}: the recorded run has no {key} (recorded before run records were '
            'checksummed): its scenario and vehicle are used unchecked'
        )
    return run


def warn_constant_speed(
    path: Path, ts: TimeSeries, run: run_info.RunInfo | None, warn: Warn
) -> None:
    """Repeat the run's constant-speed warning (:mod:`vehicle_sim.physics.constant_speed`):
    the mode from the recorded vehicle (none recorded: no warning), beta from the recorded
    u, v [m/s]; ``warn`` gets it, once, naming ``path``.

    Args:
        path: The bag or CSV, named in the warning.
        ts: Its series (u, v, body frame).
        run: Its recorded run (None: the mode is not known).
        warn: Told the warning."""
    vehicle = run.params() if run is not None else None
    if vehicle is None or not vehicle.chassis.holds_speed:
        return
    u, v = ts['u'], ts['v']
    i = constant_speed.first_outside(u, v)
    if i is not None:
        warn(f'{path}: {constant_speed.warning(float(ts.t[i]), float(u[i]), float(v[i]))}')


def check_out_dir(out_dir: str | Path) -> None:
    """OutputError now if the figures' directory could not be made: checked before a bag is
    read, so a bad ``--out`` fails at once, and nothing is created yet."""
    out = Path(out_dir)
    there = next((p for p in (out, *out.parents) if p.exists()), Path('.'))
    if not there.is_dir() or not os.access(there, os.W_OK | os.X_OK):
        why = 'not a directory' if not there.is_dir() else 'not writable'
        raise OutputError(f'{out}: cannot create output directory: {there} is {why}')


def default_out_dir(path: Path, suffix: str) -> Path:
    """``path/<suffix>`` for a bag directory, ``<stem>_<suffix>`` next to a file."""
    return path / suffix if path.is_dir() else path.with_name(f'{path.stem}_{suffix}')


@dataclass(frozen=True)
class Analysis:
    """What :func:`analyse` made: the resampled series, its metrics, the wheelbase / mu used
    (and where they came from), the figures and their folder."""

    series: TimeSeries
    metrics: metrics.Metrics
    reference: Reference
    figures: list[Path]
    out: Path
    run: run_info.RunInfo | None  # the scenario and vehicle the run carries, if any


def analyse(
    path: Path,
    *,
    out: Path | None = None,
    csv: Path | None = None,
    wheelbase: float | None = None,
    mu: float | None = None,
    warn: Warn = warn_on_stderr,
    plot: bool = True,
    draw: Draw | None = None,
) -> Analysis:
    """Figures in ``out`` (default: :func:`default_out_dir`), metrics with the recorded
    vehicle's L and mu unless given, and the resampled series in ``csv`` (with the run's
    sidecar) if given.

    Args:
        path: Bag directory, ``.mcap`` file or runner CSV.
        out: Directory for the figures (None: :func:`default_out_dir`).
        csv: Write the resampled series here (None: do not).
        wheelbase: L [m] (None: the recorded vehicle's, else the default).
        mu: Friction coefficient [-] (None: the recorded vehicle's, else none).
        warn: Called with each warning while loading.
        plot: Draw the figures (False: the numbers only, no figure and no ``out``).
        draw: What starts drawing them and returns what waits for their paths (None:
            :func:`draw_here`, in this process, first; ``analyse`` passes
            :meth:`vehicle_sim.analysis.figure_pool.FigurePool.start`: the CSV and the
            metrics are made while the workers draw).

    Returns:
        The series, metrics, reference, figures and the run's recorded info."""
    out = out if out is not None else default_out_dir(path, 'analysis')
    if plot:
        check_out_dir(out)
    loaded = load_run(path, warn)
    run = recorded_run(path, warn)
    warn_constant_speed(path, loaded, run, warn)
    ts = loaded.resample()
    drawn = (draw or draw_here)(ts, out) if plot else _no_figures
    try:
        if csv is not None:
            ts.to_csv(csv)
            if run is not None:
                run.write_sidecar(csv)
        ref = reference(run, wheelbase, mu)
        result = metrics.compute(ts, wheelbase=ref.wheelbase, mu=ref.mu)
    except Exception:
        drawn()  # a figure's error first, as when the figures were drawn before
        raise
    figures = drawn()
    return Analysis(ts, result, ref, figures, out, run)
