"""The graph across two "hosts" with network delay: steps per second against the model
``local step + 2 x one-way latency`` (issue 22).

``./vsim python benchmarks/bench_netem.py [--runs 3] [--delays 0,0.1,0.5,1]
[--mechanism auto|netem|relay] [--relay process|thread] [--relay-priority fifo|normal]``
(root: it makes two network namespaces, 192.0.2.0/24 and nothing else routed, Fast DDS on
UDPv4 only: test/netns.py) runs, in rounds so that the shared machine's load falls on every
configuration alike:

- ``local``: the whole graph in one namespace (UDPv4 over its loopback): the local step;
- ``D ms``: the tyres in one namespace, the chassis and player in the other (``run --nodes``),
  D ms one way added between them.

The delay mechanism (printed): ``tc netem delay D`` on both ends of a veth pair where the
kernel has ``sch_netem`` (CI's runners, a stock kernel); otherwise (tc: "Specified qdisc kind
is unknown") the userspace delay line of test/tapdelay.py: two TAP devices, one in each
namespace, and a relay (a child process, or ``--relay thread``) passing each frame on D ms
late, at SCHED_FIFO priority 1 where allowed (``--relay-priority normal``: not), so that a
loaded machine delays a due frame less. The relay costs time of its own: first, in rounds, UDP
round trips (an echo, 64-byte datagrams) between the namespaces over a veth pair and through
the relay at D = 0 (as a process and as a thread), and its CPU per frame; its base one-way
latency is half the difference of the medians, and the one-way latency of a row is base + D +
the relay's mean lateness over the row's runs (how long after its due time a frame left;
netem: D).

Each graph run is ex4_step_steer_small (10 s at 1 ms, rate 0, no bag). It prints per
configuration the median (and range) of the chassis' stepping loop's mean step (its own clock,
start-up excluded), steps per second, the model's step (local + 2 x one-way) and the ratio
measured / model, the relay's CPU and lateness per run and a UDP round trip through it just
before the run; a least-squares fit of step = a + b x (2 x one-way) over the rows; and what
that means for a LAN at 1 kHz: the largest one-way latency that still allows real time,
(1000 us - a) / (2 b) from the fit. The load average is printed per round. The namespaces,
devices and relay are removed on exit, error and Ctrl-C.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / 'test'))  # test/netns.py, test/tapdelay.py

from netns import Pair, Unavailable, namespace_pair, stop_session  # noqa: E402
from tapdelay import DelayLine, median_us, round_trips, tap_pair  # noqa: E402

SCENARIO = 'ex4_step_steer_small'
STEPS = 10_000
DOMAIN = int(os.environ.get('VEHICLE_SIM_BENCH_DOMAIN', '209'))
STEPPING = re.compile(r'\(([0-9.]+) s stepping\)')
PROBES = 200  # round trips per probe round
END_WAIT_S = 120.0  # how long the tyres' side may outlive the chassis' side [s]


def _cli(*argv: str) -> list[str]:
    return [sys.executable, '-m', 'vehicle_sim.cli.main', 'run', SCENARIO, '--quiet', *argv]


def run_local(pair: Pair) -> float:
    """Mean step [us] of the whole graph in namespace 1."""
    env = pair.env(os.environ, DOMAIN)
    done = subprocess.run(
        pair.inside(1, _cli('--no-bag', '--network')), env=env, capture_output=True,
        text=True, timeout=900, check=True,
    )  # fmt: skip
    return _step_us(done.stdout)


def run_split(pair: Pair, run_id: str) -> float:
    """Mean step [us] with the tyres in namespace 0 and the chassis and player in 1; a tyres'
    side still running END_WAIT_S after the chassis' side ended is stopped and named."""
    env = pair.env(os.environ, DOMAIN)
    common = ['--no-bag', '--network', '--run-id', run_id]
    with tempfile.TemporaryFile() as out0:
        tyres = subprocess.Popen(
            pair.inside(0, _cli(*common, '--nodes', 'front_tyre,rear_tyre')), env=env,
            stdout=out0, stderr=subprocess.STDOUT, start_new_session=True,
        )  # fmt: skip
        try:
            rest = subprocess.run(
                pair.inside(1, _cli(*common, '--nodes', 'chassis,player')), env=env,
                capture_output=True, text=True, timeout=900, check=False,
            )  # fmt: skip
            tyres.wait(timeout=END_WAIT_S)
        except subprocess.TimeoutExpired:
            print(f"warning: run {run_id}: the tyres' side still ran {END_WAIT_S:.0f} s after "
                  "the chassis' side ended: stopped", flush=True)  # fmt: skip
        finally:
            stop_session(tyres)
        if rest.returncode != 0:
            out0.seek(0)
            raise RuntimeError(f'split run failed:\n{rest.stderr}\n{out0.read().decode()}')
    return _step_us(rest.stdout)


def _step_us(stdout: str) -> float:
    found = STEPPING.search(stdout)
    if found is None:
        raise RuntimeError(f'no stepping time in {stdout!r}')
    return float(found.group(1)) / STEPS * 1e6


def netem_delay(pair: Pair, delay_ms: float) -> str:
    """``netem delay`` on both veth ends, or none at 0 ('' when set, else tc's reason)."""
    for side in (0, 1):
        if delay_ms <= 0:
            pair.tc(side, 'qdisc', 'del', 'root')
            continue
        done = pair.tc(side, 'qdisc', 'replace', 'root', 'netem', 'delay', f'{delay_ms}ms')
        if done.returncode != 0:
            return done.stderr.strip() or f'tc exit {done.returncode}'
    return ''


@dataclass(frozen=True)
class Link:
    """The namespaces and how a delay is set between them."""

    mechanism: str
    pair: Pair
    set_delay: Callable[[float], None]
    line: DelayLine | None = None  # the relay (None: netem)


@contextlib.contextmanager
def open_link(mechanism: str, *, thread: bool, realtime: bool) -> Iterator[Link]:
    """The namespaces with the delay ``mechanism`` (``auto``: netem if the kernel has it, else
    the relay), printing which one and why."""
    if mechanism in ('auto', 'netem'):
        with namespace_pair() as pair:
            why = netem_delay(pair, 0.1)
            netem_delay(pair, 0.0)
            if not why:
                print('delay mechanism: tc netem on both ends of the veth pair', flush=True)
                yield Link('netem', pair, lambda ms: _must_netem(pair, ms))
                return
        if mechanism == 'netem':
            raise Unavailable(f'tc netem: {why}')
        print(f'tc netem unavailable ({why})', flush=True)
    kind = 'a thread' if thread else 'a child process'
    with tap_pair(thread=thread, realtime=realtime) as taps:
        priority = 'SCHED_FIFO 1' if taps.line.stats()['realtime'] else 'normal priority'
        print(f'delay mechanism: userspace relay (test/tapdelay.py: TAP devices, {kind}, '
              f'{priority})', flush=True)  # fmt: skip
        yield Link('relay', taps.pair, taps.line.set_delay, taps.line)


def _must_netem(pair: Pair, delay_ms: float) -> None:
    why = netem_delay(pair, delay_ms)
    if why:
        raise RuntimeError(f'tc netem delay {delay_ms}ms: {why}')


def _load() -> str:
    return ' '.join(f'{x:.1f}' for x in os.getloadavg())


@dataclass
class Base:
    """Round trips [us, medians of each round] over the veth and through the relay at D = 0,
    and the relay's CPU per frame [us], per relay kind."""

    rtt: dict[str, list[float]] = field(default_factory=dict)
    cpu_per_frame: dict[str, list[float]] = field(default_factory=dict)

    def one_way_us(self, kind: str) -> float:
        """The relay's base one-way latency over the veth's [us]: half the RTT difference."""
        relay, veth = (statistics.median(self.rtt[k]) for k in (kind, 'veth'))
        return (relay - veth) / 2


def _probe_relay(base: Base, *, thread: bool, realtime: bool) -> None:
    kind = 'thread' if thread else 'process'
    with tap_pair(thread=thread, realtime=realtime) as taps:
        before = taps.line.stats()
        rtts = round_trips(taps.pair, PROBES)
        after = taps.line.stats()
    base.rtt.setdefault(kind, []).append(median_us(rtts))
    frames = after['frames'] - before['frames']
    cpu_us = (after['cpu_ns'] - before['cpu_ns']) / 1e3
    base.cpu_per_frame.setdefault(kind, []).append(cpu_us / max(frames, 1))


def measure_base(rounds: int, *, realtime: bool) -> Base:
    """The veth's and the relay's (process, thread) round trips, alternating, in rounds."""
    base = Base()
    for i in range(rounds):
        order = ('veth', 'process', 'thread') if i % 2 == 0 else ('thread', 'process', 'veth')
        for kind in order:
            if kind == 'veth':
                with namespace_pair() as pair:
                    base.rtt.setdefault('veth', []).append(median_us(round_trips(pair, PROBES)))
            else:
                _probe_relay(base, thread=kind == 'thread', realtime=realtime)
        rtts = ', '.join(f'{k} {v[-1]:.0f} us' for k, v in base.rtt.items())
        print(f'probe round {i + 1} (load {_load()}): {rtts}', flush=True)
    return base


@dataclass
class Results:
    """Per configuration ('local', 'D ms'): mean steps [us] per run; the relay's CPU [% of
    the run's wall] and mean lateness [us] per run and the probed RTT [us] per delay."""

    steps: dict[str, list[float]] = field(default_factory=dict)
    relay_cpu: dict[str, list[float]] = field(default_factory=dict)
    late_us: dict[str, list[float]] = field(default_factory=dict)
    rtt_us: dict[str, list[float]] = field(default_factory=dict)


def _split_with_stats(link: Link, key: str, run_id: str, results: Results) -> float:
    """One split run; the relay's CPU share and lateness over it into ``results``."""
    if link.line is None:
        return run_split(link.pair, run_id)
    results.rtt_us.setdefault(key, []).append(median_us(round_trips(link.pair, 20)))
    before, start = link.line.stats(), time.monotonic_ns()
    step = run_split(link.pair, run_id)
    after, wall = link.line.stats(), time.monotonic_ns() - start
    frames = max(after['frames'] - before['frames'], 1)
    cpu = 100 * (after['cpu_ns'] - before['cpu_ns']) / wall
    results.relay_cpu.setdefault(key, []).append(cpu)
    results.late_us.setdefault(key, []).append(
        (after['late_ns'] - before['late_ns']) / frames / 1e3
    )
    return step


def measure(link: Link, runs: int, delays: list[float]) -> Results:
    """Step means [us] per configuration, in rounds (the order of the delays alternating)."""
    results = Results()
    for i in range(runs):
        print(f'round {i + 1}: load average {_load()}', flush=True)
        results.steps.setdefault('local', []).append(run_local(link.pair))
        for delay in delays if i % 2 == 0 else delays[::-1]:
            key = f'{delay:g} ms'
            link.set_delay(delay)
            try:
                step = _split_with_stats(link, key, f'netem-{i}-{delay:g}', results)
            finally:
                link.set_delay(0.0)
            results.steps.setdefault(key, []).append(step)
            print(f'round {i + 1}: {key}: {step:.0f} us/step', flush=True)
    return results


def _spread(values: list[float]) -> str:
    median = statistics.median(values)
    return f'{median:.0f} ({min(values):.0f}-{max(values):.0f})'


def report_base(base: Base) -> None:
    print(f'\nUDP round trips between the namespaces (64-byte datagrams, median of {PROBES}, '
          'median (range) over the rounds):')  # fmt: skip
    for kind, rtts in base.rtt.items():
        cpu = base.cpu_per_frame.get(kind)
        extra = f'; relay CPU {_spread(cpu)} us per frame' if cpu else ''
        one_way = f'; base one way {base.one_way_us(kind):.0f} us' if cpu else ''
        print(f'  {kind}: {_spread(rtts)} us{one_way}{extra}')


def _fit(points: list[tuple[float, float]]) -> tuple[float, float]:
    xs, ys = zip(*points, strict=True)
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    b = sum((x - mx) * (y - my) for x, y in points) / sum((x - mx) ** 2 for x in xs)
    return my - b * mx, b


def report(results: Results, delays: list[float], base_us: float) -> None:
    local = statistics.median(results.steps['local'])
    print(f'\nlocal step (whole graph, one namespace): {_spread(results.steps["local"])} us '
          f'({1e6 / local:.0f} steps/s)')  # fmt: skip
    print(f'one-way latency = {base_us:.0f} us (the base of the mechanism) + D + the lateness '
          'of the relay (its mean per frame over the runs: due to written)')  # fmt: skip
    print(
        '| one-way delay D | one-way latency [us] | steps/s | step [us] | model local + 2 x '
        'one-way [us] | measured / model | relay CPU [% wall] | relay lateness [us] | '
        'UDP round trip [us] |'
    )
    print('|---|---|---|---|---|---|---|---|---|')
    points = []
    for delay in delays:
        key = f'{delay:g} ms'
        steps = results.steps[key]
        late_us = statistics.median(results.late_us[key]) if key in results.late_us else 0.0
        step, one_way = statistics.median(steps), base_us + 1e3 * delay + late_us
        model = local + 2 * one_way
        points.append((2 * one_way, step))
        cpu = _spread(results.relay_cpu[key]) if key in results.relay_cpu else ''
        late = _spread(results.late_us[key]) if key in results.late_us else ''
        rtt = _spread(results.rtt_us[key]) if key in results.rtt_us else ''
        print(f'| {key} | {one_way:.0f} | {1e6 / step:.0f} | {_spread(steps)} | {model:.0f} | '
              f'{step / model:.2f} | {cpu} | {late} | {rtt} |')  # fmt: skip
    if len({x for x, _ in points}) < 2:
        print('fit: needs two delays')
        return
    a, b = _fit(points)
    print(f'fit: step = {a:.0f} us + {b:.2f} x (2 x one-way latency)')
    budget = (1000.0 - a) / (2 * b)
    verdict = (
        f'real time at 1 kHz allows a one-way latency of at most (1000 - {a:.0f}) / (2 x {b:.2f})'
        f' = {budget:.0f} us (from the fit)'
        if budget > 0
        else f'the step of the fit at zero latency ({a:.0f} us) alone exceeds 1 ms here: no LAN '
        'allows real time at this load'
    )
    alone = (1000 - local) / 2
    print(f'LAN: {verdict}; the local step alone would allow (1000 - {local:.0f}) / 2 = '
          f'{alone:.0f} us (a switched gigabit LAN: about 50-200 us one way)')  # fmt: skip


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--runs', type=int, default=3, help='rounds of every configuration')
    parser.add_argument('--delays', default='0,0.1,0.5,1', help='one-way delays [ms]')
    parser.add_argument('--mechanism', choices=('auto', 'netem', 'relay'), default='auto')
    parser.add_argument('--relay', choices=('process', 'thread'), default='process')
    parser.add_argument('--relay-priority', choices=('fifo', 'normal'), default='fifo')
    parser.add_argument('--probe-rounds', type=int, default=4, help='rounds of the base probe')
    args = parser.parse_args()
    delays = [float(d) for d in args.delays.split(',')]
    print(f'load average at start: {_load()}', flush=True)
    try:
        realtime = args.relay_priority == 'fifo'
        with open_link(args.mechanism, thread=args.relay == 'thread', realtime=realtime) as link:
            relay = link.mechanism == 'relay'
            base = measure_base(args.probe_rounds, realtime=realtime) if relay else None
            results = measure(link, args.runs, delays)
    except Unavailable as err:
        print(f'bench_netem needs network namespaces and a delay mechanism (root): {err}',
              file=sys.stderr)  # fmt: skip
        return 1
    except KeyboardInterrupt:  # Ctrl-C: the namespaces and their runs are stopped on the way out
        print('bench_netem: interrupted; nothing reported', file=sys.stderr)
        return 130
    print(f'load average at the end: {_load()}')
    if base is not None:
        report_base(base)
    report(results, delays, base.one_way_us(args.relay) if base is not None else 0.0)
    return 0


if __name__ == '__main__':
    sys.exit(main())
