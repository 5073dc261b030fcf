"""Where the wall time of one ``vehicle-sim analyse BAG`` goes, process by process: a timeline
of the command's critical path (issue 21).

Runs ``vehicle-sim analyse BAG --out TMP`` in a fresh interpreter of ``--tree`` (default: this
one) with a few functions wrapped to log (pid, wall since the launch, the process' CPU, event)
on one file; forked workers inherit the wrappers. Logged: the interpreter's start, the CLI
imported, each fork, the analysis imported, the bag read, the resampling, the figures handed
over; in each worker matplotlib imported and the pages built, and per figure the whole of it,
``render.arrange``, the Agg draw and the PNG encoding (``matplotlib.image.imsave``, Pillow's).
Also each worker's ``os._exit``, the pool's
wait for the answers and its close, ``main`` returned, and the end of the process (its parent's
clock). The wrappers cost a little: read the parts, not the total, against ``bench_analysis.py``.

    ./vsim python benchmarks/timeline_analysis.py --bag BAG [--tree TREE] [--repeats N]
"""

from __future__ import annotations

import argparse
import collections
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

# Run as `python -c PROBE analyse BAG --out DIR`; T0 (perf_counter at launch) and LOG from env.
PROBE = r"""
import functools, os, sys, time
T0, LOG = float(os.environ['TL_T0']), os.open(os.environ['TL_LOG'], os.O_WRONLY | os.O_APPEND)
def ev(what):
    os.write(LOG, f'{os.getpid()}\t{time.perf_counter() - T0:.4f}\t{time.process_time():.4f}'
                  f'\t{what}\n'.encode())
ev('interpreter started')
def wrap(owner, attr, label, name=None):
    f = getattr(owner, attr)
    @functools.wraps(f)
    def g(*a, **k):
        tag = label + (f' {name(a)}' if name else '')
        ev(f'> {tag}')
        try:
            return f(*a, **k)
        finally:
            ev(f'< {tag}')
    setattr(owner, attr, g)
from vehicle_sim.cli import main as cli
ev('CLI imported')
from vehicle_sim.analysis import figure_pool
fork = os.fork
def logged_fork():
    pid = fork()
    ev('forked' if pid == 0 else 'forks a worker')
    return pid
os.fork = logged_fork
build = figure_pool._build_pages
def pages(plots, *a):
    ev('matplotlib and plots imported')
    from matplotlib import image
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from vehicle_sim.analysis import render
    wrap(plots, 'draw', 'figure', lambda a: a[1])
    wrap(render, 'arrange', 'arrange')
    wrap(FigureCanvasAgg, 'draw', 'Agg draw')
    wrap(image, 'imsave', 'PNG encoding')
    build(plots, *a)
    ev('pages built')
figure_pool._build_pages = pages
init = figure_pool.FigurePool.__init__
def pool_init(self, workers):
    init(self, workers)
    from vehicle_sim.analysis import bag_io, runs, timeseries
    ev('analysis imported')
    wrap(bag_io, 'read_bag', 'read')
    wrap(timeseries.TimeSeries, 'resample', 'resample')
    wrap(figure_pool.FigurePool, 'start', 'hand over')
figure_pool.FigurePool.__init__ = pool_init
wrap(figure_pool.FigurePool, '_answers', 'answers')
wrap(figure_pool.FigurePool, 'close', 'close')
leave = os._exit
def logged_exit(code):
    ev('exits')
    leave(code)
os._exit = logged_exit
sys.argv[0] = 'vehicle-sim'
code = cli.main()
ev('main returned')
sys.exit(code)
"""


Event = tuple[int, float, float, str]  # pid, wall since the launch [s], its CPU [s], what
ONCE = ('read', 'hand over', 'answers', 'close')  # the calls whose return is also a mark


def _run(tree: Path, bag: Path, out: Path, log: Path) -> tuple[list[Event], float]:
    log.write_text('')
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND='Agg', TL_LOG=str(log))
    env['TL_T0'] = repr(time.perf_counter())  # the same clock (CLOCK_MONOTONIC) in the child
    subprocess.run([sys.executable, '-c', PROBE, 'analyse', str(bag), '--out', str(out)],
                   env=env, cwd=tree, check=True, capture_output=True)  # fmt: skip
    wall = time.perf_counter() - float(env['TL_T0'])
    events = []
    for line in log.read_text().splitlines():
        pid, t, cpu, what = line.split('\t')
        events.append((int(pid), float(t), float(cpu), what))
    return events, wall


def _spans(events: list[Event]) -> dict[str, list[float]]:
    """CPU [s] of each wrapped call by kind (figures by name), and the marks' wall times."""
    open_: dict[tuple[int, str], float] = {}
    parts: dict[str, list[float]] = collections.defaultdict(list)
    pids = list(dict.fromkeys(pid for pid, *_ in events))
    for pid, t, cpu, what in events:
        role = 'main' if pid == pids[0] else f'worker {pids.index(pid)}'
        if what.startswith('> '):
            open_[(pid, what[2:])] = cpu
        elif what.startswith('< '):
            who = f'{role}: ' if what.startswith('< figure') else ''  # which drew it
            parts[f'CPU {who}{what[2:]}'].append(cpu - open_.pop((pid, what[2:])))
            if what[2:] in ONCE:  # when it returned, too
                parts[f'{role}: {what[2:]} returned (wall; CPU)'].extend((t, cpu))
        else:
            parts[f'{role}: {what} (wall; CPU)'].extend((t, cpu))
    return parts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--bag', type=Path, required=True)
    parser.add_argument('--tree', type=Path, default=HERE)
    parser.add_argument('--repeats', type=int, default=3)
    args = parser.parse_args()
    runs = collections.defaultdict(list)
    walls = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeats):
            out, log = Path(tmp) / f'out{k}', Path(tmp) / 'log'
            events, wall = _run(args.tree.resolve(), args.bag, out, log)
            walls.append(wall)
            for key, values in _spans(events).items():
                runs[key].append(values)
            runs['main: process ended (wall; CPU)'].append([wall, float('nan')])
    load = ' '.join(f'{x:.1f}' for x in os.getloadavg())
    print(f'analyse of {args.bag} in {args.tree}: {args.repeats} runs, load average {load}')
    print(f'  whole command, wall [s]: {" ".join(f"{w:.2f}" for w in walls)}')
    print('  marks: wall since launch / CPU of its process [s]; calls: CPU [s] a run; medians')
    for key, values in runs.items():
        if key.startswith('CPU '):
            total = statistics.median(sum(v) for v in values)
            print(f'  {key[4:]:<40} {total:7.4f}  ({len(values[0])} a run)')
        else:
            t = statistics.median(v[0] for v in values)
            cpu = statistics.median(v[1] for v in values)
            print(f'  {key:<40} {t:7.3f} / {cpu:6.3f}')


if __name__ == '__main__':
    main()
