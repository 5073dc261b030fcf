"""What recording costs the graph: `run SCENARIO` without a bag, with the recorder as a process,
hosted in the chassis' process, and as a process the chassis feeds through a pipe, alternating
in one run (issue 21).

``./vsim python benchmarks/bench_recording.py [--runs 3] [--scenario ex4_step_steer_small]
[--modes 'no bag,hosted,piped']`` runs the scenario through the graph (rate 0: as fast as
possible) in rounds of one run per mode (``--no-bag``, ``--recorder process``, ``--recorder
hosted``, ``--recorder piped``), so that the load of the shared machine falls on every mode
alike, and prints per mode:

- the real-time factor of the stepping: sim time / the chassis' own stepping wall time (its
  ``summary`` line: start-up and teardown excluded); the median, its ratio to the median
  without a bag, and the median of the per-round ratios (each run against the same round's
  run without a bag);
- the CPU time of every node process per step [us] (user + system, from the launcher's
  ``RUSAGE_CHILDREN``: start-up included; the piped recorder is the chassis' child, reaped by
  it, so counted too), which a loaded machine moves less than wall time.

Each bag is checked complete (every per-step topic one message per step). Discovery stays on
loopback, in ``ROS_DOMAIN_ID`` ``VEHICLE_SIM_BENCH_DOMAIN`` (default 170) so that parallel
sessions do not hear each other.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import tempfile
from pathlib import Path
from typing import NamedTuple

MODES = ('no bag', 'process', 'hosted', 'piped')


class Sample(NamedTuple):
    rtf: float  # real-time factor of the stepping
    cpu_us: float  # CPU of the node processes per step [us]


def children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def one_run(scenario: str, mode: str, tmp: Path) -> Sample:
    """One graph run of ``scenario`` in ``mode``; its bag checked complete."""
    from vehicle_sim.bag.reader import BagReader
    from vehicle_sim.graph.topics import PER_STEP_TOPICS
    from vehicle_sim.launcher.run import run_graph

    bag = None if mode == 'no bag' else tmp / 'bag'
    cpu0 = children_cpu_s()
    res = run_graph(scenario, bag=bag, recorder='process' if mode == 'no bag' else mode)
    cpu = children_cpu_s() - cpu0
    for warning in res.teardown:
        print(f'warning: {warning}')
    if bag is not None:
        counts = {t: s.message_count for t, s in BagReader(bag).scan().items()}
        short = {t: counts.get(t, 0) for t in PER_STEP_TOPICS if counts.get(t, 0) != res.steps}
        if short:
            raise SystemExit(f'{mode}: incomplete bag {short} of {res.steps} steps')
    return Sample(res.sim_s / res.loop_wall_s, 1e6 * cpu / res.steps)


def report(scenario: str, runs: dict[str, list[Sample]]) -> None:
    """Print the medians and ratios of every mode."""
    base = runs.get('no bag', [])
    base_rtf = statistics.median(s.rtf for s in base) if base else float('nan')
    print(f'{scenario}, rate 0, {len(next(iter(runs.values())))} alternating rounds')
    for mode, samples in runs.items():
        rtf = [s.rtf for s in samples]
        med = statistics.median(rtf)
        paired = [s.rtf / b.rtf for s, b in zip(samples, base, strict=False)]
        cpu = statistics.median(s.cpu_us for s in samples)
        print(
            f'{mode:>8}: real-time factor median {med:.3f} '
            f'({", ".join(f"{v:.3f}" for v in rtf)}), / no bag {med / base_rtf:.3f}; '
            f'per round / no bag median {statistics.median(paired):.3f} '
            f'({", ".join(f"{p:.2f}" for p in paired)}); CPU of the nodes {cpu:.0f} us/step'
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--runs', type=int, default=3, help='rounds (one run per mode each)')
    parser.add_argument('--scenario', default='ex4_step_steer_small')
    parser.add_argument('--modes', default=','.join(MODES), help=f'of {", ".join(MODES)}')
    args = parser.parse_args()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ['ROS_DOMAIN_ID'] = os.environ.get('VEHICLE_SIM_BENCH_DOMAIN', '170')
    modes = args.modes.split(',')
    if 'no bag' in modes:  # the baseline of each round first
        modes.insert(0, modes.pop(modes.index('no bag')))
    runs: dict[str, list[Sample]] = {m: [] for m in modes}
    for round_ in range(args.runs):
        for mode in modes:
            with tempfile.TemporaryDirectory() as tmp:
                sample = one_run(args.scenario, mode, Path(tmp))
            runs[mode].append(sample)
            print(
                f'round {round_ + 1}, {mode}: real-time factor {sample.rtf:.3f}, '
                f'CPU {sample.cpu_us:.0f} us/step',
                flush=True,
            )
    report(args.scenario, runs)


if __name__ == '__main__':
    main()
