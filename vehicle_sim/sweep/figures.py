"""The summary page's figures: one swept key's metrics as a PNG (matplotlib, imported by this
module only). A figure is a task: the embedded cluster's workers draw them, split over them
(:func:`vehicle_sim.sweep.page.figures`), their fork server having imported this module."""

from __future__ import annotations

import base64
import io
import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .engines import OK

COLUMNS_PER_ROW = 4
AXES_IN = (3.2, 2.4)  # one metric's axes [in]


@dataclass(frozen=True)
class FigureJob:
    """One figure: ``metrics`` of ``rows`` against the swept key ``x``, a line per value of
    ``group`` (None: one line), points only when ``x`` is sampled."""

    x: str
    metrics: tuple[str, ...]
    group: str | None
    sampled: bool
    rows: tuple[Mapping[str, Any], ...]


def lines(
    rows: Sequence[Mapping[str, Any]], x: str, metric: str, group: str | None
) -> dict[Any, tuple[list[float], list[float]]]:
    """The ok rows' ``metric`` against ``x``, one (xs, ys) per value of ``group`` (None: one
    line), ys the mean over the rows at one x (the other keys' values); NaN and null left out.

    Args:
        rows: The table's rows.
        x: The swept key on the x axis.
        metric: The metric.
        group: The swept key whose values get a line each (None: one line).

    Returns:
        Group value: (xs sorted, ys)."""
    sums: dict[Any, dict[float, list[float]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        y = r.get(metric)
        if r['status'] != OK or y is None or not math.isfinite(float(y)):
            continue
        sums[r[group] if group else None][float(r[x])].append(float(y))
    return {
        g: (sorted(points), [sum(points[k]) / len(points[k]) for k in sorted(points)])
        for g, points in sorted(sums.items(), key=lambda item: str(item[0]))
    }


def png(job: FigureJob) -> str:
    """The job's figure as a base64 PNG."""
    metrics, group = job.metrics, job.group
    ncols = min(COLUMNS_PER_ROW, len(metrics))
    nrows = math.ceil(len(metrics) / ncols)
    fig = Figure(figsize=(AXES_IN[0] * ncols, AXES_IN[1] * nrows), dpi=80)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, metric in zip(axes, metrics, strict=False):
        for g, (xs, ys) in lines(job.rows, job.x, metric, group).items():
            label = f'{group} = {g}' if group else None
            ax.plot(xs, ys, 'o' if job.sampled else 'o-', markersize=3, label=label)
        ax.set_title(metric, fontsize=9)
        ax.set_xlabel(job.x, fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes[len(metrics) :]:
        ax.set_visible(False)
    if group:
        axes[0].legend(fontsize=7)
    fig.subplots_adjust(hspace=0.6, wspace=0.35, left=0.06, right=0.98, top=0.95, bottom=0.08)
    buffer = io.BytesIO()
    fig.savefig(buffer, format='png')
    return base64.b64encode(buffer.getvalue()).decode('ascii')
