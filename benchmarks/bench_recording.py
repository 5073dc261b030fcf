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
  it, so counted too), which a loaded machine moves less than wall time; and of the chassis
  process alone (a hosted recorder included) and of a recorder process, sampled from /proc
  every 50 ms (the last sample before each exits; start-up included). In lockstep the
  chassis' CPU is on every step's critical path, a recorder process's is not.

``--baseline DIR`` adds a mode ``piped DIR``: piped with the nodes' code of another checkout
(``PYTHONPATH=DIR`` for the node processes, e.g. ``/work/main``), for an A/B of a change in the
same rounds. Each bag is checked complete (every per-step topic one message per step).
Discovery stays on loopback, in ``ROS_DOMAIN_ID`` ``VEHICLE_SIM_BENCH_DOMAIN`` (default 170)
so that parallel sessions do not hear each other.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import statistics
import tempfile
import threading
from pathlib import Path
from typing import NamedTuple

MODES = ('no bag', 'process', 'hosted', 'piped')


class Sample(NamedTuple):
    rtf: float  # real-time factor of the stepping
    cpu_us: float  # CPU of the node processes per step [us]
    chassis_us: float  # CPU of the chassis process per step [us] (its hosted recorder in it)
    recorder_us: float  # CPU of a recorder process per step [us] (piped or process; 0: none)


TICK = os.sysconf('SC_CLK_TCK')
# The process of each part, by the module it runs (python -m MODULE)
PARTS = {
    'vehicle_sim.nodes.chassis': 'chassis',
    'vehicle_sim.recorder.hosted': 'chassis',
    'vehicle_sim.recorder.piped': 'chassis',
    'vehicle_sim.recorder.node': 'recorder',
    'vehicle_sim.recorder.pipe_recorder': 'recorder',
}


class CpuSampler(threading.Thread):
    """Every 50 ms the CPU time [s] of every process below this one (children and theirs: a
    piped recorder is the chassis' child), the last value seen per pid kept, with its part."""

    def __init__(self) -> None:
        super().__init__(daemon=True)
        self.cpu: dict[int, tuple[str, float]] = {}
        self.stop = threading.Event()

    def run(self) -> None:
        while not self.stop.wait(0.05):
            try:
                self.sample()
            except Exception as err:  # a sample lost, not the series
                print(f'warning: CPU sample failed: {err!r}', flush=True)

    def sample(self) -> None:
        family = {os.getpid()}
        stats = {}
        for entry in Path('/proc').iterdir():
            if entry.name.isdigit():
                try:
                    stat = (entry / 'stat').read_text()
                    cmd = (entry / 'cmdline').read_bytes().split(b'\0')
                    fields = stat[stat.rindex(')') + 2 :].split()
                    stats[int(entry.name)] = (int(fields[1]), fields, cmd)
                except (OSError, ValueError, IndexError):  # gone meanwhile
                    continue
        for _ in range(3):  # children, grandchildren
            family |= {pid for pid, (ppid, _, _) in stats.items() if ppid in family}
        for pid, (_, fields, cmd) in stats.items():
            if pid in family and pid != os.getpid():
                is_module = len(cmd) > 2 and cmd[1] == b'-m'
                module = cmd[2].decode(errors='replace') if is_module else ''
                cpu = (int(fields[11]) + int(fields[12])) / TICK
                self.cpu[pid] = (PARTS.get(module, 'other'), cpu)

    def part(self, name: str) -> float:
        return sum(cpu for part, cpu in self.cpu.values() if part == name)


def children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def one_run(scenario: str, mode: str, tmp: Path) -> Sample:
    """One graph run of ``scenario`` in ``mode`` (``piped DIR``: piped, the nodes run from
    checkout DIR); its bag checked complete."""
    mode, _, tree = mode.partition(' ')
    with_tree = {'PYTHONPATH': tree} if tree else {}
    saved = {name: os.environ.get(name) for name in with_tree}
    os.environ.update(with_tree)
    try:
        return _one_run(scenario, mode, tmp)
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _one_run(scenario: str, mode: str, tmp: Path) -> Sample:
    from vehicle_sim.bag.reader import BagReader
    from vehicle_sim.graph.topics import PER_STEP_TOPICS
    from vehicle_sim.launcher.run import run_graph

    bag = None if mode == 'no bag' else tmp / 'bag'
    cpu0 = children_cpu_s()
    sampler = CpuSampler()
    sampler.start()
    try:
        res = run_graph(scenario, bag=bag, recorder='process' if mode == 'no bag' else mode)
    finally:
        sampler.stop.set()
        sampler.join()
    cpu = children_cpu_s() - cpu0
    for warning in res.teardown:
        print(f'warning: {warning}')
    if bag is not None:
        counts = {t: s.message_count for t, s in BagReader(bag).scan().items()}
        short = {t: counts.get(t, 0) for t in PER_STEP_TOPICS if counts.get(t, 0) != res.steps}
        if short:
            raise SystemExit(f'{mode}: incomplete bag {short} of {res.steps} steps')
    per_step = 1e6 / res.steps
    return Sample(
        res.sim_s / res.loop_wall_s,
        cpu * per_step,
        sampler.part('chassis') * per_step,
        sampler.part('recorder') * per_step,
    )


def report(scenario: str, runs: dict[str, list[Sample]]) -> None:
    """Print the medians and ratios of every mode."""
    base = runs.get('no bag', [])
    base_rtf = statistics.median(s.rtf for s in base) if base else float('nan')
    print(f'{scenario}, rate 0, {len(next(iter(runs.values())))} alternating rounds')
    for mode, samples in runs.items():
        rtf = [s.rtf for s in samples]
        med = statistics.median(rtf)
        paired = [s.rtf / b.rtf for s, b in zip(samples, base, strict=False)] or [math.nan]
        cpu = statistics.median(s.cpu_us for s in samples)
        chassis = statistics.median(s.chassis_us for s in samples)
        recorder = statistics.median(s.recorder_us for s in samples)
        print(
            f'{mode:>8}: real-time factor median {med:.3f} '
            f'({", ".join(f"{v:.3f}" for v in rtf)}), / no bag {med / base_rtf:.3f}; '
            f'per round / no bag median {statistics.median(paired):.3f} '
            f'({", ".join(f"{p:.2f}" for p in paired)}); CPU of the nodes {cpu:.0f} us/step, '
            f'of the chassis process {chassis:.0f}, of a recorder process {recorder:.0f}'
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--runs', type=int, default=3, help='rounds (one run per mode each)')
    parser.add_argument('--scenario', default='ex4_step_steer_small')
    parser.add_argument('--modes', default=','.join(MODES), help=f'of {", ".join(MODES)}')
    parser.add_argument('--baseline', help='another checkout: adds the mode "piped DIR"')
    args = parser.parse_args()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ['ROS_DOMAIN_ID'] = os.environ.get('VEHICLE_SIM_BENCH_DOMAIN', '170')
    modes = args.modes.split(',')
    if args.baseline:
        modes.append(f'piped {Path(args.baseline).resolve()}')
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
                f'CPU {sample.cpu_us:.0f} us/step (chassis {sample.chassis_us:.0f}, '
                f'recorder process {sample.recorder_us:.0f})',
                flush=True,
            )
    report(args.scenario, runs)


if __name__ == '__main__':
    main()
