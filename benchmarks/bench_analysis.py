"""``analyse`` of a 10 s bag, split into import / read+decode / metrics / figures, new vs old.

Each measurement is a fresh interpreter (the imports are part of what ``analyse`` costs) that
times, as :func:`vehicle_sim.analysis.runs.analyse` does them:

- import: ``vehicle_sim.analysis.runs`` (bag_io, metrics, plots and what they import);
- read+decode: :func:`~vehicle_sim.analysis.runs.load_run` (read the bag, decode every topic,
  align, the intact-run checks);
- metrics: the recorded run, the resampling, the reference and :func:`metrics.compute`;
- figures: :func:`plots.plot_all` (every figure, to a temporary directory).

With ``--base TREE`` (a worktree of the code to compare with, e.g. ``git worktree add --detach
/tmp/base main``) the two trees run alternately, ``--repeats`` times each, and the medians and
their ratios (base / this tree) are printed. The bag is ``--bag DIR`` (e.g. one that
``vehicle-sim run ex4_step_steer_small`` recorded), else a 10 s ``ex4_step_steer_small`` run
simulated in-process and written with :func:`vehicle_sim.analysis.bag_io.write_bag`.

    ./vsim python benchmarks/bench_analysis.py --bag bags/ex4_step_steer_small-... --base /tmp/base
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
STAGES = ('import', 'read+decode', 'metrics', 'figures')

CHILD = r"""
import json, sys, tempfile, time
from pathlib import Path
t0 = time.perf_counter()
from vehicle_sim.analysis import metrics, plots, runs
from vehicle_sim.analysis.reference import reference
t1 = time.perf_counter()
bag = Path(sys.argv[1])
ts = runs.load_run(bag)
t2 = time.perf_counter()
run = runs.recorded_run(bag)
series = ts.resample()
ref = reference(run, None, None)
metrics.compute(series, wheelbase=ref.wheelbase, mu=ref.mu)
t3 = time.perf_counter()
with tempfile.TemporaryDirectory() as out:
    plots.plot_all(series, Path(out))
t4 = time.perf_counter()
import vehicle_sim
print(json.dumps({'tree': vehicle_sim.__file__, 'times': [t1 - t0, t2 - t1, t3 - t2, t4 - t3],
                  'rclpy': 'rclpy' in sys.modules}))
"""


def _make_bag(directory: Path) -> Path:
    from vehicle_sim.analysis.bag_io import write_bag
    from vehicle_sim.analysis.timeseries import TimeSeries
    from vehicle_sim.inprocess import simulate_scenario

    csv = directory / 'run.csv'
    simulate_scenario('ex4_step_steer_small', csv=csv)
    bag = directory / 'bag'
    write_bag(TimeSeries.from_csv(csv), bag)
    return bag


def _measure(tree: Path, bag: Path) -> tuple[list[float], bool]:
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND='Agg')
    out = subprocess.run(
        [sys.executable, '-c', CHILD, str(bag)],
        env=env,
        cwd=tree,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    result = json.loads(out.splitlines()[-1])
    assert Path(result['tree']).is_relative_to(tree), result['tree']
    return result['times'], result['rclpy']


def _row(name: str, times: list[list[float]]) -> list[float]:
    medians = [statistics.median(t[i] for t in times) for i in range(len(STAGES))]
    cells = ' '.join(f'{m:12.3f}' for m in medians)
    print(f'{name:<8}{cells} {sum(medians):10.3f}')
    return medians


def main() -> None:
    """Measure and print the medians (and the base's ratios to this tree)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--bag', type=Path, help='the bag to analyse (default: simulate one)')
    parser.add_argument('--base', type=Path, help='a tree of the code to compare with')
    parser.add_argument('--repeats', type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bag = args.bag or _make_bag(Path(tmp))
        trees = {'new': HERE, **({'base': args.base.resolve()} if args.base else {})}
        times: dict[str, list[list[float]]] = {name: [] for name in trees}
        rclpy: dict[str, bool] = {}
        for _ in range(args.repeats):
            for name, tree in trees.items():  # alternating
                measured, rclpy[name] = _measure(tree, bag)
                times[name].append(measured)
    print(f'analyse of {bag}: medians of {args.repeats} [s], fresh interpreter each')
    print(f'{"":<8}' + ' '.join(f'{s:>12}' for s in STAGES) + f' {"total":>10}')
    medians = {name: _row(name, t) for name, t in times.items()}
    if 'base' in medians:
        new, base = medians['new'], medians['base']
        ratios = ' '.join(f'{b / n:12.2f}' for b, n in zip(base, new, strict=True))
        print(f'{"base/new":<8}{ratios} {sum(base) / sum(new):10.2f}')
    print('rclpy imported: ' + ', '.join(f'{name} {value}' for name, value in rclpy.items()))


if __name__ == '__main__':
    main()
