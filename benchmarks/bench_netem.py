"""The graph across two "hosts" with network delay: steps per second against the model
``local step + 2 x one-way latency`` (issue 22).

``./vsim python benchmarks/bench_netem.py [--runs 2] [--delays 0,0.1,0.5,1]`` (root: it makes
two network namespaces joined by a veth pair, 192.0.2.0/24 and nothing else routed, Fast DDS
on UDPv4 only: test/netns.py) runs, in rounds so that the shared machine's load falls on every
configuration alike:

- ``local``: the whole graph in one namespace (UDPv4 over its loopback): the local step;
- ``D ms``: the tyres in one namespace, the chassis and player in the other
  (``run --nodes``), with ``tc netem delay D ms`` on both ends of the veth: D one way.

Each run is ex4_step_steer_small (10 s at 1 ms, rate 0, no bag). It prints per configuration
the steps per second of the chassis' stepping loop (its own clock, start-up excluded) and the
mean step [us], the model's step (local + 2 D) and the ratio measured / model; a least-squares
fit of step = a + b x (2 D) over the delays measured; and what that means for a LAN at 1 kHz:
the one-way latency that still allows real time, (1 ms - local step) / 2. A kernel without
``sch_netem`` (tc: "Specified qdisc kind is unknown") gets only the 0 ms rows, and says so.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / 'test'))  # test/netns.py: the one place namespaces are made

from netns import Pair, Unavailable, namespace_pair  # noqa: E402

SCENARIO = 'ex4_step_steer_small'
STEPS = 10_000
DOMAIN = int(os.environ.get('VEHICLE_SIM_BENCH_DOMAIN', '209'))
STEPPING = re.compile(r'\(([0-9.]+) s stepping\)')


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
    """Mean step [us] with the tyres in namespace 0 and the chassis and player in 1."""
    env = pair.env(os.environ, DOMAIN)
    common = ['--no-bag', '--network', '--run-id', run_id]
    with tempfile.TemporaryFile() as out0:
        tyres = subprocess.Popen(
            pair.inside(0, _cli(*common, '--nodes', 'front_tyre,rear_tyre')), env=env,
            stdout=out0, stderr=subprocess.STDOUT,
        )  # fmt: skip
        try:
            rest = subprocess.run(
                pair.inside(1, _cli(*common, '--nodes', 'chassis,player')), env=env,
                capture_output=True, text=True, timeout=900, check=False,
            )  # fmt: skip
        finally:
            tyres.wait(timeout=120)
        if rest.returncode != 0 or tyres.returncode != 0:
            out0.seek(0)
            raise RuntimeError(f'split run failed:\n{rest.stderr}\n{out0.read().decode()}')
    return _step_us(rest.stdout)


def _step_us(stdout: str) -> float:
    found = STEPPING.search(stdout)
    if found is None:
        raise RuntimeError(f'no stepping time in {stdout!r}')
    return float(found.group(1)) / STEPS * 1e6


def set_delay(pair: Pair, delay_ms: float) -> str:
    """``netem delay`` on both veth ends ('' when set, else tc's reason)."""
    for side in (0, 1):
        done = pair.tc(side, 'qdisc', 'replace', 'root', 'netem', 'delay', f'{delay_ms}ms')
        if done.returncode != 0:
            return done.stderr.strip() or f'tc exit {done.returncode}'
    return ''


def clear_delay(pair: Pair) -> None:
    for side in (0, 1):
        pair.tc(side, 'qdisc', 'del', 'root')


def measure(pair: Pair, runs: int, delays: list[float]) -> tuple[dict[str, list[float]], str]:
    """Step means [us] per configuration, in rounds; and why netem rows are missing ('')."""
    results: dict[str, list[float]] = {'local': []}
    missing = ''
    for i in range(runs):
        results['local'].append(run_local(pair))
        for delay in delays:
            why = set_delay(pair, delay) if delay > 0 else ''
            if why:
                missing = why
                continue
            try:
                step = run_split(pair, f'netem-{i}-{delay:g}')
            finally:
                clear_delay(pair)
            results.setdefault(f'{delay:g} ms', []).append(step)
            print(f'round {i + 1}: {delay:g} ms: {step:.0f} us/step', flush=True)
    return results, missing


def report(results: dict[str, list[float]], delays: list[float], missing: str) -> None:
    local = statistics.median(results['local'])
    runs = ', '.join(f'{s:.0f}' for s in results['local'])
    print(f'\nlocal step (whole graph, one namespace): {local:.0f} us ({1e6 / local:.0f} steps/s; '
          f'runs {runs})')  # fmt: skip
    print('| one-way delay | steps/s | step [us] | model local + 2 D [us] | measured / model |')
    print('|---|---|---|---|---|')
    points = []
    for delay in delays:
        steps = results.get(f'{delay:g} ms')
        if not steps:
            print(f'| {delay:g} ms | not measured: {missing} | | {local + 2e3 * delay:.0f} | |')
            continue
        step = statistics.median(steps)
        model = local + 2e3 * delay
        points.append((2e3 * delay, step))
        print(
            f'| {delay:g} ms | {1e6 / step:.0f} | {step:.0f} | {model:.0f} | {step / model:.2f} |'
        )
    if len({x for x, _ in points}) >= 2:
        xs, ys = zip(*points, strict=True)
        mx, my = statistics.fmean(xs), statistics.fmean(ys)
        b = sum((x - mx) * (y - my) for x, y in points) / sum((x - mx) ** 2 for x in xs)
        print(f'fit: step = {my - b * mx:.0f} us + {b:.2f} x (2 x one-way delay)')
    else:
        print('fit: needs two delays measured (netem unavailable here: only the 0 ms point)')
    budget = (1000.0 - local) / 2
    verdict = (
        f'real time at 1 kHz needs a one-way latency of at most (1000 - {local:.0f}) / 2 = '
        f'{budget:.0f} us'
        if budget > 0
        else f'the local step ({local:.0f} us) alone exceeds 1 ms here: no LAN allows real time'
    )
    print(f'LAN: {verdict} (a switched gigabit LAN: about 50-200 us one way)')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--runs', type=int, default=2, help='rounds of every configuration')
    parser.add_argument('--delays', default='0,0.1,0.5,1', help='one-way delays [ms]')
    args = parser.parse_args()
    delays = [float(d) for d in args.delays.split(',')]
    try:
        with namespace_pair() as pair:
            results, missing = measure(pair, args.runs, delays)
    except Unavailable as err:
        print(f'bench_netem needs network namespaces (root): {err}', file=sys.stderr)
        return 1
    report(results, delays, missing)
    return 0


if __name__ == '__main__':
    sys.exit(main())
