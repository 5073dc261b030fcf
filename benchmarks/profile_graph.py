"""Where a lockstep step's time goes: a timeline of the critical path and CPU per thread.

``./vsim python benchmarks/profile_graph.py [--scenario NAME] [--record]`` runs the scenario
through the full graph (rate 0, loopback discovery, a private domain) with every node started
through this script, which wraps ``Publisher.publish``, the lockstep WaitSet's ``wait`` and the
raw-message handlers with ``time.perf_counter_ns`` stamps (CLOCK_MONOTONIC, one clock for all
processes) before running the node's own module. It prints, as medians over the steps after a
warm-up:

* the critical path of one step: chassis publishes the tyre inputs -> a tyre's wait returns
  (the hop) -> it decodes, steps its axle, publishes its force -> the chassis' wait returns ->
  it integrates and publishes the next inputs, with the cost of every publish on the way;
* CPU time and context switches per step of every thread of every node (from /proc), and how
  much of the two cores the graph used.

The stamps cost about a microsecond each, so the steps run slightly slower than in
bench_graph.py; the shares are what this is for.
"""

from __future__ import annotations

import argparse
import atexit
import os
import pickle
import statistics
import sys
import tempfile
import threading
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

from bench_common import private_loopback, run_module_as_main, start_nodes_through, thread_counters

from vehicle_sim.graph import topics

HERE = Path(__file__).resolve()
TRACE_DIR_ENV = 'VSIM_PROFILE_DIR'
WARMUP = 500

Events = list[tuple[str, str, int, int]]  # (kind, topic, start ns, end ns)


# -- inside a node process -----------------------------------------------------------------
def run_traced_node(module: str, argv: list[str]) -> None:
    """Run ``module`` as ``__main__`` with stamps around publish, wait and handlers."""
    import rclpy.publisher

    from vehicle_sim.nodes import lockstep

    events: Events = []
    clock = time.perf_counter_ns
    publish = rclpy.publisher.Publisher.publish

    def traced_publish(self: Any, msg: Any) -> None:
        t0 = clock()
        publish(self, msg)
        events.append(('pub', self.topic_name, t0, clock()))

    rclpy.publisher.Publisher.publish = traced_publish

    real_wait_set = lockstep.WaitSet

    class TracedWaitSet:
        def __init__(self, *args: Any) -> None:
            self._ws = real_wait_set(*args)

        def wait(self, timeout_ns: int) -> None:
            t0 = clock()
            self._ws.wait(timeout_ns)
            if timeout_ns:  # the Housekeeper's non-blocking checks are not waits
                events.append(('wait', '', t0, clock()))

        def __getattr__(self, name: str) -> Any:
            return getattr(self._ws, name)

    lockstep.WaitSet = TracedWaitSet
    subscribe = lockstep.RawInbox.subscribe

    def traced_subscribe(
        self: Any, msg_type: type, topic: str, qos: Any, handler: Any, **options: Any
    ) -> Any:
        def traced(data: bytes) -> None:
            t0 = clock()
            handler(data)
            events.append(('take', topic, t0, clock()))

        return subscribe(self, msg_type, topic, qos, traced, **options)

    lockstep.RawInbox.subscribe = traced_subscribe

    def dump() -> None:
        path = Path(os.environ[TRACE_DIR_ENV]) / f'{os.getpid()}.pkl'
        path.write_bytes(pickle.dumps((argv, events)))

    atexit.register(dump)
    run_module_as_main(module, argv)


# -- the analysis ----------------------------------------------------------------------------
def node_name(argv: list[str]) -> str:
    for arg in argv:
        if arg.startswith('__node:='):
            return arg.split(':=', 1)[1]
    return '?'


def med_us(values: list[int]) -> float:
    return statistics.median(values[WARMUP:-10]) / 1000.0


def timeline(traces: dict[str, Events]) -> list[tuple[str, float]]:
    """Medians [us] of the parts of one step's critical path."""
    ch = traces['chassis']
    inputs = [e for e in ch if e[0] == 'pub' and e[1] == topics.TYRE_INPUTS]
    rows: list[tuple[str, float]] = []
    rows.append(
        ('chassis: publish tyre inputs (2 subscribers)', med_us([e[3] - e[2] for e in inputs]))
    )
    tyre_done: list[list[int]] = []
    for wheel in topics.WHEELS:
        ev = traces[f'{wheel}_tyre']
        force = topics.tyre_force(wheel)
        takes = [i for i, e in enumerate(ev) if e[0] == 'take']
        n = min(len(takes), len(inputs))
        # The wait that returned just before each inputs handler ran.
        woke = []
        for i in takes[:n]:
            j = i - 1
            while j >= 0 and ev[j][0] != 'wait':
                j -= 1
            woke.append(ev[j][3])
        forces = [e for e in ev if e[0] == 'pub' and e[1] == force][:n]
        others = defaultdict(list)
        for i in takes[:n]:
            for e in ev[i + 1 : i + 4]:
                if e[0] == 'pub' and e[1] != force:
                    others[e[1]].append(e[3] - e[2])
        take_start = [ev[i][2] for i in takes[:n]]
        rows += [
            (f'{wheel} tyre: hop, inputs published -> its wait returns',
             med_us([w - p[2] for w, p in zip(woke, inputs, strict=False)])),
            (f'{wheel} tyre: wait returned -> handler starts (take, poll)',
             med_us([t - w for t, w in zip(take_start, woke, strict=True)])),
            (f'{wheel} tyre: decode, axle step, encode',
             med_us([f[2] - t for f, t in zip(forces, take_start, strict=False)])),
            (f'{wheel} tyre: publish force (1 subscriber)', med_us([f[3] - f[2] for f in forces])),
        ]  # fmt: skip
        for topic, costs in others.items():
            if len(costs) > 2 * WARMUP:
                rows.append((f'{wheel} tyre: publish {topic} (off the path)', med_us(costs)))
        tyre_done.append([f[2] for f in forces])
    n = min(len(d) for d in tyre_done)
    last_pub = [max(a, b) for a, b in zip(tyre_done[0][:n], tyre_done[1][:n], strict=True)]
    force_takes = [
        [e[2] for e in ch if e[0] == 'take' and e[1] == topics.tyre_force(wheel)]
        for wheel in topics.WHEELS
    ]
    got = [max(a, b) for a, b in zip(*force_takes, strict=False)][:n]
    rows.append(('chassis: later force published -> its handler runs (hop + poll)',
                 med_us([g - p for g, p in zip(got, last_pub, strict=False)])))  # fmt: skip
    rows.append(('chassis: later force -> next inputs published (integrate, /clock, command)',
                 med_us([i[2] - g for i, g in zip(inputs[1:], got, strict=False)])))  # fmt: skip
    for topic in sorted({e[1] for e in ch if e[0] == 'pub'} - {topics.TYRE_INPUTS}):
        costs = [e[3] - e[2] for e in ch if e[0] == 'pub' and e[1] == topic]
        if len(costs) > 2 * WARMUP:
            rows.append((f'chassis: publish {topic}', med_us(costs)))
    steps = [b[2] - a[2] for a, b in zip(inputs, inputs[1:], strict=False)]
    rows.append(('one step (inputs to inputs), median', med_us(steps)))
    rows.append(('one step, mean (slow steps included)', statistics.mean(steps[WARMUP:]) / 1e3))
    return rows


# -- CPU per thread from /proc ----------------------------------------------------------------
class Sampler(threading.Thread):
    """Snapshots the counters of this process' children every 50 ms."""

    def __init__(self) -> None:
        super().__init__(daemon=True)
        self.snapshots: list[tuple[float, dict[int, tuple[str, dict]]]] = []
        self.stop = threading.Event()

    def run(self) -> None:
        me = os.getpid()
        while not self.stop.wait(0.05):
            snap = {}
            for entry in Path('/proc').iterdir():
                if not entry.name.isdigit():
                    continue
                try:
                    stat = (entry / 'stat').read_text()
                    if int(stat[stat.rindex(')') + 2 :].split()[1]) != me:
                        continue
                    cmd = (entry / 'cmdline').read_bytes().split(b'\0')
                    snap[int(entry.name)] = (
                        node_name([a.decode() for a in cmd]),
                        thread_counters(int(entry.name)),
                    )
                except (OSError, ValueError, IndexError):
                    continue
            self.snapshots.append((time.monotonic(), snap))


def cpu_table(sampler: Sampler, first: float, last: float, steps: int) -> None:
    """CPU us and switches per step of each thread, between two snapshots inside the stepping.

    ``first``, ``last``: monotonic seconds of the chassis' first and last of ``steps`` steps.
    """
    inside = [(t, s) for t, s in sampler.snapshots if first + 0.3 <= t <= last - 0.05]
    (t_begin, begin), (t_end, end) = inside[0], inside[-1]
    span = t_end - t_begin
    step_s = (last - first) / steps
    per_step = step_s / span  # counts over the window -> per step
    total = 0.0
    print(f'\nCPU per step [us] and context switches per step, over {span:.1f} s of stepping:')
    for pid in sorted(end):
        name, threads = end[pid]
        before = begin.get(pid, (name, {}))[1]
        for thread, (cpu, vol, invol) in sorted(threads.items()):
            c0, v0, i0 = before.get(thread, (0.0, 0, 0))
            cpu_us = 1e6 * (cpu - c0) * per_step
            if cpu_us < 1.0 and (vol - v0) * per_step < 0.1:
                continue
            total += cpu_us
            print(
                f'  {name:12} {thread:16} {cpu_us:6.0f} us  {(vol - v0) * per_step:4.1f} '
                f'voluntary  {(invol - i0) * per_step:4.1f} involuntary'
            )
    print(
        f'  all threads: {total:.0f} us of CPU per {1e6 * step_s:.0f} us step = '
        f'{100 * total / (2e6 * step_s):.0f} % of 2 cores (10 ms clock ticks: +-a few us)'
    )


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == '--node':
        run_traced_node(sys.argv[2], sys.argv[3:])
        return
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--scenario', default='ex4_step_steer_small')
    parser.add_argument('--record', action='store_true', help='with the recorder')
    args = parser.parse_args()
    private_loopback()

    from vehicle_sim.launcher.run import run_graph

    start_nodes_through(HERE)
    with tempfile.TemporaryDirectory() as tmp:
        os.environ[TRACE_DIR_ENV] = tmp
        sampler = Sampler()
        sampler.start()
        res = run_graph(args.scenario, bag=Path(tmp) / 'bag' if args.record else None)
        sampler.stop.set()
        sampler.join()
        traces = {}
        for path in Path(tmp).glob('*.pkl'):
            argv, events = pickle.loads(path.read_bytes())
            traces[node_name(argv)] = events
    print(
        f'{args.scenario}: {res.steps} steps in {res.loop_wall_s:.2f} s stepping '
        f'({1e6 * res.loop_wall_s / res.steps:.0f} us per step, traced)'
    )
    print('\nCritical path of one step, medians [us]:')
    for label, us in timeline(traces):
        print(f'  {label:78} {us:6.1f}')
    inputs = [e for e in traces['chassis'] if e[1] == topics.TYRE_INPUTS]
    cpu_table(sampler, inputs[0][2] / 1e9, inputs[-1][2] / 1e9, len(inputs) - 1)


if __name__ == '__main__':
    main()
