"""What recording costs the graph: `run SCENARIO` without a bag, with the recorder as a process,
and with the recorder hosted in the chassis' process, alternating in one run.

``./vsim python benchmarks/bench_recording.py [--runs 3] [--scenario ex4_step_steer_small]``
runs the scenario through the graph (rate 0: as fast as possible) in rounds of one run per
mode (``--no-bag``, ``--recorder process``, ``--recorder hosted``), so that the load of the
shared machine falls on every mode alike, and prints per mode the median real-time factor of
the stepping (sim time / the chassis' own stepping wall time from its ``summary`` line: start-up
and teardown excluded) and its ratio to the run without a bag; each bag is checked complete.
Discovery stays on loopback, in ``ROS_DOMAIN_ID`` from ``VEHICLE_SIM_BENCH_DOMAIN`` (default
170) so that parallel sessions do not hear each other.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
from pathlib import Path

MODES = ('no bag', 'process', 'hosted')


def one_run(scenario: str, mode: str, tmp: Path) -> float:
    """Real-time factor of the stepping of one graph run in ``mode``."""
    from vehicle_sim.bag.reader import BagReader
    from vehicle_sim.graph.topics import PER_STEP_TOPICS
    from vehicle_sim.launcher.run import run_graph

    bag = None if mode == 'no bag' else tmp / 'bag'
    kwargs = {} if bag is None else {'recorder': mode.split('-')[0]}
    if mode == 'hosted-sw':  # TEMP A/B
        os.environ['VSIM_SWITCH'] = '0.00005'
    else:
        os.environ.pop('VSIM_SWITCH', None)
    res = run_graph(scenario, bag=bag, **kwargs)  # type: ignore[arg-type]
    for warning in res.teardown:
        print(f'warning: {warning}')
    if bag is not None:
        counts = {t: s.message_count for t, s in BagReader(bag).scan().items()}
        short = {t: counts.get(t, 0) for t in PER_STEP_TOPICS if counts.get(t, 0) != res.steps}
        if short:
            raise SystemExit(f'{mode}: incomplete bag {short} of {res.steps} steps')
    return res.sim_s / res.loop_wall_s


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--runs', type=int, default=3, help='rounds (one run per mode each)')
    parser.add_argument('--scenario', default='ex4_step_steer_small')
    parser.add_argument('--modes', default=','.join(MODES), help='comma-separated modes')
    args = parser.parse_args()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ['ROS_DOMAIN_ID'] = os.environ.get('VEHICLE_SIM_BENCH_DOMAIN', '170')
    modes = args.modes.split(',')
    rtf: dict[str, list[float]] = {m: [] for m in modes}
    for round_ in range(args.runs):
        for mode in modes:
            with tempfile.TemporaryDirectory() as tmp:
                rtf[mode].append(one_run(args.scenario, mode, Path(tmp)))
            print(f'round {round_ + 1}, {mode}: real-time factor {rtf[mode][-1]:.3f}', flush=True)
    base = statistics.median(rtf['no bag']) if 'no bag' in rtf else float('nan')
    print(f'{args.scenario}, rate 0, {args.runs} alternating rounds; stepping real-time factor')
    for mode, values in rtf.items():
        med = statistics.median(values)
        runs = ', '.join(f'{v:.3f}' for v in values)
        paired = [v / b for v, b in zip(values, rtf.get('no bag', []), strict=False)]
        pairs = ', '.join(f'{p:.2f}' for p in paired)
        print(
            f'{mode:>10}: median {med:.3f} ({runs}); median / no bag {med / base:.3f} '
            f'(costs {100 * (1 - med / base):.0f} %); per round / no bag: median '
            f'{statistics.median(paired) if paired else float("nan"):.3f} ({pairs})'
        )


if __name__ == '__main__':
    main()
