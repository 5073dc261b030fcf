"""The batch engine against the scalar runner: 1000 variants of the Exercise-4 car, 10 s each.

Usage: ./vsim python benchmarks/bench_batch.py [--cases 1000] [--scalar 20] [--rounds 3]
       [--duration 10] [--block-cases 8] [--no-compile-time] [--base TREE] [--runs 2]

One core: one thread for NumPy's libraries and the process pinned to one CPU. The variants are
``ex4_step_steer_small`` with mass, both tyres' mu, entry speed and the steer step drawn at
random (seeded; some slide), ``--duration`` s each.

What it measures, the same way for both engines: every case's full rows (224 bytes a case and
step) handed to the caller, consumed (the caller reads the final row and the largest |yaw
rate| of the rows) and dropped. The batch engine: ``iter_batch`` over all cases, blocks of
``--block-cases`` whose rows array is reused (so the rounds measure stepping, not the first
touch of gigabytes of fresh pages); the scalar runner: ``runner.run`` of a subset of the cases
(``--scalar``, evenly spread), its time scaled to all cases (its time per case does not depend
on the others).

The two engines share the machine's state alike: a round is as many slices as scalar cases,
each the batch engine's next share of the cases (pulled from the one ``iter_batch`` of the
round) and then one scalar case, and each engine's wall and CPU times are summed over its
slices. A machine whose speed drifts (other processes, clock changes) within a round thus
slows both engines alike; timed one after the other (the whole batch, then the whole subset),
a drift between the two parts went into the ratio (single rounds 17-28 on a quiet machine).

Prints cases per second of each, the ratio per round (of the wall time, and of the CPU time
this process got: on a loaded machine the second is the steadier) and their medians; then,
unmeasured, whether the subset's batch rows equal the scalar rows bit for bit (and their
largest per-signal deviation, max |a - b| / max(max |b|, 1e-9)), the kernel's compile time and
cached load time (each in a fresh process: first use with an empty cache, then with that
cache), and the load average.

``--base TREE``: A/B against another source tree (e.g. ``/work/main``): this script, without
its compile times, run ``--runs`` times for each tree in fresh processes, alternating (base,
this tree, base, ...; the base with ``PYTHONPATH=TREE``, no bytecode written, its numba cache
in a temporary folder, so nothing is written into that tree); then each run's median batch
rate and ratio, and this tree's batch rate over the base's.
"""

from __future__ import annotations

import os

for _name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ[_name] = '1'

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from collections.abc import Iterator, Sequence  # noqa: E402
from itertools import islice  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from vehicle_sim.params import VehicleParams  # noqa: E402
from vehicle_sim.physics.batch import BLOCK_CASES, iter_batch  # noqa: E402
from vehicle_sim.physics.step import COLUMNS  # noqa: E402
from vehicle_sim.runner import SimResult, run  # noqa: E402
from vehicle_sim.scenario import Scenario, load_scenario  # noqa: E402

FLOOR = 1e-9  # the deviation's denominator floor, as test/physics/test_batch.py
R = COLUMNS.index('r')
FIRST_USE = (
    'import time; t = time.perf_counter(); import dataclasses; '
    'from vehicle_sim.physics.batch import run_batch; '
    'from vehicle_sim.scenario import load_scenario; '
    "sc = dataclasses.replace(load_scenario('ex4_step_steer_small'), duration=0.01); "
    'run_batch([sc]); print(time.perf_counter() - t)'
)


def variants(n: int, seed: int = 0) -> tuple[list[Scenario], list[VehicleParams]]:
    """n random variants of ex4_step_steer_small and its car."""
    base = load_scenario('ex4_step_steer_small')
    car = base.load_vehicle()
    rng = np.random.default_rng(seed)
    scenarios, vehicles = [], []
    for _ in range(n):
        mu = float(rng.uniform(0.8, 1.2))
        chassis = dataclasses.replace(car.chassis, mass=float(rng.uniform(1200.0, 1800.0)))
        axles = [
            dataclasses.replace(
                axle,
                blocks={**axle.blocks, 'brush': dataclasses.replace(axle.brush, mu=mu)},
            )
            for axle in (car.front_tyre, car.rear_tyre)
        ]
        vehicles.append(VehicleParams(chassis, *axles))
        steer = dataclasses.replace(base.events[0], value=float(rng.uniform(0.01, 0.08)))
        scenarios.append(
            dataclasses.replace(base, initial_u=float(rng.uniform(15.0, 25.0)), events=(steer,))
        )
    return scenarios, vehicles


def consume(result: object) -> tuple[np.ndarray, float]:
    """What the benchmark's caller keeps of a case: its final row and its largest |r|."""
    assert isinstance(result, SimResult), result
    return result.data[-1].copy(), float(np.abs(result.data[:, R]).max())


def deviation(batch: np.ndarray, scalar: np.ndarray) -> float:
    """Largest per-signal relative deviation of ``batch`` from ``scalar``."""
    scale = np.maximum(np.abs(scalar).max(axis=0), FLOOR)
    return float((np.abs(batch - scalar).max(axis=0) / scale).max())


def first_use(cache: str) -> float:
    """Seconds from importing the batch engine to its first (short) case, in a fresh process
    whose numba cache is ``cache``."""
    env = {**os.environ, 'NUMBA_CACHE_DIR': cache}
    out = subprocess.run(
        [sys.executable, '-c', FIRST_USE], env=env, check=True, capture_output=True, text=True
    )
    return float(out.stdout.split()[-1])


def check(scenarios: list[Scenario], vehicles: list[VehicleParams], subset: list[int]) -> str:
    """Whether the subset's batch rows equal the scalar runner's, and their largest deviation."""
    picked = [scenarios[i] for i in subset]
    cars = [vehicles[i] for i in subset]
    equal, worst = 0, 0.0
    for i, got in iter_batch(picked, vehicles=cars):
        assert isinstance(got, SimResult), got
        want = run(picked[i], cars[i]).data
        equal += got.data.tobytes() == want.tobytes()
        worst = max(worst, deviation(got.data, want))
    return f'{equal} of {len(subset)} bit for bit, largest deviation {worst:.3g}'


class Clock:
    """Wall and CPU seconds summed over the slices an engine was timed in."""

    def __init__(self) -> None:
        self.wall = self.cpu = 0.0

    def time(self, work: Iterator[object]) -> None:
        """Runs ``work`` to its end, its times added."""
        start, cpu_start = time.perf_counter(), time.process_time()
        for _ in work:
            pass
        self.wall += time.perf_counter() - start
        self.cpu += time.process_time() - cpu_start


def one_round(
    scenarios: list[Scenario], vehicles: list[VehicleParams], subset: list[int], block: int
) -> tuple[Clock, Clock]:
    """A round of alternating slices: the batch engine's next share of the cases, then one case
    of the subset through the scalar runner; both engines' clocks.

    Args:
        scenarios: Every case.
        vehicles: Their cars.
        subset: The cases the scalar runner steps (one a slice).
        block: The batch engine's cases a block."""
    batch, scalar = Clock(), Clock()
    outcomes = iter_batch(scenarios, vehicles=vehicles, block_cases=block)
    for j, i in enumerate(subset):
        share = len(scenarios) * (j + 1) // len(subset) - len(scenarios) * j // len(subset)
        batch.time(consume(outcome) for _, outcome in islice(outcomes, share))
        scalar.time(consume(run(scenarios[i], vehicles[i])) for _ in range(1))
    batch.time(consume(outcome) for _, outcome in outcomes)  # (none left)
    return batch, scalar


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--cases', type=int, default=1000)
    parser.add_argument('--scalar', type=int, default=20)
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument('--duration', type=float, default=10.0)
    parser.add_argument('--block-cases', type=int, default=BLOCK_CASES)
    parser.add_argument('--no-compile-time', action='store_true')
    parser.add_argument('--base', type=Path, default=None)
    parser.add_argument('--runs', type=int, default=2)
    args = parser.parse_args(argv)
    if args.base is not None:
        return ab(args)
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    scenarios, vehicles = variants(args.cases)
    scenarios = [dataclasses.replace(sc, duration=args.duration) for sc in scenarios]
    subset = list(range(0, args.cases, max(1, args.cases // args.scalar)))[: args.scalar]
    print(
        f'{args.cases} variants of ex4_step_steer_small, {args.duration:g} s each, on CPU {cpu} '
        f'(blocks of {args.block_cases}, {len(subset)} alternating slices a round); load '
        f'{os.getloadavg()[0]:.2f}'
    )
    consume(next(iter_batch(scenarios[:1], vehicles=vehicles[:1]))[1])  # load the kernel
    rates, ratios, cpu_ratios = [], [], []
    for round_ in range(args.rounds):
        batch, scalar = one_round(scenarios, vehicles, subset, args.block_cases)
        rates.append(args.cases / batch.wall)
        scalar_rate = len(subset) / scalar.wall
        ratios.append(rates[-1] / scalar_rate)
        cpu_ratios.append((args.cases / batch.cpu) / (len(subset) / scalar.cpu))
        print(
            f'  round {round_ + 1}: batch {rates[-1]:7.1f} cases/s, scalar '
            f'{scalar_rate:6.2f} cases/s ({len(subset)} cases, scaled): ratio {ratios[-1]:.1f} '
            f'(CPU time: {cpu_ratios[-1]:.1f})'
        )
    print(
        f'  median ratio {statistics.median(ratios):.1f} (target >= 20), of the CPU time '
        f'{statistics.median(cpu_ratios):.1f}; median batch {statistics.median(rates):.1f} '
        'cases/s'
    )
    print(f'  the subset against the scalar runner: {check(scenarios, vehicles, subset)}')
    if not args.no_compile_time:
        with tempfile.TemporaryDirectory() as cache:
            compiled, cached = first_use(cache), first_use(cache)
        print(
            f'  first use in a fresh process (import, kernel, a 10 ms case): {compiled:.2f} s '
            f'compiling (empty cache), {cached:.2f} s from the cache'
        )
    print(f'  load average {" ".join(f"{x:.2f}" for x in os.getloadavg())}')
    return 0


def ab(args: argparse.Namespace) -> int:
    """``--base``: this script for the base tree and this one, alternating, in fresh processes."""
    options = ('cases', 'scalar', 'rounds', 'duration', 'block_cases')
    child = [sys.executable, __file__, '--no-compile-time']
    for name in options:
        child += [f'--{name.replace("_", "-")}', str(getattr(args, name))]
    medians: dict[str, list[tuple[float, float]]] = {'base': [], 'this': []}
    with tempfile.TemporaryDirectory() as cache:
        base_env = {**os.environ, 'PYTHONPATH': str(args.base.resolve()),
                    'PYTHONDONTWRITEBYTECODE': '1', 'NUMBA_CACHE_DIR': cache}  # fmt: skip
        for run_ in range(args.runs):
            for label, env in (('base', base_env), ('this', dict(os.environ))):
                out = subprocess.run(child, env=env, check=True, capture_output=True, text=True)
                print(f'{label} ({args.base if label == "base" else "this tree"}), run '
                      f'{run_ + 1}:\n{out.stdout}', end='', flush=True)  # fmt: skip
                line = next(x for x in out.stdout.splitlines() if 'median ratio' in x)
                words = line.split()
                medians[label].append((float(words[-2]), float(words[2])))
    for label, got in medians.items():
        print(f'{label}: median batch cases/s per run {", ".join(f"{b:.1f}" for b, _ in got)}; '
              f'median ratio per run {", ".join(f"{r:.1f}" for _, r in got)}')  # fmt: skip
    speedups = [t[0] / b[0] for b, t in zip(medians['base'], medians['this'], strict=True)]
    print(f'this tree / base, batch rate, per pair: {", ".join(f"{x:.2f}" for x in speedups)}')
    print(f'load average {" ".join(f"{x:.2f}" for x in os.getloadavg())}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
