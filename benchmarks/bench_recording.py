"""What recording costs the graph, as a user gets it: `vehicle-sim run SCENARIO` without a bag
and with one, the recorder in each place, alternating in one run (issue 21).

``./vsim python benchmarks/bench_recording.py [--runs 3] [--scenario ex4_step_steer_small]
[--modes 'no bag,piped'] [--baseline DIR] [--add-message] [--in-process]`` runs the command a
user types, ``python -m vehicle_sim.cli.main run SCENARIO --quiet`` with ``--no-bag`` or
``--bag DIR --recorder MODE`` (``process``, ``hosted``, ``piped``), as a subprocess of its own
(rate 0: as fast as possible), in rounds of one run per mode, so that the load of the shared
machine falls on every mode alike, and prints per mode:

- the real-time factor of the stepping: sim time / the stepping wall time the command prints
  (the chassis' own ``summary``: start-up and teardown excluded); its median, the median of
  the per-round ratios to the same round's run without a bag;
- the wall time outside the stepping (start-up and teardown: the command's wall time, as it
  prints it, minus the stepping);
- the CPU time per step [us] of each process of the run (user + system, start-up included):
  the launcher, the chassis (a hosted recorder in it), both tyres, the player, a recorder
  process (piped: the chassis' child), read from ``/proc/PID/stat`` every 0.1 s for the run's
  own processes only (found through ``/proc/PID/task/TID/children``; the last value before a
  process exits is kept, so each loses at most 0.1 s of its tail); in brackets the same
  between the chassis' progress lines at 10 % and 90 % of the run (read from its stdout), the
  steady stepping without start-up and teardown; and at the end the same steady CPU per step
  per thread (``/proc/PID/task/TID/stat``), summed per part and thread name: ``main`` a
  process's main thread, ``python`` its other Python threads (the piped recorder's pipe
  reader), ``dds.shm``, ``dds.ev``, ``dds.udp`` Fast DDS's receive and event threads.

Extra modes for A/B in the same rounds: ``--baseline DIR`` adds ``piped DIR`` (piped with the
code of another checkout, ``PYTHONPATH=DIR``, e.g. ``/work/main``: the tyres over DDS there);
``--modes`` also takes ``piped idle``, ``piped nice19``, ``piped nice10`` (the recorder process
scheduled so, set in it by a ``sitecustomize`` before rclpy starts its threads) and ``piped
no-write`` (an ablation: the recorder writes no message to the MCAP; its bag is not checked);
``--add-message`` adds ``piped add_message`` (the bag writer's
:class:`~vehicle_sim.bag.mcap_writer.MessageAppender` on its fallback, mcap's ``add_message``
per message, through a ``sitecustomize`` in a temporary directory); ``--in-process`` adds ``no
bag in-process``, the way this script measured before 2026-12-25 (``run_graph`` in this
process with a thread sampling the whole of ``/proc`` every 50 ms beside it). Each bag is
checked complete (every per-step topic one message per step). Discovery stays on loopback;
run i uses ``ROS_DOMAIN_ID`` FIRST + i % COUNT of ``VEHICLE_SIM_BENCH_DOMAINS`` (``FIRST:COUNT``,
default ``170:10``), so that two runs in a row never share a domain and parallel sessions
(given ranges of their own) never hear each other.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import NamedTuple

MODES = ('no bag', 'process', 'hosted', 'piped')
TICK = os.sysconf('SC_CLK_TCK')
# The part of a run each process is, by the module it runs (python -m MODULE)
PARTS = {
    'vehicle_sim.cli.main': 'launcher',
    'vehicle_sim.nodes.chassis': 'chassis',
    'vehicle_sim.recorder.hosted': 'chassis',
    'vehicle_sim.recorder.piped': 'chassis',
    'vehicle_sim.nodes.tyre': 'tyres',
    'scenario_player.player_node': 'player',
    'vehicle_sim.recorder.node': 'recorder',
    'vehicle_sim.recorder.pipe_recorder': 'recorder',
}
SHOWN = ('launcher', 'chassis', 'tyres', 'player', 'recorder')
MARKS = (0.1, 0.9)  # the part of the run the steady CPU is taken over
SUMMARY = re.compile(r'([\d.]+) s sim in ([\d.]+) s wall \(([\d.]+) s stepping\)')
# A module's patch in every process that imports it (``{module}``, ``{patch}``: a statement on
# ``module``); ``{install}``: the line that installs the hook.
HOOK = """\
import importlib.abc, importlib.util, sys
class _Hook(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name != {module!r}:
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        run = spec.loader.exec_module
        def exec_module(module):
            run(module)
            {patch}
        spec.loader.exec_module = exec_module
        return spec
{install}
"""
IN_RECORDER = (
    "if b'vehicle_sim.recorder.pipe_recorder' in open('/proc/self/cmdline', 'rb').read():"
)
# Makes MessageAppender fall back to mcap's add_message in every process that imports it.
ADD_MESSAGE = HOOK.format(
    module='vehicle_sim.bag.mcap_writer',
    patch="module.MessageAppender.__init__.__kwdefaults__['bulk'] = False",
    install='sys.meta_path.insert(0, _Hook())',
)

# The recorder process's scheduling, set in it before rclpy starts (its DDS threads inherit it)
RECORDER_SCHEDULING = (
    'import os\n'
    + IN_RECORDER
    + """
    {}
"""
)
# An ablation (its bag is not checked): the recorder process writes no message to the MCAP
NO_WRITE = HOOK.format(
    module='vehicle_sim.bag.writer',
    patch='module.BagWriter.write_many = lambda self, messages: None',
    install=IN_RECORDER + '\n    sys.meta_path.insert(0, _Hook())',
)

SCHEDULING = {
    'idle': 'os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))',
    'nice19': 'os.nice(19)',
    'nice10': 'os.nice(10)',
}


class Sample(NamedTuple):
    rtf: float  # real-time factor of the stepping
    outside_s: float  # wall time of the command outside the stepping [s]
    cpu_us: dict[str, float]  # CPU per step [us] of each part, start-up included
    steady_us: dict[str, float]  # the same between the chassis' 10 % and 90 % progress lines
    threads_us: dict[str, float] = {}  # steady CPU per step [us] per ``part/thread``


class FamilySampler(threading.Thread):
    """Every ``period_s`` the CPU time [s] of process ``root`` and its descendants (through
    ``/proc/PID/task/TID/children``), the last value seen per pid kept, with its part; and
    ``marks``: the CPU of every part and the sim time [s] at the first samples past each of
    ``MARKS`` of the chassis' progress (its ``progress`` lines, read from its stdout)."""

    def __init__(self, root: int, duration_s: float, period_s: float = 0.1) -> None:
        super().__init__(daemon=True)
        self.root, self.period_s, self.duration_s = root, period_s, duration_s
        self.cpu: dict[int, tuple[str, float]] = {}
        # per thread: (pid, tid) -> (part, thread's name, CPU [s])
        self.threads: dict[tuple[int, int], tuple[str, str, float]] = {}
        self.marks: list[tuple[float, dict[str, float]]] = []
        self.thread_marks: list[dict[str, float]] = []
        self.stop = threading.Event()

    def run(self) -> None:
        while not self.stop.wait(self.period_s):
            self.sample()
            if len(self.marks) < len(MARKS):
                sim = self.chassis_sim_s()
                if sim >= MARKS[len(self.marks)] * self.duration_s:
                    self.marks.append((sim, {p: self.part(p) for p in SHOWN}))
                    self.thread_marks.append(self.by_thread())

    def chassis_sim_s(self) -> float:
        """The sim time [s] of the chassis' last progress line (0: none yet)."""
        for pid, (part, _) in self.cpu.items():
            if part == 'chassis':
                try:
                    with open(f'/proc/{pid}/fd/1', 'rb') as out:
                        out.seek(max(out.seek(0, 2) - 256, 0))
                        lines = out.read().decode(errors='replace').splitlines()
                except OSError:
                    return 0.0
                for line in reversed(lines):
                    if line.startswith('progress '):
                        return float(line.split()[1])
        return 0.0

    def sample(self) -> None:
        pending = [self.root]
        while pending:
            pid = pending.pop()
            try:
                stat = Path(f'/proc/{pid}/stat').read_text()
                # read every time: a child just forked has its parent's until it execs (and a
                # zombie none: then the part it had)
                cmd = Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')
                module = cmd[2].decode() if len(cmd) > 2 and cmd[1] == b'-m' else ''
                part = PARTS.get(module, 'other') if cmd != [b''] else self.cpu[pid][0]
                fields = stat[stat.rindex(')') + 2 :].split()
                self.cpu[pid] = (part, (int(fields[11]) + int(fields[12])) / TICK)
                for task in Path(f'/proc/{pid}/task').iterdir():
                    pending += [int(c) for c in (task / 'children').read_text().split()]
                    self.sample_thread(part, pid, task)
            except (OSError, ValueError, IndexError, KeyError):  # gone meanwhile
                continue

    def sample_thread(self, part: str, pid: int, task: Path) -> None:
        """The CPU of one thread of ``pid``: its name ``main`` for the process's main thread,
        else its ``comm`` (Fast DDS names its threads; Python's threads keep the process's)."""
        try:
            stat = (task / 'stat').read_text()
        except OSError:
            return
        tid = int(task.name)
        fields = stat[stat.rindex(')') + 2 :].split()
        name = 'main' if tid == pid else stat[stat.index('(') + 1 : stat.rindex(')')]
        name = re.sub(r'[.\d]+$', '', re.sub(r'\.\d+\.', '.', name))  # no ports, pids
        self.threads[pid, tid] = (part, name, (int(fields[11]) + int(fields[12])) / TICK)

    def by_thread(self) -> dict[str, float]:
        """CPU [s] summed per ``part/thread name``."""
        out: dict[str, float] = {}
        for part, name, cpu in self.threads.values():
            out[f'{part}/{name}'] = out.get(f'{part}/{name}', 0.0) + cpu
        return out

    def part(self, name: str) -> float:
        return sum(cpu for part, cpu in self.cpu.values() if part == name)


def _domains() -> list[int]:
    first, _, count = os.environ.get('VEHICLE_SIM_BENCH_DOMAINS', '170:10').partition(':')
    return [int(first) + i for i in range(int(count or 1))]


def command_run(
    scenario: str, mode: str, tmp: Path, *, domain: int
) -> tuple[Sample, Path | None, int]:
    """One ``vehicle-sim run`` of ``scenario`` in ``mode`` as a subprocess: its sample, its
    bag (None: none) and its step count."""
    place, _, variant = ('no bag', '', '') if mode == 'no bag' else mode.partition(' ')
    env = {
        **os.environ,
        'ROS_DOMAIN_ID': str(domain),
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
    }
    if variant.startswith('nack'):  # the graph's profile, writers' NACK suppression N ms
        from vehicle_sim.graph.dds import PROFILE, PROFILE_VARIABLES

        ns = int(variant[4:]) * 1_000_000
        times = f'<nackSupressionDuration><sec>0</sec><nanosec>{ns}</nanosec>'
        xml = PROFILE.read_text().replace(
            '</heartbeatPeriod>', f'</heartbeatPeriod>{times}</nackSupressionDuration>'
        )
        (tmp / 'profile.xml').write_text(xml)
        env.update({name: '' for name in PROFILE_VARIABLES})
        env[PROFILE_VARIABLES[0]] = str(tmp / 'profile.xml')
    site = {'add_message': ADD_MESSAGE, 'no-write': NO_WRITE}.get(variant)
    if variant in SCHEDULING:
        site = RECORDER_SCHEDULING.format(SCHEDULING[variant])
    if site is not None:
        (tmp / 'site').mkdir()
        (tmp / 'site' / 'sitecustomize.py').write_text(site)
        env['PYTHONPATH'] = str(tmp / 'site')
    elif variant:
        env['PYTHONPATH'] = variant  # another checkout's code
    bag = None if place == 'no bag' else tmp / 'bag'
    where = ['--no-bag'] if bag is None else ['--bag', str(bag), '--recorder', place]
    proc = subprocess.Popen(
        [sys.executable, '-m', 'vehicle_sim.cli.main', 'run', scenario, '--quiet', *where],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    sampler = FamilySampler(proc.pid, _duration(scenario))
    sampler.start()
    out, _ = proc.communicate()
    sampler.stop.set()
    sampler.join()
    found = SUMMARY.search(out)
    if proc.returncode or found is None:
        raise SystemExit(f'{mode}: exit {proc.returncode}\n{out}')
    sim, wall, stepping = (float(v) for v in found.groups())
    steps = round(sim * 1000) + 1  # dt 1 ms (the shipped scenarios'); checked on the bag
    cpu = {part: sampler.part(part) * 1e6 / steps for part in SHOWN}
    steady, threads = {}, {}
    if len(sampler.marks) == len(MARKS):
        (sim0, cpu0), (sim1, cpu1) = sampler.marks
        per_step = 1e6 / ((sim1 - sim0) * 1000)
        steady = {p: (cpu1[p] - cpu0[p]) * per_step for p in SHOWN}
        th0, th1 = sampler.thread_marks
        threads = {t: (v - th0.get(t, 0.0)) * per_step for t, v in th1.items()}
    return Sample(sim / stepping, wall - stepping, cpu, steady, threads), bag, steps


def _duration(scenario: str) -> float:
    from vehicle_sim.scenario import load_scenario

    return load_scenario(scenario).duration


def in_process_run(scenario: str, *, domain: int) -> tuple[Sample, None, int]:
    """The measurement of before: ``run_graph`` without a bag in this process, a thread
    reading all of /proc every 50 ms beside it (its CPU per part not kept)."""
    from vehicle_sim.launcher.run import run_graph

    os.environ.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    stop = threading.Event()

    def scan_proc() -> None:
        while not stop.wait(0.05):
            for entry in Path('/proc').iterdir():
                if entry.name.isdigit():
                    try:
                        (entry / 'stat').read_text()
                        (entry / 'cmdline').read_bytes()
                    except OSError:
                        continue

    thread = threading.Thread(target=scan_proc, daemon=True)
    start = time.monotonic()
    thread.start()
    try:
        res = run_graph(scenario, bag=None, recorder='process')
    finally:
        stop.set()
        thread.join()
    wall = time.monotonic() - start
    return Sample(res.sim_s / res.loop_wall_s, wall - res.loop_wall_s, {}, {}), None, res.steps


def check_bag(bag: Path, steps: int, mode: str) -> None:
    from vehicle_sim.bag.reader import BagReader
    from vehicle_sim.graph.topics import PER_STEP_TOPICS

    counts = {t: s.message_count for t, s in BagReader(bag).scan().items()}
    short = {t: counts.get(t, 0) for t in PER_STEP_TOPICS if counts.get(t, 0) != steps}
    if short:
        raise SystemExit(f'{mode}: incomplete bag {short} of {steps} steps')


def report(scenario: str, runs: dict[str, list[Sample]]) -> None:
    """Print the medians and ratios of every mode."""
    base = runs.get('no bag', [])
    print(f'{scenario}, rate 0, {len(next(iter(runs.values())))} alternating rounds')
    for mode, samples in runs.items():
        rtf = [s.rtf for s in samples]
        paired = [s.rtf / b.rtf for s, b in zip(samples, base, strict=False)] or [float('nan')]
        outside = statistics.median(s.outside_s for s in samples)
        cpu = {p: statistics.median(s.cpu_us.get(p, 0.0) for s in samples) for p in SHOWN}
        steady = {p: statistics.median(s.steady_us.get(p, 0.0) for s in samples) for p in SHOWN}
        parts = ', '.join(f'{p} {v:.0f} ({steady[p]:.0f})' for p, v in cpu.items())
        print(
            f'{mode:>18}: real-time factor median {statistics.median(rtf):.3f} '
            f'({", ".join(f"{v:.3f}" for v in rtf)}); per round / no bag median '
            f'{statistics.median(paired):.3f} ({", ".join(f"{p:.2f}" for p in paired)}); '
            f'outside the stepping {outside:.2f} s; CPU us/step (steady): {parts}, '
            f'total {sum(cpu.values()):.0f} ({sum(steady.values()):.0f})'
        )


def report_threads(runs: dict[str, list[Sample]]) -> None:
    """Print the steady CPU per step of every thread (name), median over rounds, per mode."""
    names = sorted({t for samples in runs.values() for s in samples for t in s.threads_us})
    print('steady CPU per step [us], median of rounds, per part/thread: ' + ' | '.join(runs))
    for name in names:
        values = [
            statistics.median(s.threads_us.get(name, 0.0) for s in samples)
            for samples in runs.values()
        ]
        if max(values) >= 1.0:
            print(f'{name:>32}: ' + ' | '.join(f'{v:7.1f}' for v in values))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--runs', type=int, default=3, help='rounds (one run per mode each)')
    parser.add_argument('--scenario', default='ex4_step_steer_small')
    parser.add_argument(
        '--modes',
        default=','.join(MODES),
        help=f'of {", ".join(MODES)}; "piped VARIANT": {", ".join(SCHEDULING)} (the recorder '
        'process scheduled so), add_message, no-write (ablation), or a checkout DIR',
    )
    parser.add_argument('--baseline', help='another checkout: adds the mode "piped DIR"')
    parser.add_argument('--add-message', action='store_true', help='adds "piped add_message"')
    parser.add_argument('--in-process', action='store_true', help='adds "no bag in-process"')
    args = parser.parse_args()
    modes = args.modes.split(',')
    if args.baseline:
        modes.append(f'piped {Path(args.baseline).resolve()}')
    if args.add_message:
        modes.append('piped add_message')
    if args.in_process:
        modes.append('no bag in-process')
    if 'no bag' in modes:  # the baseline of each round first
        modes.insert(0, modes.pop(modes.index('no bag')))
    domains, i = _domains(), 0
    runs: dict[str, list[Sample]] = {m: [] for m in modes}
    for round_ in range(args.runs):
        for mode in modes:
            domain, i = domains[i % len(domains)], i + 1
            with tempfile.TemporaryDirectory() as tmp:
                if mode == 'no bag in-process':
                    sample, bag, steps = in_process_run(args.scenario, domain=domain)
                else:
                    sample, bag, steps = command_run(args.scenario, mode, Path(tmp), domain=domain)
                if bag is not None and not mode.endswith('no-write'):
                    check_bag(bag, steps, mode)
            runs[mode].append(sample)
            parts = ', '.join(
                f'{p} {v:.0f} ({sample.steady_us.get(p, 0.0):.0f})'
                for p, v in sample.cpu_us.items()
            )
            print(
                f'round {round_ + 1}, {mode}: real-time factor {sample.rtf:.3f}, outside the '
                f'stepping {sample.outside_s:.2f} s, CPU us/step (steady) {parts or "-"}; load '
                f'{os.getloadavg()[0]:.1f}',
                flush=True,
            )
    report(args.scenario, runs)
    report_threads(runs)


if __name__ == '__main__':
    main()
