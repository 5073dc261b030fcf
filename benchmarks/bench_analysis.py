"""``vehicle-sim analyse`` of a 10 s bag, process start to exit, this tree against a base tree,
alternating; then where its time and CPU go, and its ratio to the 1 s target (issue 21).

1. **Whole command**: ``vehicle-sim analyse BAG --out TMP`` in a fresh interpreter of each tree
   in turn, ``--repeats`` times: wall [s] and CPU [s] (user + sys of the process and every
   process it waited for: the figure workers). Medians, base / new ratios, and new / 1 s.
2. **Stages**: a fresh interpreter doing what ``cli/analyse.py`` does, timed per stage in wall
   and CPU of the main process: start (the CLI's imports, the figure pool forked), import
   (``analysis.runs`` and the manoeuvre summary), read (``runs.load_run``), metrics (run info,
   resampling, reference, ``metrics.compute``, the printed summary), figures (the pool's or
   ``plots.plot_all``'s drawing). With the pool, also each worker's CPU: its import (the first
   worker imports matplotlib; the others are forked from it) and its drawing; and the
   **critical path on two free cores**, from those CPU times: max(main's CPU up to the
   figures, main's CPU at the fork + the first worker's import) + the longest worker's drawing
   + main's CPU after it. On a loaded machine wall times stretch; CPU times much less.

``--base TREE`` is a worktree of the code to compare with (``git worktree add --detach
/tmp/base main``). The bag is ``--bag DIR`` (e.g. one that ``vehicle-sim run
ex4_step_steer_small`` recorded), else a 10 s ``ex4_step_steer_small`` run simulated in-process
and written with :func:`vehicle_sim.analysis.bag_io.write_bag`. ``-X importtime`` of one run is
printed with ``--importtime`` (the main process' imports over 10 ms).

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
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
TARGET_S = 1.0
STAGES = ('start', 'import', 'read', 'metrics', 'figures')

# The command's own entry point, run as `python -c CLI analyse BAG --out DIR` in a tree.
CLI = 'import sys; from vehicle_sim.cli.main import main; sys.argv[0] = "vehicle-sim"; ' \
    'sys.exit(main())'  # fmt: skip

STAGED = r"""
import json, sys, tempfile, time
from pathlib import Path
clock = [(time.perf_counter(), time.process_time())]
def mark():
    clock.append((time.perf_counter(), time.process_time()))
from vehicle_sim.cli import main as _cli  # the CLI's own start-up imports
try:  # the process as analyse runs in it (a tree without: as it is)
    from vehicle_sim.cli.analyse import lean_process
except ImportError:
    pass
else:
    lean_process()
    import gc
    gc.disable()
try:
    from vehicle_sim.analysis import figure_pool
    pool = figure_pool.FigurePool(figure_pool.worker_count(0))
except ImportError:  # a tree without the pool
    pool = None
fork_cpu = time.process_time()
mark()
from vehicle_sim.analysis import metrics, runs
from vehicle_sim.analysis.reference import reference
from vehicle_sim.manoeuvres import summary
mark()
bag = Path(sys.argv[1])
ts = runs.load_run(bag)
mark()
run = runs.recorded_run(bag)
series = ts.resample()
ref = reference(run, None, None)
result = metrics.compute(series, wheelbase=ref.wheelbase, mu=ref.mu)
summary.printed(series, run, ref.wheelbase, result)
mark()
with tempfile.TemporaryDirectory() as out:
    if pool is None:
        from vehicle_sim.analysis import plots
        plots.plot_all(series, Path(out))
    else:
        pool.plot_all(series, Path(out))
        pool.close()
mark()
import vehicle_sim
wall = [b[0] - a[0] for a, b in zip(clock, clock[1:])]
cpu = [b[1] - a[1] for a, b in zip(clock, clock[1:])]
print(json.dumps({'tree': vehicle_sim.__file__, 'wall': wall, 'cpu': cpu, 'fork_cpu': fork_cpu,
                  'workers': pool.cpu if pool is not None else [],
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


def _env(tree: Path) -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND='Agg')


def _whole(tree: Path, bag: Path, out: Path) -> tuple[float, float, str]:
    """Wall [s], CPU [s] (user + sys of the process and of the workers it waited for) and
    stdout of one ``vehicle-sim analyse``."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, '-c', CLI, 'analyse', str(bag), '--out', str(out)],
        env=_env(tree),
        cwd=tree,
        capture_output=True,
        text=True,
        check=True,
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stdout


def _staged(tree: Path, bag: Path) -> dict[str, object]:
    out = subprocess.run(
        [sys.executable, '-c', STAGED, str(bag)],
        env=_env(tree),
        cwd=tree,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    result: dict[str, object] = json.loads(out.splitlines()[-1])
    assert Path(str(result['tree'])).is_relative_to(tree), result['tree']
    return result


def _critical_path(staged: dict[str, object]) -> float | None:
    """The wall on two free cores, from the CPU times (module docstring); None: no pool."""
    workers = staged['workers']
    if not workers:
        return None
    cpu = staged['cpu']
    assert isinstance(cpu, list) and isinstance(workers, list)
    before = sum(cpu[:4])
    ready = max(before, float(staged['fork_cpu']) + workers[0][0])  # type: ignore[arg-type]
    return ready + max(draw for _, draw in workers) + cpu[4]


def _interpreter_start() -> float:
    """CPU [s] of ``python -c pass`` with this venv's site (what precedes the command)."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, '-c', 'pass'], check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _median_rows(rows: list[list[float]]) -> list[float]:
    return [statistics.median(r[i] for r in rows) for i in range(len(rows[0]))]


def _print_whole(whole: dict[str, list[tuple[float, float]]]) -> dict[str, tuple[float, float]]:
    print(f'\n1. vehicle-sim analyse, process start to exit: medians of {len(whole["new"])} [s]')
    medians = {}
    for name, runs in whole.items():
        wall = statistics.median(w for w, _ in runs)
        cpu = statistics.median(c for _, c in runs)
        medians[name] = (wall, cpu)
        each = ' '.join(f'{w:.2f}' for w, _ in runs)
        print(f'  {name:<5} wall {wall:6.3f}  CPU {cpu:6.3f}  (walls: {each})')
    if 'base' in medians:
        (wall_n, cpu_n), (wall_b, cpu_b) = medians['new'], medians['base']
        print(f'  base/new: wall {wall_b / wall_n:.2f}x, CPU {cpu_b / cpu_n:.2f}x')
    worst = max(w for w, _ in whole['new'])  # the target holds for every run, not the median
    print(
        f'  new / {TARGET_S:g} s target: wall median {medians["new"][0] / TARGET_S:.2f}, '
        f'worst {worst / TARGET_S:.2f}'
    )
    # the line bench_targets.py reads (its last number: this tree's wall)
    print(f'new whole command, wall median [s]: {medians["new"][0]:.3f}')
    return medians


def _print_stages(staged: dict[str, list[dict[str, object]]], start_cpu: float) -> None:
    print('\n2. stages of the main process, medians [s] (wall / CPU)')
    print(f'  {"":<5}' + ''.join(f'{s:>15}' for s in STAGES) + f'{"total":>15}')
    for name, runs in staged.items():
        wall = _median_rows([r['wall'] for r in runs])  # type: ignore[misc]
        cpu = _median_rows([r['cpu'] for r in runs])  # type: ignore[misc]
        cells = ''.join(f'{w:7.3f} /{c:6.3f}' for w, c in zip(wall, cpu, strict=True))
        print(f'  {name:<5}{cells}{sum(wall):7.3f} /{sum(cpu):6.3f}')
        workers = [r['workers'] for r in runs if r['workers']]
        if workers:
            cols = list(zip(*workers, strict=True))  # per worker, its (import, draw) per run
            text = ', '.join(
                f'#{k}: import+pages {statistics.median(i for i, _ in w):.3f} '
                f'draw {statistics.median(d for _, d in w):.3f}'
                for k, w in enumerate(cols)
            )
            print(f"        workers' CPU: {text}")
            paths = [p for p in map(_critical_path, runs) if p is not None]
            path = statistics.median(paths) + start_cpu
            print(
                f"        critical path on 2 free cores (CPU times, with the interpreter's "
                f'start {start_cpu:.3f}): {path:.3f} s = {path / TARGET_S:.2f} of the target'
            )
        print(f'        rclpy imported: {runs[0]["rclpy"]}')


def _importtime(tree: Path, bag: Path, out: Path) -> None:
    done = subprocess.run(
        [sys.executable, '-X', 'importtime', '-c', CLI, 'analyse', str(bag), '--out', str(out),
         '--jobs', '1'],
        env=_env(tree), cwd=tree, capture_output=True, text=True, check=True,
    )  # fmt: skip
    print(f'\n-X importtime of {tree} (--jobs 1: every import in one process), over 10 ms:')
    for line in done.stderr.splitlines():
        fields = line.removeprefix('import time:').split('|')
        if len(fields) != 3 or not fields[1].strip().isdigit():
            continue
        depth = (len(fields[2]) - len(fields[2].lstrip()) - 1) // 2
        if depth <= 1 and int(fields[1]) > 10_000:
            print(f'  {int(fields[1]) / 1e6:6.3f} s {"  " * depth}{fields[2].strip()}')


def main() -> None:
    """Measure and print (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--bag', type=Path, help='the bag to analyse (default: simulate one)')
    parser.add_argument('--base', type=Path, help='a tree of the code to compare with')
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--importtime', action='store_true', help='also -X importtime, new')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bag = args.bag or _make_bag(Path(tmp))
        trees = {'new': HERE, **({'base': args.base.resolve()} if args.base else {})}
        whole: dict[str, list[tuple[float, float]]] = {name: [] for name in trees}
        staged: dict[str, list[dict[str, object]]] = {name: [] for name in trees}
        texts: dict[str, set[str]] = {name: set() for name in trees}
        for k in range(args.repeats):
            for name, tree in trees.items():  # alternating
                out = Path(tmp) / f'{name}-{k}'
                wall, cpu, text = _whole(tree, bag, out)
                whole[name].append((wall, cpu))
                texts[name].add(text.replace(str(out), 'OUT'))
                staged[name].append(_staged(tree, bag))
        start_cpu = statistics.median(_interpreter_start() for _ in range(3))
        print(
            f'analyse of {bag}; {os.cpu_count()} CPUs, load average '
            f'{" ".join(f"{x:.1f}" for x in os.getloadavg())} at the end'
        )
        _print_whole(whole)
        _print_stages(staged, start_cpu)
        same = len({frozenset(t) for t in texts.values()}) == 1 and all(
            len(t) == 1 for t in texts.values()
        )
        print(f'\nprinted metrics identical across trees and runs: {same}')
        if args.importtime:
            _importtime(HERE, bag, Path(tmp) / 'importtime')


if __name__ == '__main__':
    main()
