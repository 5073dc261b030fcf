"""The course's cases: which scenarios the report runs, what it needs of their vehicles, running
one with either engine, and its metrics and discussion (chosen by the case's group)."""

from __future__ import annotations

import datetime
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from vehicle_sim import run_info, runner
from vehicle_sim.analysis import bag_io, metrics, plots
from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries, describe_holes
from vehicle_sim.errors import BagError, BagWriteError, ParameterError, ScenarioError
from vehicle_sim.launcher.run import run_graph
from vehicle_sim.manoeuvres import kinds
from vehicle_sim.params import VehicleParams
from vehicle_sim.report import constant_radius, drag, exercise, handling, page
from vehicle_sim.report.case import (
    DEFAULT_GROUPS,
    GROUPS,
    CaseEntry,
    CaseInfo,
    CaseResult,
    Section,
    group_of,
)
from vehicle_sim.report.choices import ENGINES as ENGINES
from vehicle_sim.report.handling_cases import handling_key
from vehicle_sim.scenario import Scenario, load_scenario, scenario_names
from vehicle_sim.studies.drag import DRIVES, SURFACES, drag_scenario_name
from vehicle_sim.studies.handling import HANDLING_SPEEDS, step_scenario_name
from vehicle_sim.sweep import cluster
from vehicle_sim.vehicle import friction, wheelbase

CASES: dict[str, tuple[str, ...]] = {
    'exercise': (
        'ex4_step_steer_small', 'ex4_step_steer_large', 'ex4_braking',
        'ex4_rwd_1000', 'ex4_rwd_3000', 'ex4_fwd_1000', 'ex4_fwd_3000',
    ),
    'handling': (
        *(step_scenario_name(v, u) for v in (1, 2) for u in HANDLING_SPEEDS),
        *(f'handling_v{v}_chirp_u{u}{lt}' for v in (1, 2) for u in (20, 50) for lt in ('', '_lt')),
    ),
    'drag': tuple(
        drag_scenario_name(d, s) for d in DRIVES for s in SURFACES
    ),
    'iso4138': (
        'iso4138_constant_radius', 'iso4138_v1_lt', 'iso4138_v1_linear',
        'iso4138_v2', 'iso4138_v2_lt', 'iso4138_v2_linear',
    ),
}  # fmt: skip


def _split(text: str | None) -> list[str]:
    return [item.strip() for item in (text or '').split(',') if item.strip()]


def select_cases(only: str | None, cases: str | None) -> tuple[list[str], list[str]]:
    """(cases to run, default cases skipped because not shipped) for the comma-separated
    groups ``only`` and case names ``cases`` (None: the default groups and lists)."""
    for option, given in (('--only', only), ('--cases', cases)):
        if given is not None and not _split(given):  # ran the default report, all 41 cases
            raise ScenarioError(f'{option} {given!r}: names nothing; leave it out for the default')
    groups = _split(only) or list(DEFAULT_GROUPS)
    bad = [g for g in groups if g not in GROUPS]
    if bad:
        raise ScenarioError(f'--only {bad[0]!r}: unknown group; allowed: {", ".join(GROUPS)}')
    named = _split(cases)
    if named:
        if only:
            named = [n for n in named if group_of(n) in groups]
        if not named:
            raise ScenarioError(f'--cases {cases!r}: no case in the groups {", ".join(groups)}')
        return named, []
    shipped = set(scenario_names())
    wanted = [name for group in groups for name in CASES[group]]
    return [n for n in wanted if n in shipped], [n for n in wanted if n not in shipped]


def case_info(scenario: Scenario, vehicle: VehicleParams | None = None) -> CaseInfo:
    """Wheelbase, friction, radii and brake bias of ``vehicle`` (default: the scenario's own),
    and the metric families of the scenario's manoeuvre."""
    if vehicle is None:
        vehicle = scenario.load_vehicle()
    front, rear = vehicle.front_tyre, vehicle.rear_tyre
    return CaseInfo(
        name=scenario.name,
        description=scenario.description,
        wheelbase=wheelbase(vehicle),
        mu=friction(vehicle),
        radius_front=float(front.tyre_params.radius),
        radius_rear=float(rear.tyre_params.radius),
        brake_bias_front=vehicle.chassis.brake_bias_front,
        families=kinds.families_of(kinds.kinds_of(scenario)),
    )


def run_case(name: str, engine: str, out: Path) -> tuple[Scenario, TimeSeries, VehicleParams]:
    """Run one case with ``engine``: its series on a uniform time base and its vehicle (for the
    graph, which records into ``out/bags/<case>``: the one its bag recorded).

    Args:
        name: Shipped scenario name.
        engine: 'graph' or 'inprocess'.
        out: The report's output directory.

    Returns:
        The scenario, its series and vehicle.

    Raises:
        BagError: The recorded bag holds no vehicle or does not read."""
    scenario = load_scenario(name)
    if engine == 'inprocess':
        result = runner.run(scenario)
        ts = TimeSeries({c: result.column(c) for c in COLUMNS}, f'{scenario.name} (in-process)')
        vehicle = result.vehicle
    else:
        bag = out / 'bags' / scenario.name
        run_graph(name, bag=bag, overwrite=True, progress=False)
        ts = bag_io.read_bag(bag)
        stored = run_info.of_bag(bag)
        recorded = stored.params() if stored is not None else None
        if recorded is None:
            raise BagError(f'{bag}: the recording holds no vehicle')
        vehicle = recorded
    return scenario, intact(ts).resample(), vehicle


def intact(ts: TimeSeries) -> TimeSeries:
    """``ts`` if it has no hole; the report discusses whole runs and never interpolates across
    one (as ``analyse``, which would cut the run to a piece: the report refuses it instead).

    Raises:
        BagWriteError: Samples are missing (its recording lost them: the work failed)."""
    hole = describe_holes(ts)
    if hole is not None:
        raise BagWriteError(
            f'{hole}: the recording lost samples; the report never interpolates across a hole '
            '(run the case again)'
        )
    return ts


def discuss(ts: TimeSeries, m: metrics.Metrics, info: CaseInfo) -> list[str]:
    """Discussion paragraphs of one case, chosen by its group.

    Args:
        ts: The run.
        m: Its metrics.
        info: The case's vehicle facts.

    Returns:
        The paragraphs."""
    if info.group == 'drag':
        return drag.discuss(ts, m, info)
    if info.group == 'iso4138':
        return constant_radius.discuss(ts, m, info)
    if info.group == 'handling' and handling_key(info.name) is not None:
        return handling.discuss(ts, m, info)
    return exercise.discuss(ts, m, info)


def analyse_case(info: CaseInfo, ts: TimeSeries, figures: Sequence[Path] = ()) -> CaseResult:
    """Metrics (with the case's wheelbase and mu) and discussion of one run.

    Args:
        info: The case's vehicle facts.
        ts: The run.
        figures: Its figure files.

    Returns:
        The case's result."""
    m = metrics.compute(ts, wheelbase=info.wheelbase, mu=info.mu)
    return CaseResult(info, ts, m, tuple(discuss(ts, m, info)), tuple(figures))


def case_result(task: tuple[str, str, Path]) -> tuple[CaseResult, float]:
    """Run, plot (``out/<case>/*.png``) and analyse one case ``(name, engine, out)``; returns
    its result and the wall time it took [s]. A module-level function of picklable values: a
    Dask task of :func:`run_report` runs it."""
    name, engine, out = task
    t0 = time.monotonic()
    scenario, ts, vehicle = run_case(name, engine, out)
    figures = plots.plot_all(ts, out / scenario.name)
    return analyse_case(case_info(scenario, vehicle), ts, figures), time.monotonic() - t0


def case_entry(done: tuple[CaseResult, float]) -> tuple[CaseEntry, float]:
    """A case's entry on the page and its wall time [s] from :func:`case_result`'s: the task
    that sends a case back (its series stay on the worker, for the group's summary)."""
    result, wall_s = done
    return result.entry(), wall_s


def group_summary(group: str, done: Sequence[tuple[CaseResult, float]], out: Path) -> Section:
    """Group ``group``'s summary (:func:`vehicle_sim.report.page.summary_section`) from its
    cases' :func:`case_result`: a task as soon as they are done, beside the later cases.

    Args:
        group: The report group.
        done: Its cases' (result, wall time), in the page's order.
        out: The report's output directory.

    Returns:
        The section without its cases."""
    return page.summary_section(group, [result for result, _ in done], out)


def _submit(
    tasks: cluster.Tasks, names: Sequence[str], engine: str, out: Path
) -> tuple[list[Any], list[Any]]:
    """Every case's task, its entry's and each group's summary (in the page's order), the
    cases first in their order, a group's summary right after its last case."""
    groups = page.group_order({group_of(name) for name in names})
    members = {g: [i for i, name in enumerate(names) if group_of(name) == g] for g in groups}
    closes = {indexes[-1]: group for group, indexes in members.items()}
    done, entries, summaries = [], [], {}
    priority = 0  # among ready tasks, the earlier first; an entry as soon as it can
    for index, name in enumerate(names):
        done.append(tasks.submit(case_result, (name, engine, out), priority=priority))
        entries.append(tasks.submit(case_entry, done[-1], priority=1))
        priority -= 1
        group = closes.get(index)
        if group is not None:
            cases = [done[i] for i in members[group]]
            summaries[group] = tasks.submit(group_summary, group, cases, out, priority=priority)
            priority -= 1
    return entries, [summaries[group] for group in groups]


def run_report(
    names: Sequence[str],
    engine: str,
    out: Path,
    skipped: Sequence[str] = (),
    on_case: Callable[[int, str, float], None] | None = None,
    *,
    jobs: int | None = None,
    scheduler: str | None = None,
    stamp: str | None = None,
) -> Path:
    """Run, plot (``out/<case>/*.png``) and discuss every case of ``names``, summarise each
    group (``out/summary``), then write ``out/report.html``; ``on_case(index, name, wall
    seconds)`` after each case (from 1), ``skipped`` are named in the page's notes. On Dask
    each case and each group's summary is a task (a summary beside the later cases), and only
    what the page shows of a case comes back; the page and every figure are those of one
    process. Returns the HTML path.

    Args:
        names: Shipped scenario names.
        engine: 'graph' or 'inprocess'.
        out: Output directory.
        skipped: Cases left out, named in the notes.
        on_case: Called with (index, name, wall seconds) after each case, in the cases' order.
        jobs: Worker processes of the embedded Dask cluster (None or 0: one per core; 1: none,
            in this process); in-process engine only (the graph's default: 1), the same page
            and figures as one.
        scheduler: A running Dask scheduler's address to run the cases on instead.
        stamp: The page's "Generated" time (None: now, ISO 8601 to the second).

    Returns:
        The HTML file.

    Raises:
        ParameterError: ``jobs`` or ``scheduler`` asks for workers with the graph engine, or
            ``jobs`` is negative, or the address is none.
        ClusterError: The cluster cannot start or the scheduler cannot be reached."""
    workers = _workers(engine, jobs, scheduler, len(names))
    entries: list[CaseEntry] = []
    with cluster.task_graph(workers=workers, scheduler=scheduler, preload=[__name__]) as tasks:
        handles, summaries = _submit(tasks, names, engine, out)
        for index, handle in enumerate(handles, 1):
            entry, wall_s = tasks.result(handle)
            entries.append(entry)
            if on_case is not None:
                on_case(index, entry.name, wall_s)
        sections: list[Section] = [tasks.result(summary) for summary in summaries]
    for section in sections:
        section.entries = [
            entry for entry, name in zip(entries, names, strict=True)
            if group_of(name) == section.group
        ]  # fmt: skip
    if stamp is None:
        stamp = datetime.datetime.now().isoformat(timespec='seconds')
    notes = f'Generated {stamp} with the {engine} engine, {len(entries)} cases.'
    if skipped:
        notes += f' Not shipped, skipped: {", ".join(skipped)}.'
    return page.write_sections(sections, out, notes=notes)


def _workers(engine: str, jobs: int | None, scheduler: str | None, cases: int) -> int:
    """The workers of ``run_report`` (1: in this process); ParameterError as it says."""
    if engine != 'inprocess':
        if jobs not in (None, 1) or scheduler is not None:
            option = f'--jobs {jobs}' if scheduler is None else f'--scheduler {scheduler}'
            raise ParameterError(
                f'{option}: the graph engine runs one case at a time (one graph per ROS '
                'domain); allowed: --jobs 1, or --engine inprocess'
            )
        return 1
    workers = cluster.worker_count(jobs, cases)
    if scheduler is not None:
        cluster.check_address(scheduler)
    return workers
