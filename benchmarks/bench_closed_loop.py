"""Closed-loop benchmark: what the shipped controllers as nodes cost the graph's real-time factor.

``./vsim python benchmarks/bench_closed_loop.py [--runs N] [--periods 10 1]`` runs the ISO 3888-2
double lane change (6.7 s at 1 ms, rate 0, no recorder) through the graph in these forms, each
go all of them, N gos:

- ``hosted, period P``: its two controllers (path_follower, speed_controller) as nodes hosted in
  the chassis process (``vehicle-sim run``'s default) at control period (and delay) P, for each
  P of ``--periods``;
- ``processes, period P``: the same controllers each in a process of its own
  (``--controller-processes``);
- ``replay``: the same graph without controllers, the scenario player playing the commands that
  the closed loop at the first period applies (its in-process run, which the graph reproduces
  exactly, as step events): the same manoeuvre, so the same physics per step;
- ``open loop``: the scenario without ``controllers:`` (the car coasts straight on).

It prints the real-time factor of the stepping loop (the chassis' own clock, start-up excluded)
of every run and, per form, the median and the ratios of each go: controllers over the replay
of the same go (the controllers' cost alone; the issue's target: at most 10 % at period 10,
100 Hz) and over the open loop (the lane change's physics included). Paired ratios, because
the machine's speed drifts by +-20 % between gos here; the replay and the first period's two
closed loops rotate places every go, so that a drift favours none. Discovery stays on loopback.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from bench_common import private_loopback

from vehicle_sim.launcher.run import run_graph
from vehicle_sim.runner import COLUMNS, run
from vehicle_sim.scenario import CHANNELS, load_scenario, resolve_scenario

SCENARIO = 'iso3888_double_lane_change'
OPEN = 'open loop'


REPLAY = 'replay'


@dataclass(frozen=True)
class Form:
    """One kind of run: its label, its scenario file's key in :func:`variants`, and whether
    the controllers run as processes."""

    label: str
    scenario: str
    processes: bool = False


def closed(period: int) -> str:
    """The key of the closed-loop scenario at ``period``."""
    return f'period {period}'


def hosted(period: int) -> Form:
    return Form(f'hosted, period {period}', closed(period))


def processes(period: int) -> Form:
    return Form(f'processes, period {period}', closed(period), processes=True)


def replay_events(data: np.ndarray, dt: float) -> list[dict[str, Any]]:
    """Step events that play the commands of a run's rows ``data`` (``runner.COLUMNS``): one
    at every step where a channel's command changes, by the change."""
    first = COLUMNS.index(CHANNELS[0])
    assert tuple(COLUMNS[first : first + len(CHANNELS)]) == CHANNELS, 'not adjacent columns'
    events: list[dict[str, Any]] = []
    before = [0.0] * len(CHANNELS)
    for k, row in enumerate(data[:, first : first + len(CHANNELS)].tolist()):
        for i, (channel, value) in enumerate(zip(CHANNELS, row, strict=True)):
            if value != before[i]:
                change = value - before[i]
                events.append(
                    {'channel': channel, 'type': 'step', 'time': k * dt, 'value': change}
                )
                before[i] = value
    return events


def variants(tmp: Path, periods: list[int]) -> dict[str, Path]:
    """Scenario files by label: open loop, the replay of the first period's closed loop, and
    the closed loop at each control period."""
    data = yaml.safe_load(resolve_scenario(SCENARIO).read_text())
    files = {}
    open_loop = {k: v for k, v in data.items() if not k.startswith('control')}
    files[OPEN] = tmp / 'open_loop.yaml'
    files[OPEN].write_text(yaml.safe_dump(open_loop))
    for period in periods:
        files[closed(period)] = tmp / f'period_{period}.yaml'
        timing = {'control_period': period, 'control_delay': period}
        files[closed(period)].write_text(yaml.safe_dump({**data, **timing}))
    loop = run(load_scenario(str(files[closed(periods[0])]))).data
    events = replay_events(loop, data['dt'])
    files[REPLAY] = tmp / 'replay.yaml'
    files[REPLAY].write_text(yaml.safe_dump({**open_loop, 'events': events}))
    played = run(load_scenario(str(files[REPLAY]))).data
    print(
        f'{REPLAY}: {len(events)} step events; in-process, max |replay - {closed(periods[0])}| '
        f'over every signal {np.max(np.abs(played - loop)):.2g}'
    )
    return files


def load() -> str:
    return ' '.join(f'{x:.2f}' for x in os.getloadavg())


def ratio_line(rtf: list[float], base: list[float], over: str) -> str:
    """The paired ratios of one form over a baseline: median, quartiles, cost."""
    ratios = [value / of for value, of in zip(rtf, base, strict=True)]
    median = statistics.median(ratios)
    low, _, high = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else ratios * 3
    return (
        f'/ {over}, paired: median {median:.3f} (quartiles {low:.3f}-{high:.3f}, '
        f'{len(ratios)} gos): cost {100 * (1 - median):.1f} %'
    )


def order(periods: list[int], go: int) -> list[Form]:
    """The runs of one go: open loop, then the replay and the first period's two closed loops
    (rotated by one place every go), then the other periods'."""
    first = [Form(REPLAY, REPLAY), hosted(periods[0]), processes(periods[0])]
    shift = go % len(first)
    rest = [form for p in periods[1:] for form in (hosted(p), processes(p))]
    return [Form(OPEN, OPEN), *first[shift:], *first[:shift], *rest]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--runs', type=int, default=12, help='gos (runs per configuration)')
    parser.add_argument('--periods', type=int, nargs='+', default=[10, 1])
    args = parser.parse_args()
    private_loopback()
    print(f'load average before: {load()}')
    rtf: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        files = variants(Path(tmp), args.periods)
        for go in range(args.runs):
            for form in order(args.periods, go):
                res = run_graph(str(files[form.scenario]), controller_processes=form.processes)
                for warning in res.teardown:
                    print(f'warning: {warning}')
                rtf.setdefault(form.label, []).append(res.sim_s / res.loop_wall_s)
            print(f'go {go + 1}: ' + ', '.join(f'{k} {v[-1]:.2f}' for k, v in rtf.items()))
    print(f'load average after: {load()}')
    for label, values in rtf.items():
        print(f'{label}: real-time factor median {statistics.median(values):.2f}')
    for form in (f(p) for p in args.periods for f in (hosted, processes)):
        for over in (REPLAY, OPEN):
            print(f'  {form.label} {ratio_line(rtf[form.label], rtf[over], over)}')
    print(f'  {REPLAY} {ratio_line(rtf[REPLAY], rtf[OPEN], OPEN)}')


if __name__ == '__main__':
    main()
