"""The report page: one section per group (summary paragraphs, tables, figures, then its
cases), rendered as one HTML file with relative PNG links."""

from __future__ import annotations

import html
import os
from collections.abc import Callable, Collection, Sequence
from pathlib import Path

from vehicle_sim.analysis.metrics import format_value
from vehicle_sim.errors import OutputError
from vehicle_sim.report import constant_radius, drag, exercise, handling
from vehicle_sim.report.case import GROUP_TITLES, GROUPS, CaseEntry, CaseResult, Section

TITLE = 'vehicle_sim course report'
INLINE_FIGURES = {
    'exercise': (
        'slip_angle',
        'longitudinal_slip',
        'acceleration',
        'yaw_rate',
        'normal_load',
        'tyre_forces',
        'body_side_slip',
        'path',
    ),
    'handling': ('yaw_rate', 'acceleration', 'slip_angle', 'normal_load'),
    'drag': ('longitudinal_velocity', 'longitudinal_slip', 'normal_load', 'tyre_forces'),
    'iso4138': ('path', 'longitudinal_velocity', 'acceleration', 'commands'),
    'other': ('slip_angle', 'longitudinal_slip', 'acceleration', 'yaw_rate'),
}
# Each group's cross-case summary: tables, paragraphs and figures (under out_dir/summary).
SUMMARIES: dict[str, Callable[[Section, Path], None]] = {
    'exercise': exercise.summarise,
    'handling': handling.summarise,
    'drag': drag.summarise,
    'iso4138': constant_radius.summarise,
}


def _table(caption: str, header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    head = ''.join(f'<th>{html.escape(h)}</th>' for h in header)
    body = ''.join(
        '<tr>' + ''.join(f'<td>{html.escape(c)}</td>' for c in row) + '</tr>' for row in rows
    )
    return f'<table><caption>{html.escape(caption)}</caption><tr>{head}</tr>{body}</table>'


def _img(path: Path, out_dir: Path) -> str:
    src = Path(os.path.relpath(path, out_dir)).as_posix()
    alt = html.escape(path.stem.replace('_', ' '))
    return f'<figure><img src="{html.escape(src)}" alt="{alt}" loading="lazy"></figure>'


def _case_html(res: CaseEntry, out_dir: Path) -> str:
    inline = INLINE_FIGURES.get(res.info.group, INLINE_FIGURES['other'])
    shown = sorted(
        (p for p in res.figures if p.stem in inline), key=lambda p: inline.index(p.stem)
    )
    others = [p for p in res.figures if p.stem not in inline]
    parts = [
        f'<section class="case" id="{html.escape(res.name)}">',
        f'<h3>{html.escape(res.name)}</h3>',
    ]
    if res.info.description:
        parts.append(f'<p class="desc">{html.escape(res.info.description)}</p>')
    parts += [f'<p>{html.escape(p)}</p>' for p in res.discussion]
    rows = [[n, format_value(v), u] for n, v, u in res.metrics.table(res.info.families)]
    parts.append(
        '<details><summary>metrics</summary>'
        + _table('', ['metric', 'value', 'unit'], rows)
        + '</details>'
    )
    parts.append('<div class="figs">' + ''.join(_img(p, out_dir) for p in shown) + '</div>')
    if others:
        links = ', '.join(
            f'<a href="{html.escape(Path(os.path.relpath(p, out_dir)).as_posix())}">'
            f'{html.escape(p.stem)}</a>'
            for p in others
        )
        parts.append(f'<p class="more">More figures: {links}</p>')
    parts.append('</section>')
    return '\n'.join(parts)


CSS = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; line-height: 1.4; }
table { border-collapse: collapse; margin: 1em 0; }
td, th { border: 1px solid #bbb; padding: 2px 8px; text-align: right; }
th { background: #eee; }
caption { font-weight: bold; text-align: left; }
.figs { display: flex; flex-wrap: wrap; gap: 4px; }
figure { margin: 0; }
figure img { width: 540px; }
.case { border-top: 1px solid #ccc; margin-top: 1.5em; }
.desc { color: #555; font-style: italic; }
"""


def render_html(sections: Sequence[Section], out_dir: Path, title: str, notes: str = '') -> str:
    """The whole page; image paths relative to ``out_dir`` (where the HTML goes).

    Args:
        sections: The report's sections.
        out_dir: Where the HTML goes.
        title: Page title.
        notes: Text under the title.

    Returns:
        The HTML."""
    parts = [
        '<!DOCTYPE html>',
        '<html><head><meta charset="utf-8">',
        f'<title>{html.escape(title)}</title><style>{CSS}</style></head><body>',
        f'<h1>{html.escape(title)}</h1>',
    ]
    if notes:
        parts.append(f'<p>{html.escape(notes)}</p>')
    parts.append(
        '<ul>'
        + ''.join(
            f'<li><a href="#group-{s.group}">{html.escape(GROUP_TITLES[s.group])}</a> '
            f'({len(s.entries)} cases)</li>'
            for s in sections
        )
        + '</ul>'
    )
    for section in sections:
        parts.append(
            f'<h2 id="group-{section.group}">{html.escape(GROUP_TITLES[section.group])}</h2>'
        )
        parts += [f'<p>{html.escape(p)}</p>' for p in section.paragraphs]
        parts += [_table(*t) for t in section.tables]
        parts.append(
            '<div class="figs">' + ''.join(_img(p, out_dir) for p in section.figures) + '</div>'
        )
        parts += [_case_html(res, out_dir) for res in section.entries]
    parts.append('</body></html>')
    return '\n'.join(parts) + '\n'


def group_order(groups: Collection[str]) -> list[str]:
    """The page's order of the report groups among ``groups``: the study groups, then other."""
    return [group for group in (*GROUPS, 'other') if group in groups]


def summary_section(group: str, results: Sequence[CaseResult], out_dir: Path) -> Section:
    """The cross-case part of group ``group``'s section (its tables, paragraphs and figures,
    written under out_dir/summary) from its cases' results, without the cases: a Dask task of
    the report sends back this much (the page adds the entries).

    Args:
        group: The report group.
        results: Its cases' results, in the page's order.
        out_dir: The report's output directory.

    Returns:
        The section, its ``cases`` and ``entries`` empty."""
    section = Section(group, cases=list(results))
    if group in SUMMARIES:
        SUMMARIES[group](section, out_dir / 'summary')
    section.cases = []
    return section


def build_sections(results: Sequence[CaseResult], out_dir: Path) -> list[Section]:
    """Group the cases, add the cross-case tables and figures (written under out_dir/summary)."""
    sections = []
    for group in group_order({r.info.group for r in results}):
        cases = [r for r in results if r.info.group == group]
        section = summary_section(group, cases, out_dir)
        section.entries = [r.entry() for r in cases]
        sections.append(section)
    return sections


def write_report(
    results: Sequence[CaseResult],
    out_dir: str | Path,
    title: str = TITLE,
    notes: str = '',
) -> Path:
    """Write ``out_dir/report.html`` (and the summary figures); returns the HTML path.

    Args:
        results: Every case's result.
        out_dir: Output directory.
        title: Page title.
        notes: Text under the title.

    Returns:
        The HTML file.

    Raises:
        OutputError: A file cannot be written."""
    out = Path(out_dir)
    return write_sections(build_sections(results, out), out, title, notes)


def write_sections(
    sections: Sequence[Section], out_dir: Path, title: str = TITLE, notes: str = ''
) -> Path:
    """Write ``out_dir/report.html`` of ``sections`` (their summaries written already).

    Args:
        sections: The report's sections, with their entries.
        out_dir: Output directory.
        title: Page title.
        notes: Text under the title.

    Returns:
        The HTML file.

    Raises:
        OutputError: It cannot be written."""
    path = out_dir / 'report.html'
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        path.write_text(render_html(sections, out_dir, title, notes), encoding='utf-8')
    except OSError as err:
        raise OutputError(f'{path}: cannot write report: {err}') from err
    return path
