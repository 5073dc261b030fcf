"""What every study of the report shares: the case model, its group, a report section and the
number formatting of the generated sentences."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from vehicle_sim.analysis.metrics import Metrics
from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.report.choices import DEFAULT_GROUPS as DEFAULT_GROUPS
from vehicle_sim.report.choices import GROUPS as GROUPS

GROUP_TITLES = {
    'exercise': 'Exercise 4: non-linear bicycle model (document 000)',
    'handling': 'Handling study: linear and non-linear bicycle, vehicles 1 and 2 (document 001)',
    'drag': 'Drag race: time to 100 m, FWD against RWD (document 002)',
    'iso4138': 'ISO 4138 steady-state circular driving: understeer gradient and limit',
    'other': 'Other cases',
}


def group_of(name: str) -> str:
    """Report group of a case name: exercise, handling, drag, iso4138 or other."""
    if name.startswith('ex4_'):
        return 'exercise'
    if name.startswith('handling_'):
        return 'handling'
    if name.startswith('drag_'):
        return 'drag'
    if name.startswith('iso4138_'):
        return 'iso4138'
    return 'other'


@dataclass(frozen=True)
class CaseInfo:
    """What the report needs besides the series.

    wheelbase L [m] (neutral-steer reference); mu [-] tyre friction (None: saturation from the
    force peak); radius_front, radius_rear [m] rolling radii (None: unknown, no T/r estimate);
    brake_bias_front [-] share of the brake torque on the front axle (None: unknown);
    families: the metric families of its manoeuvre (:mod:`vehicle_sim.manoeuvres.kinds`) the
    page's metrics table shows (None: every metric).
    """

    name: str
    description: str = ''
    wheelbase: float = 3.0
    mu: float | None = None
    radius_front: float | None = None
    radius_rear: float | None = None
    brake_bias_front: float | None = None
    families: tuple[str, ...] | None = None

    @property
    def group(self) -> str:
        return group_of(self.name)


class NamedCase:
    """What has a case's info: its name from it (the base of CaseEntry and CaseResult)."""

    info: CaseInfo

    @property
    def name(self) -> str:
        return self.info.name


@dataclass(frozen=True)
class CaseEntry(NamedCase):
    """What the page shows of one case: its info, metrics, discussion paragraphs and figure
    files (a :class:`CaseResult` without its series: what a worker sends back of a case)."""

    info: CaseInfo
    metrics: Metrics
    discussion: tuple[str, ...]
    figures: tuple[Path, ...] = ()


@dataclass(frozen=True)
class CaseResult(NamedCase):
    """One analysed case: its info, series, metrics, discussion paragraphs and figure files."""

    info: CaseInfo
    ts: TimeSeries
    metrics: Metrics
    discussion: tuple[str, ...]
    figures: tuple[Path, ...] = ()

    def entry(self) -> CaseEntry:
        """The case as the page shows it (no series)."""
        return CaseEntry(self.info, self.metrics, self.discussion, self.figures)


@dataclass
class Section:
    """One group of the report: summary paragraphs, tables, figures, its cases (what the
    summary reads: with their series) and their entries (what the page shows of them)."""

    group: str
    paragraphs: list[str] = field(default_factory=list)
    tables: list[tuple[str, list[str], list[list[str]]]] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    cases: list[CaseResult] = field(default_factory=list)
    entries: list[CaseEntry] = field(default_factory=list)


def pct(new: float, old: float) -> str:
    """The change from ``old`` to ``new`` in per cent, signed ('n/a' from zero)."""
    return f'{100.0 * (new - old) / abs(old):+.0f} %' if abs(old) > 1e-12 else 'n/a'


def opt(value: float | None, fmt: str = '.2f') -> str:
    """``value`` formatted, '-' for None."""
    return '-' if value is None else format(value, fmt)


def cap(text: str) -> str:
    """``text`` with its first letter upper case."""
    return text[:1].upper() + text[1:]
