"""Closed-loop benchmark: what the shipped controllers as nodes cost the graph's real-time factor.

``./vsim python benchmarks/bench_closed_loop.py [--runs N] [--periods 10 1]`` runs the ISO 3888-2
double lane change (6.7 s at 1 ms, rate 0, no recorder) through the graph with its two
controllers as nodes (path_follower, speed_controller) at each control period, and the same
scenario without ``controllers:`` (open loop, the same graph otherwise), alternating in one go
(open, closed at each period, open, ...), N times each. It prints the real-time factor of the
stepping loop (the chassis' own clock, start-up excluded) of every run and, per configuration,
the median real-time factor and the ratio closed / open loop of each go (a closed-loop run
over the open-loop run just before it): their median and quartiles. Paired ratios, because the
machine's own speed drifts by +-20 % between gos here; the issue's target: at period 10
(100 Hz) the controllers cost at most 10 % of the real-time factor. Discovery stays on loopback.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
from pathlib import Path

import yaml
from bench_common import private_loopback

from vehicle_sim.launcher.run import run_graph
from vehicle_sim.scenario import resolve_scenario

SCENARIO = 'iso3888_double_lane_change'
OPEN = 'open loop'


def variants(tmp: Path, periods: list[int]) -> dict[str, Path]:
    """Scenario files by label: open loop, and closed loop at each control period."""
    data = yaml.safe_load(resolve_scenario(SCENARIO).read_text())
    files = {}
    open_loop = {k: v for k, v in data.items() if not k.startswith('control')}
    files[OPEN] = tmp / 'open_loop.yaml'
    files[OPEN].write_text(yaml.safe_dump(open_loop))
    for period in periods:
        label = f'controllers, period {period}'
        files[label] = tmp / f'period_{period}.yaml'
        files[label].write_text(
            yaml.safe_dump({**data, 'control_period': period, 'control_delay': period})
        )
    return files


def load() -> str:
    return ' '.join(f'{x:.2f}' for x in os.getloadavg())


def summary(label: str, rtf: list[float], base: list[float]) -> str:
    """The line of one configuration: median RTF, and the paired ratios to the open loop."""
    line = f'{label}: real-time factor median {statistics.median(rtf):.2f}'
    if label == OPEN:
        return line
    ratios = [closed / open_ for closed, open_ in zip(rtf, base, strict=True)]
    median = statistics.median(ratios)
    low, _, high = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else ratios * 3
    return (
        f'{line}; / open loop, paired: median {median:.3f} (quartiles {low:.3f}-{high:.3f}, '
        f'{len(ratios)} gos): cost {100 * (1 - median):.1f} %'
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--runs', type=int, default=8, help='gos (runs per configuration)')
    parser.add_argument('--periods', type=int, nargs='+', default=[10, 1])
    args = parser.parse_args()
    private_loopback()
    print(f'load average before: {load()}')
    rtf: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        files = variants(Path(tmp), args.periods)
        for go in range(args.runs):
            for label, path in files.items():  # open loop first: each ratio is of one go
                res = run_graph(str(path))
                for warning in res.teardown:
                    print(f'warning: {warning}')
                rtf.setdefault(label, []).append(res.sim_s / res.loop_wall_s)
            print(f'go {go + 1}: ' + ', '.join(f'{k} {v[-1]:.2f}' for k, v in rtf.items()))
    print(f'load average after: {load()}')
    for label, values in rtf.items():
        print(summary(label, values, rtf[OPEN]))


if __name__ == '__main__':
    main()
