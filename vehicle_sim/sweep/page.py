"""``summary.html``: one figure per swept key with every numeric metric against it (one line per
value of a second swept key, the mean over any others), the failed cases and the counts; the
PNGs are embedded, so the page is one file. The figures (:mod:`.figures`, matplotlib) are
drawn by the ``mapped`` function given (the embedded cluster's workers: :func:`figures`), or
here; this module does not import matplotlib.
"""

from __future__ import annotations

import html
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import OutputError
from .engines import OK
from .spec import SweepSpec
from .table import FIXED, STATUS

if TYPE_CHECKING:
    import pyarrow as pa

    from .figures import FigureJob

MAX_GROUPS = 8  # a second key with more values than this draws no lines of its own
Mapped = Callable[[Callable[[Any], str], Sequence[Any]], Iterable[str]]
"""``mapped(draw, jobs)``: ``draw(job)`` of every job, in the jobs' order (``map``: here)."""


def numeric(values: Sequence[Any]) -> bool:
    """Whether a column is plotted: numbers or true/false, at least one of them."""
    present = [v for v in values if v is not None]
    return bool(present) and all(isinstance(v, (int, float)) for v in present)


def _group_key(spec: SweepSpec, x: str) -> str | None:
    """The second key of ``x``'s figure: the first other grid key with few values."""
    for key, values in spec.grid:
        if key != x and len(set(values)) <= MAX_GROUPS:
            return key
    return None


def _metrics(table: pa.Table, spec: SweepSpec) -> list[str]:
    """The table's numeric metric columns, in its order."""
    return [
        name
        for name in table.column_names
        if name not in (*FIXED, *spec.keys, *STATUS) and numeric(table.column(name).to_pylist())
    ]


def jobs(table: pa.Table, spec: SweepSpec) -> list[FigureJob]:
    """The page's figures: one per numeric swept key, in the sweep file's order (none without
    a numeric metric)."""
    from .figures import FigureJob

    metrics = tuple(_metrics(table, spec))
    rows = tuple(table.to_pylist())
    sampled = {k for k, _ in spec.samples}
    return [
        FigureJob(x, metrics, _group_key(spec, x), x in sampled, rows)
        for x in spec.keys
        if metrics and numeric(table.column(x).to_pylist())
    ]


def draw(job: FigureJob) -> str:
    """The job's figure as a base64 PNG (:func:`.figures.png`; a task a worker runs)."""
    from .figures import png

    return png(job)


def figures(table: pa.Table, spec: SweepSpec, mapped: Mapped = map) -> list[tuple[str, str]]:
    """The page's figures as (swept key, base64 PNG), each drawn by ``mapped``.

    Args:
        table: The results.
        spec: The sweep.
        mapped: ``mapped(draw, jobs)``: each job's PNG, in order (``map``: here; the embedded
            cluster's :func:`.cluster.ordered_results`: on its workers).

    Returns:
        The figures in the page's order."""
    todo = jobs(table, spec)
    return list(zip([job.x for job in todo], mapped(draw, todo), strict=True))


def render(
    table: pa.Table, spec: SweepSpec, drawn: Sequence[tuple[str, str]] | None = None
) -> str:
    """The page's HTML.

    Args:
        table: The results.
        spec: The sweep.
        drawn: Its :func:`figures`, drawn already (None: drawn here).

    Returns:
        The page."""
    rows = table.to_pylist()
    keys = spec.keys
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
    for x, png in figures(table, spec) if drawn is None else drawn:
        parts.append(f'<h2>Against {html.escape(x)}</h2>')
        alt = f'metrics against {html.escape(x)}'
        parts.append(f'<img alt="{alt}" src="data:image/png;base64,{png}">')
    parts.append('</body></html>')
    return '\n'.join(parts)


def write(
    path: Path, table: pa.Table, spec: SweepSpec, drawn: Sequence[tuple[str, str]] | None = None
) -> Path:
    """Write the page to ``path``.

    Args:
        path: The page's file.
        table: The results.
        spec: The sweep.
        drawn: Its :func:`figures`, drawn already (None: drawn here).

    Returns:
        ``path``.

    Raises:
        OutputError: It cannot be written."""
    try:
        path.write_text(render(table, spec, drawn), encoding='utf-8')
    except OSError as err:
        raise OutputError(f'{path}: cannot write the summary page: {err}') from err
    return path
