"""Run the course cases and write one HTML report with figures and a generated discussion.

Examples:
  vehicle-sim report                                    # every case through the node graph
  vehicle-sim report --engine inprocess --out /tmp/rep  # same numbers, no ROS, much faster
  vehicle-sim report --only exercise,drag
  vehicle-sim report --cases ex4_braking,ex4_rwd_3000 --engine inprocess

Each case is recorded to OUT/bags/<case> (graph engine), plotted to OUT/<case>/*.png and
discussed in OUT/report.html. Cases of the default lists that are not shipped are skipped with a
note; a case named with --cases must exist.
"""

from __future__ import annotations

import argparse
import datetime
import sys
import time
from pathlib import Path

from scenario_player.scenario import Scenario, load_scenario, scenario_names
from vehicle_sim import runner, studies
from vehicle_sim.analysis import plots, report
from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries
from vehicle_sim.bag import run_info
from vehicle_sim.cli.run import run_graph
from vehicle_sim.errors import BagError, ScenarioError
from vehicle_sim.params import AxleParams, VehicleParams

ENGINES = ('graph', 'inprocess')
DEFAULT_OUT = Path('out') / 'report'
CASES: dict[str, tuple[str, ...]] = {
    'exercise': (
        'ex4_step_steer_small', 'ex4_step_steer_large', 'ex4_braking',
        'ex4_rwd_1000', 'ex4_rwd_3000', 'ex4_fwd_1000', 'ex4_fwd_3000',
    ),
    'handling': (
        *(studies.step_scenario_name(v, u) for v in (1, 2) for u in studies.HANDLING_SPEEDS),
        *(f'handling_v{v}_chirp_u{u}{lt}' for v in (1, 2) for u in (20, 50) for lt in ('', '_lt')),
    ),
    'drag': tuple(
        studies.drag_scenario_name(d, s) for d in studies.DRIVES for s in studies.SURFACES
    ),
}  # fmt: skip


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the report options to ``parser``."""
    parser.add_argument('--out', type=Path, default=DEFAULT_OUT,
                        help=f'output directory (default: {DEFAULT_OUT})')  # fmt: skip
    parser.add_argument('--engine', choices=ENGINES, default='graph',
                        help='graph: each case through the ROS 2 node graph, recorded to a bag '
                        '(default); inprocess: the same step function without ROS')  # fmt: skip
    parser.add_argument('--only', metavar='GROUP,...',
                        help=f'comma-separated groups among {", ".join(report.GROUPS)} '
                        '(default: all)')  # fmt: skip
    parser.add_argument(
        '--cases',
        metavar='NAME,...',
        help='comma-separated scenario names instead of the default lists',
    )


def _split(text: str | None) -> list[str]:
    return [item.strip() for item in (text or '').split(',') if item.strip()]


def select_cases(only: str | None, cases: str | None) -> tuple[list[str], list[str]]:
    """(cases to run, default cases skipped because not shipped)."""
    groups = _split(only) or list(report.GROUPS)
    bad = [g for g in groups if g not in report.GROUPS]
    if bad:
        raise ScenarioError(
            f'--only {bad[0]!r}: unknown group; allowed: {", ".join(report.GROUPS)}'
        )
    named = _split(cases)
    if named:
        if only:
            named = [n for n in named if report.group_of(n) in groups]
        if not named:
            raise ScenarioError(f'--cases {cases!r}: no case in the groups {", ".join(groups)}')
        return named, []
    shipped = set(scenario_names())
    wanted = [name for group in groups for name in CASES[group]]
    return [n for n in wanted if n in shipped], [n for n in wanted if n not in shipped]


def _axle_radius(axle: AxleParams) -> float:
    block = {'brush': axle.brush, 'magic_formula': axle.magic_formula, 'linear': axle.linear}
    return float(block[axle.model].radius)


def case_info(scenario: Scenario, vehicle: VehicleParams | None = None) -> report.CaseInfo:
    """Wheelbase, friction and radii of ``vehicle`` (default: the scenario's own)."""
    if vehicle is None:
        vehicle = scenario.load_vehicle()
    return report.CaseInfo(
        name=scenario.name,
        description=scenario.description,
        wheelbase=run_info.wheelbase(vehicle),
        # One mu for the saturation test; with differing axles fall back to the force peak.
        mu=run_info.friction(vehicle),
        radius_front=_axle_radius(vehicle.front_tyre),
        radius_rear=_axle_radius(vehicle.rear_tyre),
    )


def run_case(name: str, engine: str, out: Path) -> tuple[Scenario, TimeSeries, VehicleParams]:
    """Run one case with ``engine``: its series on a uniform time base and its vehicle (for the
    graph: the one its bag recorded)."""
    scenario = load_scenario(name)
    if engine == 'inprocess':
        result = runner.run(scenario)
        ts = TimeSeries({c: result.column(c) for c in COLUMNS}, f'{scenario.name} (in-process)')
        vehicle = result.vehicle
    else:
        bag = out / 'bags' / scenario.name
        run_graph(name, bag=bag, overwrite=True, progress=False)
        ts = TimeSeries.from_bag(bag)
        stored = run_info.of_bag(bag)
        vehicle = stored.params() if stored is not None else None
        if vehicle is None:
            raise BagError(f'{bag}: the recording holds no vehicle')
    return scenario, ts.resample(), vehicle


def main(args: argparse.Namespace) -> int:
    """Run, analyse and plot every selected case, then write OUT/report.html."""
    names, skipped = select_cases(args.only, args.cases)
    out: Path = args.out
    if skipped:
        print(f'report: {len(skipped)} default cases not shipped, skipped: {", ".join(skipped)}',
              file=sys.stderr)  # fmt: skip
    if not names:
        raise ScenarioError('report: no case to run (none of the selected scenarios is shipped)')
    start = time.monotonic()
    results = []
    for index, name in enumerate(names, 1):
        t0 = time.monotonic()
        scenario, ts, vehicle = run_case(name, args.engine, out)
        figures = plots.plot_all(ts, out / scenario.name)
        results.append(report.analyse_case(case_info(scenario, vehicle), ts, figures))
        print(f'[{index}/{len(names)}] {scenario.name}: {time.monotonic() - t0:.1f} s wall '
              f'({args.engine})', file=sys.stderr, flush=True)  # fmt: skip
    stamp = datetime.datetime.now().isoformat(timespec='seconds')
    notes = f'Generated {stamp} with the {args.engine} engine, {len(results)} cases.'
    if skipped:
        notes += f' Not shipped, skipped: {", ".join(skipped)}.'
    path = report.write_report(results, out, notes=notes)
    print(f'report: {path} ({len(results)} cases, {time.monotonic() - start:.1f} s)')
    return 0
