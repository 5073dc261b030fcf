"""What ``vehicle-sim analyse`` prints of a run, as (name, value, unit) rows: the metrics of
the run's manoeuvre families and its manoeuvre rows
(:func:`vehicle_sim.manoeuvres.summary.printed`), from an in-process result (no bag written) or
from a recorded bag."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis import metrics, runs
from ..analysis.reference import reference
from ..analysis.timeseries import COLUMNS, TimeSeries
from ..manoeuvres import summary
from ..run_info import RunInfo
from ..runner import SimResult

MetricValue = float | str | bool | None
Row = tuple[str, MetricValue, str]


def printed_rows(ts: TimeSeries, run: RunInfo | None) -> list[Row]:
    """The rows ``analyse`` prints of the resampled series ``ts`` of ``run`` (its recorded
    scenario and vehicle), with the recorded vehicle's wheelbase and mu, as ``analyse``."""
    ref = reference(run, None, None)
    m = metrics.compute(ts, wheelbase=ref.wheelbase, mu=ref.mu)
    shown = summary.printed(ts, run, ref.wheelbase, m)
    return [(name, _plain(value), unit) for name, value, unit in shown.metrics + shown.manoeuvre]


def of_result(result: SimResult, run: RunInfo) -> list[Row]:
    """The rows of an in-process run (``run``: its record, as a bag of it would hold)."""
    ts = TimeSeries({c: result.column(c) for c in COLUMNS}, result.scenario.name)
    return printed_rows(ts.resample(), run)


def of_bag(bag: Path) -> list[Row]:
    """The rows of a recorded bag, read as ``analyse`` reads it (warnings dropped)."""
    analysis = runs.analyse(bag, plot=False, warn=lambda text: None)
    return printed_rows(analysis.series, analysis.run)


def _plain(value: object) -> MetricValue:
    """A metric as a plain Python value (numpy scalars converted; NaN stays a float)."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    return float(value)  # type: ignore[arg-type]
