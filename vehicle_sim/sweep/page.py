"""``summary.html``: one figure per swept key with every numeric metric against it (one line per
value of a second swept key, the mean over any others), the failed cases and the counts; the
PNGs are embedded, so the page is one file."""

from __future__ import annotations

import base64
import html
import io
import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..errors import OutputError
from .engines import OK
from .spec import SweepSpec
from .table import FIXED, STATUS

COLUMNS_PER_ROW = 4
MAX_GROUPS = 8  # a second key with more values than this draws no lines of its own
AXES_IN = (3.2, 2.4)  # one metric's axes [in]


def numeric(values: Sequence[Any]) -> bool:
    """Whether a column is plotted: numbers or true/false, at least one of them."""
    present = [v for v in values if v is not None]
    return bool(present) and all(isinstance(v, (int, float)) for v in present)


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


def _group_key(spec: SweepSpec, x: str) -> str | None:
    """The second key of ``x``'s figure: the first other grid key with few values."""
    for key, values in spec.grid:
        if key != x and len(set(values)) <= MAX_GROUPS:
            return key
    return None


def _figure(spec: SweepSpec, x: str, metrics: Sequence[str], rows: Sequence[Any]) -> str:
    """One key's figure as a base64 PNG."""
    group = _group_key(spec, x)
    sampled = x in {k for k, _ in spec.samples}
    ncols = min(COLUMNS_PER_ROW, len(metrics))
    nrows = math.ceil(len(metrics) / ncols)
    fig = Figure(figsize=(AXES_IN[0] * ncols, AXES_IN[1] * nrows), dpi=80)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, metric in zip(axes, metrics, strict=False):
        for g, (xs, ys) in lines(rows, x, metric, group).items():
            label = f'{group} = {g}' if group else None
            ax.plot(xs, ys, 'o' if sampled else 'o-', markersize=3, label=label)
        ax.set_title(metric, fontsize=9)
        ax.set_xlabel(x, fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes[len(metrics) :]:
        ax.set_visible(False)
    if group:
        axes[0].legend(fontsize=7)
    fig.subplots_adjust(hspace=0.6, wspace=0.35, left=0.06, right=0.98, top=0.95, bottom=0.08)
    buffer = io.BytesIO()
    fig.savefig(buffer, format='png')
    return base64.b64encode(buffer.getvalue()).decode('ascii')


def render(table: pa.Table, spec: SweepSpec) -> str:
    """The page's HTML for the results ``table`` of ``spec``."""
    rows = table.to_pylist()
    keys = spec.keys
    metrics = [
        name
        for name in table.column_names
        if name not in (*FIXED, *keys, *STATUS) and numeric(table.column(name).to_pylist())
    ]
    failed = [r for r in rows if r['status'] != OK]
    parts = [
        '<!DOCTYPE html><html><head><meta charset="utf-8">',
        f'<title>sweep {html.escape(Path(spec.source).name)}</title></head><body>',
        f'<h1>Sweep of {html.escape(spec.base.source)}</h1>',
        f'<p>{len(rows)} cases, {len(rows) - len(failed)} ok, {len(failed)} failed; swept: '
        f'{html.escape(", ".join(keys))} ({html.escape(spec.source)})</p>',
    ]
    if failed:
        parts.append(
            '<h2>Failed cases</h2><table><tr><th>case</th><th>status</th><th>error</th></tr>'
        )
        parts += [
            f'<tr><td>{r["case_id"]}</td><td>{r["status"]}</td><td>{html.escape(r["error"])}</td></tr>'
            for r in failed
        ]
        parts.append('</table>')
    plotted = [x for x in keys if metrics and numeric(table.column(x).to_pylist())]
    for x in plotted:
        parts.append(f'<h2>Against {html.escape(x)}</h2>')
        png = _figure(spec, x, metrics, rows)
        alt = f'metrics against {html.escape(x)}'
        parts.append(f'<img alt="{alt}" src="data:image/png;base64,{png}">')
    parts.append('</body></html>')
    return '\n'.join(parts)


def write(path: Path, table: pa.Table, spec: SweepSpec) -> Path:
    """Write the page to ``path``.

    Args:
        path: The page's file.
        table: The results.
        spec: The sweep.

    Returns:
        ``path``.

    Raises:
        OutputError: It cannot be written."""
    try:
        path.write_text(render(table, spec), encoding='utf-8')
    except OSError as err:
        raise OutputError(f'{path}: cannot write the summary page: {err}') from err
    return path
